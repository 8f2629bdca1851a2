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
import html
import io
import logging
import uuid

import numpy as np

from ..robot.events import RobotObserver

REPLAY_MIME = "application/vnd.jointlang.replay+json"
WIDGET_VIEW_MIME = "application/vnd.jupyter.widget-view+json"
PICTURE_SIZE = (7.2, 3.6)  # inches, for two views side by side
PICTURE_DPI = 80

LINK_COLOR = "#e0662a"
JOINT_COLOR = "#3a3f4b"
HAND_COLOR = "#d7263d"
TRACE_COLOR = "#1a6bf2"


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


def _dots(recording) -> np.ndarray:
    from .trace import dot_mask

    if recording is None or len(recording) == 0:
        return np.zeros((0, 3))
    return np.asarray(recording.hand)[dot_mask(recording, 0, len(recording))]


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


def _draw_things(ax, things, axis_b: int) -> None:
    """The table's things under the arm: their outlines from above, their extents from the side."""
    from matplotlib.patches import Polygon

    for thing in things:
        color = "#%02x%02x%02x" % tuple(thing.color)
        outline = _footprint(thing)
        if axis_b == 2:
            lo, hi = outline[:, 0].min(), outline[:, 0].max()
            z0, z1 = thing.position[2], thing.position[2] + thing.height
            outline = np.array([[lo, z0], [hi, z0], [hi, z1], [lo, z1]])
        ax.add_patch(Polygon(outline, closed=True, facecolor=color, edgecolor="#333333", linewidth=0.6, zorder=1))


def picture_png(arm, q, recording, things=()) -> bytes:
    """The arm at pose ``q`` with the run's trace and the table's ``things``, from above (x, y) and
    -- when the arm leaves its base plane -- from the side (x, z): PNG bytes.  The same arm, pose,
    recording and things give the same bytes (Agg, no timestamp in the file)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    origins = arm.frames(q)[:, :3, 3]
    dots = _dots(recording)
    reach = float(sum(abs(j.a) + abs(j.d) for j in arm.joints))
    reach += sum(max(abs(j.range[0]), abs(j.range[1])) for j in arm.joints if not j.revolute)
    limit = 1.1 * (reach or 1.0)
    if things:
        limit = max(limit, 1.05 * max(float(np.abs(_footprint(t)).max()) for t in things))
    points = np.vstack([origins, dots]) if len(dots) else origins
    views = [(0, 1, "from above (x, y)")]
    if np.ptp(points[:, 2]) > 1e-3 * limit or any(abs(j.alpha) > 1e-9 for j in arm.joints):
        views.append((0, 2, "from the side (x, z)"))

    figure = Figure(figsize=(PICTURE_SIZE[0] * len(views) / 2, PICTURE_SIZE[1]), dpi=PICTURE_DPI)
    FigureCanvasAgg(figure)
    for index, (axis_a, axis_b, title) in enumerate(views):
        ax = figure.add_subplot(1, len(views), index + 1)
        ax.set_title(title, fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(-limit, limit)
        ax.set_ylim(-limit, limit)
        ax.tick_params(labelsize=7)
        ax.grid(True, color="#dddddd", linewidth=0.6)
        _draw_things(ax, things, axis_b)
        ax.plot(origins[:, axis_a], origins[:, axis_b], color=LINK_COLOR, linewidth=4, solid_capstyle="round",
                zorder=2)
        ax.scatter(origins[:-1, axis_a], origins[:-1, axis_b], s=36, color=JOINT_COLOR, zorder=3)
        if len(dots):
            ax.scatter(dots[:, axis_a], dots[:, axis_b], s=10, color=TRACE_COLOR, zorder=4, linewidths=0)
        ax.scatter(origins[-1:, axis_a], origins[-1:, axis_b], s=44, color=HAND_COLOR, zorder=5)
    figure.suptitle(f"{arm.name} ({arm.length_unit})", fontsize=10)
    figure.tight_layout()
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
    png = base64.b64encode(picture_png(arm, q, recording, things)).decode("ascii")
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
    label = html.escape(text, quote=True)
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
    return f"3D view of the arm '{arm.name}' ({arm.n} joints); run the cell to bring back the live view"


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
        rows.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    header = "<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"
    title = html.escape(f"DH parameters of '{arm.name}' (standard DH, dt = {arm.dt:g} s)")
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
