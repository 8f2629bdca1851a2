"""What a saved notebook keeps of its views: pictures, captions, tables, and the runs to replay.

A live view is an ipywidgets model that lives in the kernel, so a notebook
opened without it (a saved file, ``jupyter nbconvert --to html``, GitHub) would
show only the widgets' Python text.  So each ``%view`` writes two outputs:

* the panel itself -- the widget view, with a one-line caption as its
  ``text/plain``;
* a *stored view* -- a picture of the arm (links, joints, hand, trace, drawn
  from the DH frames over the table's objects and obstacles: :mod:`.picture`) as
  the image of its ``text/html`` (an SVG in a ``<figure class="jointlang-stored-view">``
  with its caption; no ``image/svg+xml`` output of its own, which nbconvert's LaTeX and PDF
  exports would need Inkscape for: they show the caption), a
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
import logging
import uuid

from ..robot.events import RobotObserver
from .markup import text as text_of
from .picture import picture_svg

REPLAY_MIME = "application/vnd.jointlang.replay+json"
WIDGET_VIEW_MIME = "application/vnd.jupyter.widget-view+json"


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
    svg = picture_svg(arm, q, recording, things, robot.workspace.held)
    return {
        "text/html": stored_view_html(svg, text),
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


def stored_view_html(svg: str, text: str) -> str:
    """The stored picture as HTML: the SVG as an image (its own document: nothing in it can reach the
    page, and a page's sanitizer keeps an ``<img>``) and its caption, in an element the live view's
    style finds."""
    label = text_of(text)
    picture = base64.b64encode(svg.encode("utf-8")).decode("ascii")
    return (f'<figure class="jointlang-stored-view" style="margin: 4px 0">'
            f'<img src="data:image/svg+xml;base64,{picture}" alt="{label}">'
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
