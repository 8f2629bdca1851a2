"""What a saved notebook keeps of its views: pictures, captions, tables, and the runs to replay.

A live view is an ipywidgets model that lives in the kernel, so a notebook
opened without it (a saved file, ``jupyter nbconvert --to html``, GitHub) would
show only the widgets' Python text.  So each ``%view`` writes two outputs:

* the panel itself -- the widget view, with a one-line caption as its
  ``text/plain``;
* a *stored view* -- a picture of the arm (links, joints, hand, trace, drawn
  with matplotlib from the DH frames, over the table's objects and obstacles) as ``image/png`` and as ``text/html`` (the
  same PNG in a ``<figure class="jointlang-stored-view">`` with its caption), a
  one-line caption as ``text/plain``, and the recorded run as
  :data:`REPLAY_MIME` (the packed scene and its meshcat animation) for the
  lecture-page exporter (:mod:`.lecture`).  It is replaced through its display
  id at the end of every run, so the saved notebook shows the end of the last
  run.

The stored view holds no widget view: JupyterLab shows a widget-view mime of a
saved notebook (it trusts the notebooks it saved) even when the model is gone
and says "model not found" instead of falling back, so the picture would be
lost exactly when a student reopens a notebook.  While the live view is on the
page, its own style sheet (``widgets/arm_view.css``) hides the stored views of
its output area; the stored view's own style makes the dead panel's "model not
found" line unobtrusive once the kernel's widgets are gone.

``%dh`` keeps its table as ``text/html`` beside the editor's widget view.
"""

from __future__ import annotations

import base64
import io
import logging
import uuid

import numpy as np

from ..robot.events import RobotObserver
from .markup import text as text_of

REPLAY_MIME = "application/vnd.jointlang.replay+json"
WIDGET_VIEW_MIME = "application/vnd.jupyter.widget-view+json"
PICTURE_SIZE = (7.2, 3.6)  # inches, for two views side by side
PICTURE_DPI = 80

LINK_COLOR = "#e0662a"
JOINT_COLOR = "#3a3f4b"
HAND_COLOR = "#d7263d"
MARGIN = 0.06  # of the framed span, around the arm's reach and the table's things


# -- the picture ----------------------------------------------------------------------
def _fmt(x: float) -> str:
    return f"{x:.3g}"


def caption(arm, q, recording) -> str:
    """One line saying what the picture shows."""
    hand = arm.hand(q)
    where = f"hand at ({', '.join(_fmt(v) for v in hand)}) {arm.length_unit}"
    if recording is not None and len(recording):
        return f"{arm.name}: end of the last run (t = {recording.duration:.2f} s), {where}"
    return f"{arm.name}: {where} (no run yet)"


def link_points(arm, q) -> np.ndarray:
    """(2n+1, 3): the arm's skeleton as the 3D view builds it -- from each frame's origin along
    its z axis by the link's d (plus a prismatic joint's value), then along the next x axis by a."""
    frames = arm.frames(q)
    points = [frames[0, :3, 3]]
    for i, joint in enumerate(arm.joints):
        d = joint.d + (0.0 if joint.revolute else float(q[i]))
        points.append(frames[i, :3, 3] + d * frames[i, :3, 2])
        points.append(frames[i + 1, :3, 3])
    return np.array(points)


def _footprint(thing) -> np.ndarray:
    """The corners (x, y) of a thing's outline seen from above (a cylinder as a 32-gon)."""
    x, y, _ = thing.position
    if thing.shape == "cylinder":
        angles = np.linspace(0.0, 2 * np.pi, 32, endpoint=False)
        return np.column_stack([x + thing.size[0] * np.cos(angles), y + thing.size[0] * np.sin(angles)])
    w, l, _ = thing.size
    yaw = np.radians(thing.yaw)
    c, s = np.cos(yaw), np.sin(yaw)
    corners = np.array([[-w, -l], [w, -l], [w, l], [-w, l]]) / 2
    return corners @ np.array([[c, s], [-s, c]]) + [x, y]


def _outline(thing, axis_b: int) -> np.ndarray:
    """A thing's outline from above (axis_b 1) or its extent from the side (axis_b 2)."""
    outline = _footprint(thing)
    if axis_b == 2:
        lo, hi = outline[:, 0].min(), outline[:, 0].max()
        z0, z1 = thing.position[2], thing.position[2] + thing.height
        outline = np.array([[lo, z0], [hi, z0], [hi, z1], [lo, z1]])
    return outline


def _paper_corners(paper) -> np.ndarray:
    w, h = paper.extent
    o, u, v = (np.asarray(x, dtype=float) for x in (paper.origin, paper.u, paper.v))
    return np.array([o, o + w * u, o + w * u + h * v, o + h * v])


def _thing_color(thing) -> str:
    return "#%02x%02x%02x" % tuple(thing.color)


def picture_limits(arm, q, recording, things=()) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The frame of each view, ((x0, x1), (y0, y1)) from above then ((x0, x1), (z0, z1)) from the
    side: the arm's reach (a disc round the base; from the side, its lowest and highest point),
    the pose, the run, the sheet and the table's things, with a margin."""
    from .scene import arm_reach

    radius, z_low, z_high = arm_reach(arm)
    points = [link_points(arm, q)]
    if recording is not None and len(recording):
        points.append(np.asarray(recording.hand))
    if arm.paper is not None:
        points.append(_paper_corners(arm.paper))
    cloud = np.vstack(points)
    top_lo = np.minimum(cloud[:, :2].min(axis=0), [-radius, -radius])
    top_hi = np.maximum(cloud[:, :2].max(axis=0), [radius, radius])
    side_lo = np.array([top_lo[0], min(z_low, cloud[:, 2].min())])
    side_hi = np.array([top_hi[0], max(z_high, cloud[:, 2].max())])
    for thing in things:
        top, side = _outline(thing, 1), _outline(thing, 2)
        top_lo, top_hi = np.minimum(top_lo, top.min(axis=0)), np.maximum(top_hi, top.max(axis=0))
        side_lo, side_hi = np.minimum(side_lo, side.min(axis=0)), np.maximum(side_hi, side.max(axis=0))
    side_lo[0], side_hi[0] = top_lo[0], top_hi[0]
    limits = []
    for lo, hi in ((top_lo, top_hi), (side_lo, side_hi)):
        pad = MARGIN * max(float((hi - lo).max()), 1e-9)
        limits.append(((float(lo[0] - pad), float(hi[0] + pad)), (float(lo[1] - pad), float(hi[1] + pad))))
    return limits


def picture_figure(arm, q, recording, things=(), held: int = 0):
    """The arm at pose ``q`` with the run and the table's ``things``, from above (x, y) and -- when
    the arm leaves its base plane -- from the side (x, z), in the colours and legend of ``Plot()``'s
    trace figure; the held thing (id ``held``) is drawn over the hand marker, which stays a ring
    round it.  Artists carry gids ("links", "joints", "hand", "path", "trace", "ink", "paper",
    "thing{id}") so what is drawn can be read back."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Polygon

    from jointlang_kernel.robot.plots import (INK_COLOR, PAPER_EDGE, PAPER_FACE, PATH_COLOR, TRACE_COLOR,
                                              TRACE_LABEL, runs)

    skeleton = link_points(arm, q)
    origins = arm.frames(q)[:, :3, 3]
    ran = recording is not None and len(recording) > 0
    hand = np.asarray(recording.hand) if ran else np.zeros((0, 3))
    paper = arm.paper
    ink = np.asarray(recording.ink, dtype=bool) if ran and paper is not None else np.zeros(len(hand), bool)
    traced = (np.asarray(recording.traced, dtype=bool) if ran and paper is None
              else np.zeros(len(hand), bool))
    limits = picture_limits(arm, q, recording, things)
    spread = np.ptp(np.vstack([skeleton, hand])[:, 2]) if len(hand) else np.ptp(skeleton[:, 2])
    views = [(1, "from above (x, y)")]
    if spread > 1e-3 * (limits[0][0][1] - limits[0][0][0]) or any(abs(j.alpha) > 1e-9 for j in arm.joints):
        views.append((2, "from the side (x, z)"))

    figure = Figure(figsize=(PICTURE_SIZE[0] * len(views) / 2, PICTURE_SIZE[1]), dpi=PICTURE_DPI)
    FigureCanvasAgg(figure)
    for index, (axis_b, title) in enumerate(views):
        ax = figure.add_subplot(1, len(views), index + 1)
        ax.set_title(title, fontsize=9)
        ax.set_aspect("equal", adjustable="box")
        (x0, x1), (y0, y1) = limits[index]
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.tick_params(labelsize=7)
        ax.grid(True, color="#dddddd", linewidth=0.6)
        if paper is not None:
            corners = _paper_corners(paper)
            outline = corners[:, [0, axis_b]] if axis_b == 1 else np.array(
                [[corners[:, 0].min(), corners[:, 2].min()], [corners[:, 0].max(), corners[:, 2].max()]])
            ax.add_patch(Polygon(outline, closed=True, facecolor=PAPER_FACE, edgecolor=PAPER_EDGE, linewidth=1,
                                 zorder=0.5, label="paper", gid="paper"))
        for thing in things:
            if thing.id == held:
                continue
            ax.add_patch(Polygon(_outline(thing, axis_b), closed=True, facecolor=_thing_color(thing),
                                 edgecolor="#333333", linewidth=0.6, zorder=1, gid=f"thing{thing.id}"))
        if len(hand):
            ax.plot(hand[:, 0], hand[:, axis_b], color=PATH_COLOR, lw=0.8, zorder=1.5, gid="path",
                    label="pen path" if paper is not None else "hand path")
        ax.plot(skeleton[:, 0], skeleton[:, axis_b], color=LINK_COLOR, linewidth=4, solid_capstyle="round",
                zorder=2, gid="links")
        ax.scatter(origins[:-1, 0], origins[:-1, axis_b], s=36, color=JOINT_COLOR, zorder=3, gid="joints")
        if traced.any():
            ax.plot(hand[traced, 0], hand[traced, axis_b], ".", color=TRACE_COLOR, ms=4, zorder=4,
                    label=TRACE_LABEL, gid="trace")
        for k, (a, b) in enumerate(runs(ink)):
            ax.plot(hand[a:b, 0], hand[a:b, axis_b], "-o" if b - a == 1 else "-", color=INK_COLOR, lw=2, ms=2,
                    zorder=4.5, label="ink" if k == 0 else None, gid="ink")
        ax.scatter(origins[-1:, 0], origins[-1:, axis_b], s=90, facecolors="none", edgecolors=HAND_COLOR,
                   linewidths=2, zorder=5, gid="hand")
        for thing in things:
            if thing.id == held:
                ax.add_patch(Polygon(_outline(thing, axis_b), closed=True, facecolor=_thing_color(thing),
                                     alpha=0.85, edgecolor="#111111", linewidth=1.2, zorder=6,
                                     gid=f"thing{thing.id}"))
        if index == 0 and ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize=6, framealpha=0.8)
    figure.suptitle(f"{arm.name} ({arm.length_unit})", fontsize=10)
    figure.tight_layout()
    return figure


def picture_png(arm, q, recording, things=(), held: int = 0) -> bytes:
    """:func:`picture_figure` as PNG bytes.  The same arm, pose, recording and things give the same
    bytes (Agg, no timestamp in the file)."""
    figure = picture_figure(arm, q, recording, things, held)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", metadata={"Software": None})
    return buffer.getvalue()


_last_bundle: tuple[tuple, dict] | None = None


def stored_view_bundle(robot) -> dict:
    """The mime bundle of a stored view of ``robot``: picture, caption, recorded run.

    Every live view of a robot stores the same bundle at the end of a run, so the last one is kept."""
    global _last_bundle
    recording = robot.recording
    workspace = robot.workspace
    key = (id(robot), id(robot.arm), tuple(robot.q), id(recording), len(recording) if recording is not None else -1,
           id(workspace), workspace.version)
    if _last_bundle is None or _last_bundle[0] != key:
        _last_bundle = (key, _bundle_of(robot))
    return dict(_last_bundle[1])


def _bundle_of(robot) -> dict:
    from .export import replay_payload

    arm, q = robot.arm, robot.q
    recording = robot.recording
    if recording is not None and len(recording) and (
        recording.arm_name != arm.name or recording.n_joints != arm.n
    ):
        recording = None  # recorded on another arm: the picture shows the arm now
    text = caption(arm, q, recording)
    data = replay_payload(arm, recording, workspace=robot.workspace)
    data["caption"] = text
    things = tuple(robot.workspace.things)
    png = base64.b64encode(picture_png(arm, q, recording, things, robot.workspace.held)).decode("ascii")
    return {
        "text/html": stored_view_html(png, text),
        "image/png": png,
        "text/plain": text,
        REPLAY_MIME: data,
    }


# Shown only where the notebook is trusted (JupyterLab, after it saved the file): the panel
# output just before a stored view whose live panel is gone -- the widget manager's
# "Error displaying widget: model not found" -- says instead how the live view comes back.
DEAD_PANEL = (".jp-OutputArea-child:has(+ .jp-OutputArea-child .jointlang-stored-view)"
              ":not(:has(.jointlang-view-panel)) .jupyter-widgets")
DEAD_PANEL_CAPTION = "the live 3D view was not saved: run this cell to bring it back (below, the last run)"
DEAD_PANEL_CSS = (
    f"{DEAD_PANEL} {{ visibility: hidden; font-size: 0; min-height: 0; padding: 0; }}"
    f' {DEAD_PANEL}::after {{ content: "{DEAD_PANEL_CAPTION}"; visibility: visible; font-size: 12px;'
    " opacity: 0.8; font-style: italic; }"
)


def stored_view_html(png_base64: str, text: str) -> str:
    """The stored picture as HTML: the PNG and its caption in an element the live view's style finds."""
    label = text_of(text)
    return (f'<figure class="jointlang-stored-view" style="margin: 4px 0">'
            f'<img src="data:image/png;base64,{png_base64}" alt="{label}">'
            f'<figcaption style="font-size: 12px; opacity: 0.8">{label}</figcaption>'
            f"<style>{DEAD_PANEL_CSS}</style></figure>")


class StoredView(RobotObserver):
    """The stored-view output of one ``%view`` panel, replaced at the end of every run."""

    def __init__(self, panel) -> None:
        self.panel = panel
        self.robot = panel.robot
        self.display_id = f"jointlang-stored-view-{uuid.uuid4().hex}"
        self.shown = False

    def bundle(self) -> dict:
        return stored_view_bundle(self.robot)

    def show(self) -> None:
        from IPython.display import display

        display(self.bundle(), raw=True, display_id=self.display_id)
        self.shown = True
        self.robot.observers.append(self)

    # -- robot observer ---------------------------------------------------------------
    def run_ended(self, robot) -> None:
        if self.panel.view not in robot.observers:  # a newer %view took over this panel
            robot.observers.remove(self)
            return
        from IPython.display import update_display

        try:
            bundle = self.bundle()
        except Exception:  # the stored picture must never break the student's run
            logging.getLogger(__name__).warning("the stored view could not be drawn", exc_info=True)
            return
        update_display(bundle, raw=True, display_id=self.display_id)


def panel_caption(panel) -> str:
    arm = panel.robot.arm
    return f"3D view of the arm '{arm.name}' ({arm.n} joints)"


def publish_view_panel(box) -> None:
    """Make displaying the ``%view`` box write the panel and its stored view (see the module's text)."""
    panel = box.panel
    stored = StoredView(panel)

    def display_panel() -> None:
        from IPython.display import display

        data = {WIDGET_VIEW_MIME: box._repr_mimebundle_()[WIDGET_VIEW_MIME], "text/plain": panel_caption(panel)}
        display(data, raw=True)
        stored.show()

    box._ipython_display_ = display_panel
    box.stored_view = stored


# -- the DH table ---------------------------------------------------------------------
def dh_table_html(arm) -> str:
    """The arm's DH parameters as an HTML table (what a stored ``%dh`` output shows)."""
    unit = arm.length_unit
    head = ["joint", "name", "type", "θ (deg)", f"d ({unit})", f"a ({unit})", "α (deg)", "range", "home"]
    rows = []
    for i, j in enumerate(arm.joints, start=1):
        cells = [str(i), j.name, j.type, _fmt(j.theta), _fmt(j.d), _fmt(j.a), _fmt(j.alpha),
                 f"{_fmt(j.range[0])} … {_fmt(j.range[1])} {j.unit(unit)}", f"{_fmt(j.home)} {j.unit(unit)}"]
        rows.append("<tr>" + "".join(f"<td>{text_of(c)}</td>" for c in cells) + "</tr>")
    header = "<tr>" + "".join(f"<th>{text_of(h)}</th>" for h in head) + "</tr>"
    title = text_of(f"DH parameters of '{arm.name}' (standard DH, dt = {arm.dt:g} s)")
    return (f"<table class='jointlang-dh-table'><caption>{title}</caption><thead>{header}</thead>"
            f"<tbody>{''.join(rows)}</tbody></table>")


def publish_dh_editor(box, session) -> None:
    """Make displaying the ``%dh`` box write its widget view with the table as HTML and one text line."""

    def display_editor() -> None:
        from IPython.display import display

        arm = session.robot.arm
        data = {
            WIDGET_VIEW_MIME: box._repr_mimebundle_()[WIDGET_VIEW_MIME],
            "text/html": dh_table_html(arm),
            "text/plain": f"DH editor of the arm '{arm.name}' ({arm.n} joints)",
        }
        display(data, raw=True)

    box._ipython_display_ = display_editor
