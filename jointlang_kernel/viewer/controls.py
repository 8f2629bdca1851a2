"""The ``%view`` panel's controls, one widget: the kernel shows the state, only a user's action changes it.

The kernel alone writes the synced traits (the pose, the readout, the checkboxes,
the speed, the replay's frame and clock, the status line); the browser never
writes them back.  Each thing a user does sends one typed message, checked here
before the panel acts on it (:mod:`.browser_input`)::

    {"type": "drag", "joint": i, "value": v, "epoch": e}    a joint slider
    {"type": "home"} / {"type": "reset"}                     the buttons
    {"type": "trace" | "keep" | "axes", "value": bool}      the checkboxes
    {"type": "speed", "label": "2x"}                         the speed menu
    {"type": "replay", "frame": k, "epoch": e}               the replay slider and its play timer

So a value the browser rounds to a slider's step, or sends late after a run, is
never taken for a move.  ``epoch`` counts the kernel's runs and arm changes: a
drag or a replay frame made on a page that had not yet seen the latest one
(queued while a cell ran) is dropped, since the pose or the recording it
started from is gone.  One widget instead of some fifty ipywidgets models keeps
a ``%view`` cheap for the kernel and for the page.
"""

from __future__ import annotations

from typing import Callable

import anywidget
import traitlets

from ..resources import widgets_dir
from .browser_input import BrowserInputError, choice, flag, index, number

ACTIONS = ("drag", "home", "reset", "trace", "keep", "axes", "speed", "replay")


class ViewControls(anywidget.AnyWidget):
    """Title, joint sliders, Home/Reset, trace/keep/axes, speed, readout, replay and status of a panel,
    drawn by ``widgets/view_controls.js`` (every string shown as text)."""

    _esm = widgets_dir() / "view_controls.js"
    _css = widgets_dir() / "view_controls.css"

    arm = traitlets.Unicode("", help="The arm's name, the panel's title.").tag(sync=True)
    joints = traitlets.List(traitlets.Dict(), help="Per joint: label, unit, min, max, step, tooltip.").tag(sync=True)
    values = traitlets.List(traitlets.Float(), help="The pose the kernel shows (only the kernel writes it).").tag(
        sync=True)
    epoch = traitlets.Int(0, help="Counts runs and arm changes; a drag or replay frame names the one it was made in.").tag(
        sync=True)
    readout = traitlets.Dict(
        help="The readout: 'rows' [number, name, value, unit] per joint, 'hand' (its position), "
             "'clock' ('t = 1.00 s (running)' during a run, else '').").tag(sync=True)
    trace = traitlets.Bool(False, help="The robot draws a trace of the hand.").tag(sync=True)
    keep = traitlets.Bool(False, help="Each run's trace is added to the earlier ones (else a fresh one).").tag(
        sync=True)
    axes = traitlets.Bool(False, help="The 3D view draws each joint's frame axes.").tag(sync=True)
    speeds = traitlets.List(traitlets.Unicode(), help="The speed menu's labels, slowest first ('max' last).").tag(
        sync=True)
    speed = traitlets.Unicode("", help="The speed menu's label of the current %speed factor.").tag(sync=True)
    replay_frames = traitlets.Int(0, help="Samples of the last run on the replay slider (under 2: no replay).").tag(
        sync=True)
    replay_frame = traitlets.Int(0, help="The sample the 3D view shows of the last run.").tag(sync=True)
    replay_interval = traitlets.Int(100, help="Milliseconds between two samples under the play button "
                                              "(the recording's sample time).").tag(sync=True)
    replay_label = traitlets.Unicode("replay: run a program first", help="The replay's clock line.").tag(sync=True)
    running = traitlets.Bool(False, help="A run is on: no drag, Home, Reset or replay.").tag(sync=True)
    retired = traitlets.Unicode("", help="Why this panel no longer follows the arm ('' while live); "
                                         "every control is disabled then.").tag(sync=True)
    status = traitlets.Unicode("", help="The refused action or message, one line ('' after one that went well).").tag(
        sync=True)
    hint = traitlets.Unicode("", help="A hint under the status line ('' for none).").tag(sync=True)

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        # called with (action, value) for each user's action that passed the checks: ("drag", (i, v)),
        # ("home", None), ("reset", None), ("trace"|"keep"|"axes", bool), ("speed", label), ("replay", k)
        self.acted: Callable[[str, object], None] | None = None
        self.stale = 0  # actions made before a run or an arm change the page had not seen yet, or on a retired panel

    def _handle_custom_msg(self, content, buffers) -> None:
        kind = content.get("type")
        if kind not in ACTIONS:
            raise BrowserInputError(f"the view's controls got a message they do not understand: type {kind!r}")
        if kind == "drag":
            i = index(content.get("joint"), "the joint of a slider drag", len(self.joints))
            joint = self.joints[i]
            value: object = (i, number(content.get("value"), f"slider {joint['label']}", joint["min"], joint["max"]))
        elif kind in ("trace", "keep", "axes"):
            value = flag(content.get("value"), {"trace": "the trace checkbox", "keep": "the keep-traces checkbox",
                                                "axes": "the frame-axes checkbox"}[kind])
        elif kind == "speed":
            value = choice(content.get("label"), "the speed", self.speeds)
        elif kind == "replay":
            if self.replay_frames < 2:
                self.stale += 1  # no recording (any more): a frame of an older one
                return
            value = index(content.get("frame"), "the replay frame", self.replay_frames)
        else:
            value = None
        if kind in ("drag", "replay"):
            epoch = content.get("epoch")
            if isinstance(epoch, bool) or not isinstance(epoch, int):
                raise BrowserInputError(f"a {'slider drag' if kind == 'drag' else 'replay frame'} from the browser "
                                        f"without its epoch: {epoch!r}")
            if epoch != self.epoch:
                self.stale += 1
                return
        if self.retired or (self.running and kind in ("drag", "home", "reset", "replay")):
            self.stale += 1
            return
        if self.acted is not None:
            self.acted(kind, value)


class JointSlider:
    """Read-only access to one joint's slider (tests read ``value``, ``min``, ...)."""

    def __init__(self, controls: ViewControls, i: int) -> None:
        self._controls, self._i = controls, i

    @property
    def value(self) -> float:
        return float(self._controls.values[self._i])

    @property
    def min(self) -> float:
        return float(self._controls.joints[self._i]["min"])

    @property
    def max(self) -> float:
        return float(self._controls.joints[self._i]["max"])

    @property
    def step(self) -> float:
        return float(self._controls.joints[self._i]["step"])

    @property
    def disabled(self) -> bool:
        return bool(self._controls.running or self._controls.retired)

    @property
    def description(self) -> str:
        return str(self._controls.joints[self._i]["label"])
