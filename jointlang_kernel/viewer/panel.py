"""``%view``: the 3D arm beside its controls (the paper's Figure 4).

One slider per joint bounded by its range (disabled during a run and following
the arm frame by frame, moving the arm when dragged), Home and Reset, trace
on/off and "keep earlier traces" (else each run draws a fresh trace), frame
axes, the %speed factor, a readout of the joint values and the hand position,
and -- after a run -- a replay slider with a play button and a clock to scrub
through the recorded motion.  ``%camera`` puts the camera's picture in a pane
beside the canvas (see :mod:`.camera_view`).
The panel is a few comm models only: a Box holding the 3D view and one widget
for all the controls (:mod:`.controls`), the three sharing one Layout (their
flex styling is in ``widgets/view_controls.css``).
Everything a student can do wrong here ends as a one-line message in the
panel, never as a traceback.
"""

from __future__ import annotations

import itertools
import threading
import time
from typing import Callable

import ipywidgets as W

from ..errors import JointLangError
from ..pacing import SPEED_CHOICES, Pacing
from ..robot.events import RobotObserver
from .browser_input import guard_messages
from .camera_view import take_picture
from .controls import JointSlider, ViewControls
from .live import LIVE_PANELS_PER_SESSION, _panels, live_panels, register  # noqa: F401  (_panels: tests)
from .view import WidgetView
from .widget import ArmViewWidget

# Before t = 0 of a paced run, the wall-clock seconds to wait for a page to say it has a view of
# the panel (none: no browser shows it, nothing to wait for), then for a view to draw.
FRONT_END_WAIT = 0.5
DRAWING_WAIT = 2.0
# At the end of the %view that shows a panel (paced runs): the seconds from the model's comm_open
# for a page to make it (at least FRONT_END_WAIT from the question; only FRONT_END_WAIT once an
# earlier %view of the kernel found no page and none ever answered), then for a view of it to draw.
# A fresh page first loads meshcat's viewer (about 1 s; 6 to 8 s measured with the page's CPU
# slowed six times), so the cells after %view -- Run All -- start their runs with the view drawing.
SHOWN_FRONT_END_WAIT = 3.0
SHOWN_DRAWING_WAIT = 10.0
_run_ids = itertools.count(1)
_views_asked = itertools.count()  # how many %view cells asked (the first may meet a page still loading)


def _fmt(x: float) -> str:
    return f"{x:.2f}".rstrip("0").rstrip(".") if abs(x) < 1e6 else f"{x:.4g}"


def guarded(controls: ViewControls):
    """Wrap a callback so a student's mistake shows in the controls' status line instead of a traceback."""

    def wrap(func: Callable) -> Callable:
        def run(*args, **kwargs):
            try:
                with controls.hold_sync():
                    controls.status, controls.hint = "", ""
                return func(*args, **kwargs)
            except JointLangError as err:
                _say(controls, err.message, err.hint)
            except Exception as exc:  # a bug in the package; still no traceback for the student
                _say(controls, f"internal error: {type(exc).__name__}: {exc}",
                     "this is a bug in JointLang, not in your code")
        return run

    return wrap


def _say(controls: ViewControls, message: str, hint: str | None) -> None:
    with controls.hold_sync():
        controls.status, controls.hint = message, hint or ""


class ViewPanel(RobotObserver):
    """The widgets of one ``%view`` and the robot observer that keeps them in step."""

    def __init__(self, session, *, pacing: Pacing | None = None, height: int = 440) -> None:
        self.session = session
        self.robot = session.robot
        self.pacing = pacing if pacing is not None else Pacing(live_view=True)
        # One Layout model for the root and both children: the flex styling is in view_controls.css.
        layout = W.Layout()
        self.widget = ArmViewWidget(height=height, layout=layout)
        self.widget.add_class("jointlang-panel-view")
        self.view = WidgetView(self.robot, self.widget)
        self.controls = ViewControls(layout=layout, trace=self.robot.trace, keep=self.robot.keep_traces)
        self.controls.add_class("jointlang-panel-controls")
        self._guard = guarded(self.controls)
        self.controls.acted = self._guard(self._acted)
        self.sliders: list[JointSlider] = []
        self.speeds = dict(SPEED_CHOICES)
        self.pacing.listeners.append(self._pacing_changed)
        # Side by side while the output is wide enough for both (~900 px); narrower, the controls
        # wrap under the canvas and take the whole width (sliders with long tracks).
        self.root = W.Box([self.widget, self.controls], layout=layout)
        self.root.add_class("jointlang-view-panel")
        self.view.frame_listeners.append(self._frame_shown)
        with self.controls.hold_sync():  # the whole first state in one message
            self.controls.speed = self._speed_label(self.pacing.factor)  # may add the factor to the menu
            self.controls.speeds = list(self.speeds)
            self._build_sliders()
            self._update_readout(self.robot.q)
            self._update_replay()
        self.widget.camera_requested = self._guard(self._refresh_camera)
        self._guard_browser_messages()
        self.robot.observers.extend((self.view, self))

    def _refuse(self, err: JointLangError) -> None:
        """A message from the browser that was refused: said in the panel."""
        _say(self.controls, err.message, err.hint)

    def _guard_browser_messages(self) -> None:
        """Every widget of the panel takes from the browser only what passes the checks."""
        guard_messages(self.controls, self._refuse, accepts_updates=False)
        guard_messages(self.widget, self._refuse, accepts_updates=False)

    # -- building ---------------------------------------------------------------------
    def _build_sliders(self) -> None:
        arm = self.robot.arm
        joints = []
        for i, joint in enumerate(arm.joints):
            lo, hi = float(joint.range[0]), float(joint.range[1])
            unit = joint.unit(arm.length_unit)
            step = 0.5 if joint.type == "revolute" else max((hi - lo) / 400.0, 1e-4)
            joints.append({"label": f"{i + 1} {joint.name}", "unit": unit, "min": lo, "max": hi, "step": step,
                           "tooltip": f"joint {i + 1} ({unit}), range [{_fmt(lo)}, {_fmt(hi)}]"})
        with self.controls.hold_sync():
            self.controls.arm = arm.name
            self.controls.joints = joints
            self.controls.values = self._clamped(self.robot.q)
            self.controls.epoch += 1
        self.sliders = [JointSlider(self.controls, i) for i in range(len(joints))]

    def _clamped(self, q) -> list[float]:
        """The pose as the sliders show it (each value inside its slider's range)."""
        return [float(min(max(float(v), float(j.range[0])), float(j.range[1]))) for j, v in zip(self.robot.arm.joints, q)]

    def _update_readout(self, q, t: float | None = None) -> None:
        arm = self.robot.arm
        hand = arm.hand(q)
        self.controls.readout = {
            "rows": [[str(i + 1), j.name, _fmt(float(v)), j.unit(arm.length_unit)]
                     for i, (j, v) in enumerate(zip(arm.joints, q))],
            "hand": f"hand = ({', '.join(_fmt(float(c)) for c in hand)}) {arm.length_unit}",
            "clock": f"t = {t:.2f} s (running)" if t is not None else "",
        }

    def _update_replay(self) -> None:
        rec = self.robot.recording
        n = len(rec) if rec is not None else 0
        usable = n > 1 and rec.n_joints == len(self.robot.arm.joints)
        with self.controls.hold_sync():
            self.controls.replay_frames = n if usable else 0
            self.controls.replay_frame = max(n - 1, 0) if usable else 0
            if usable:
                self.controls.replay_interval = max(10, int(round(1000 * float(rec.dt))))
                self._show_replay_clock(n - 1)
            else:
                self.controls.replay_label = "replay: run a program first"

    def _show_replay_clock(self, k: int) -> None:
        """The replay's clock: the time of sample ``k`` since the run began (the run's end time at the end)."""
        rec = self.robot.recording
        start, end = float(rec.t[0]), float(rec.t[-1])
        t = float(rec.t[min(max(k, 0), len(rec) - 1)])
        self.controls.replay_label = f"replay: t = {t - start:.2f} s of {end - start:.2f} s"

    def _set_sliders(self, q) -> None:
        self.controls.values = self._clamped(q)

    # -- the user's actions (checked by ViewControls) ----------------------------------
    def _acted(self, kind: str, value) -> None:
        getattr(self, f"_on_{kind}")(value)

    def _on_drag(self, joint_value) -> None:
        """The user dragged slider ``i`` to ``value`` (already checked: finite, in the joint's range)."""
        i, value = joint_value
        q = [float(v) for v in self.robot.q]
        q[i] = value
        try:
            self.robot.set_pose(q)
        except JointLangError:
            self._set_sliders(self.robot.q)  # refused (a collision): the sliders show where the arm stayed
            raise

    def _on_home(self, _value) -> None:
        self.robot.set_pose(list(self.robot.arm.home()))

    def _on_reset(self, _value) -> None:
        self.robot.set_pose(list(self.robot.arm.home()))
        self.view.clear_trace()
        self.view.set_overlay("")

    def _on_trace(self, on: bool) -> None:
        self.robot.set_trace(on)  # every view and panel hears of it (trace_changed)

    def _on_keep(self, on: bool) -> None:
        self.robot.keep_traces = on
        self.robot.set_trace(self.robot.trace)  # every view and panel hears of it

    def _on_axes(self, on: bool) -> None:
        self.view.set_axes(on)
        self.controls.axes = on

    def _on_speed(self, label: str) -> None:
        self.pacing.set_factor(self.speeds[label], self.robot)  # the listeners show it (_pacing_changed)

    def _on_replay(self, k: int) -> None:
        if self.view.running:
            return
        self.view.show_sample(k)
        with self.controls.hold_sync():
            self.controls.replay_frame = k
            self._show_replay_clock(k)

    def _speed_label(self, factor: float | None) -> str:
        """The menu entry of ``factor``, added to the menu when %speed set one it lacks."""
        label = next((label for label, value in self.speeds.items() if value == factor), None)
        if label is None:
            label = f"{factor:g}x"
            self.speeds = dict(sorted([*self.speeds.items(), (label, factor)],
                                      key=lambda kv: float("inf") if kv[1] is None else kv[1]))
        return label

    def _pacing_changed(self) -> None:
        """%speed (or another view's control) changed the factor: show it."""
        label = self._speed_label(self.pacing.factor)
        with self.controls.hold_sync():
            self.controls.speeds = list(self.speeds)
            self.controls.speed = label

    def _frame_shown(self, q, t: float) -> None:
        """Follow a live run: the sliders and the readout together, in one message at every frame
        the view sends (the stream's throttle)."""
        with self.controls.hold_sync():
            self._set_sliders(q)
            self._update_readout(q, t)

    # -- the camera pane ----------------------------------------------------------------
    def show_camera(self, picture) -> None:
        """Show a :class:`.camera_view.CameraPicture` in the pane beside the canvas."""
        with self.widget.hold_sync():
            self.widget.camera_png = picture.png()
            self.widget.camera_caption = picture.caption

    def _refresh_camera(self) -> None:
        self.show_camera(take_picture(self.robot))

    def _keep_camera_current(self) -> None:
        """Retake the pane's picture when a run ends or the table changes, so that it never shows a
        moment the arm and the objects have left (a pane that %camera never filled stays empty)."""
        if self.widget.camera_png:
            self._guard(self._refresh_camera)()

    # -- robot observer ---------------------------------------------------------------
    def arm_changed(self, robot) -> None:
        with self.widget.hold_sync():  # a picture of the old arm would mislead
            self.widget.camera_png = b""
            self.widget.camera_caption = ""
        with self.controls.hold_sync():
            self._build_sliders()
            self._update_readout(robot.q)
            self._update_replay()

    def pose_changed(self, robot) -> None:
        with self.controls.hold_sync():
            self._set_sliders(robot.q)
            self._update_readout(robot.q)

    def trace_changed(self, robot) -> None:
        with self.controls.hold_sync():
            self.controls.trace = robot.trace
            self.controls.keep = robot.keep_traces

    def run_started(self, robot) -> None:
        with self.controls.hold_sync():
            self.controls.running = True
            self.controls.epoch += 1  # a drag or replay frame made before the run is not applied after it
        live = live_panels(robot)
        if robot.pace and live and live[-1] is self:
            self._wait_for_a_drawing_view([p.widget for p in live])

    def wait_until_shown(self) -> None:
        """At the end of the %view that shows the panel, when runs are paced: hold the cell until a
        view of it draws (a fresh page may still be loading the viewer), at most SHOWN_DRAWING_WAIT
        seconds, silently (a run that still finds no drawing view says so)."""
        if self.pacing.pace and self.widget.has_lane:
            front_end_by = time.monotonic() + FRONT_END_WAIT
            if next(_views_asked) == 0 or ArmViewWidget.a_page_answered.is_set():
                front_end_by = max(front_end_by, self.widget.opened + SHOWN_FRONT_END_WAIT)
            self._drawing_within([self.widget], front_end_by, SHOWN_DRAWING_WAIT)

    def _wait_for_a_drawing_view(self, widgets) -> None:
        """Hold a paced run before t = 0 until a view of it draws (a fresh page may still be
        loading the viewer), at most DRAWING_WAIT seconds; then it runs anyway and says so.
        Only wall time passes: the run's simulated time starts at 0 whenever it starts."""
        if self._drawing_within(widgets, time.monotonic() + FRONT_END_WAIT, DRAWING_WAIT) is not False:
            return
        note = (f"warning: the 3D view was not drawing after {DRAWING_WAIT:g} s; the run started without it, "
                "so its first moments may not be shown (the replay slider shows them)")
        self.session.warn(note)

    @staticmethod
    def _drawing_within(widgets, front_end_by: float, seconds: float) -> bool | None:
        """Ask the views of ``widgets`` whether one draws and wait for the answer: True when one does,
        None when no page made any of them by ``front_end_by`` (monotonic time: nobody to wait for),
        False when none drew within ``seconds``."""
        widgets = [w for w in widgets if w.has_lane]
        if not widgets:
            return None
        drawing = threading.Event()
        run_id = next(_run_ids)
        for widget in widgets:
            widget.ask_drawing(run_id, drawing)
        start = time.monotonic()
        while not any(w.front_end_seen.is_set() for w in widgets):
            if drawing.wait(0.02):
                return True
            if time.monotonic() >= front_end_by:
                return None
        return drawing.wait(max(0.0, seconds - (time.monotonic() - start)))

    def run_ended(self, robot) -> None:
        with self.controls.hold_sync():
            self.controls.running = False
            self._set_sliders(robot.q)
            self._update_readout(robot.q)
            self._update_replay()
        self._keep_camera_current()

    def scene_changed(self, robot) -> None:
        self._keep_camera_current()

    def detach(self) -> None:
        """Stop following the robot (a newer panel took over); every control is disabled."""
        for observer in (self.view, self):
            if observer in self.robot.observers:
                self.robot.observers.remove(observer)
        if self._pacing_changed in self.pacing.listeners:
            self.pacing.listeners.remove(self._pacing_changed)
        self.view.set_overlay("this view is no longer live: a newer %view shows the arm")
        self.controls.retired = (f"no longer live: only the {LIVE_PANELS_PER_SESSION} newest %view panels follow "
                                 "the arm, and newer ones were shown since; use the newest, or run %view again")
        self.widget.camera_requested = None  # its camera pane keeps the last picture it was given


def view_panel(session, *, pacing: Pacing | None = None) -> W.Box:
    """The ``%view`` panel for ``session``; its speed control changes ``pacing`` (the kernel's, or its own)."""
    panel = ViewPanel(session, pacing=pacing)
    for retired in register(session.robot, panel):
        retired.detach()
    panel.root.panel = panel  # reachable from the returned widget (tests, the kernel)
    return panel.root
