"""The ``%view`` panel's joint sliders: the kernel shows the pose, only a user's drag moves the arm.

The kernel alone writes the synced values (``values``, the pose it shows, and
``epoch``); the browser never writes them back.  A drag the user makes sends a
typed message ``{"type": "drag", "joint": i, "value": v, "epoch": e}``: so a
value the browser rounds to the slider's step, or sends late after a run, is
never taken for a move.  ``epoch`` counts the kernel's runs and arm changes: a
drag made on a page that had not yet seen the latest one (queued while a cell
ran) is dropped, since the pose it started from is gone.
"""

from __future__ import annotations

from typing import Callable

import anywidget
import traitlets

from ..resources import widgets_dir
from .browser_input import BrowserInputError, index, number


class JointSliders(anywidget.AnyWidget):
    """One slider per joint (label, range track, value, unit), drawn by ``widgets/joint_sliders.js``."""

    _esm = widgets_dir() / "joint_sliders.js"
    _css = widgets_dir() / "joint_sliders.css"

    joints = traitlets.List(traitlets.Dict(), help="Per joint: label, unit, min, max, step, tooltip.").tag(sync=True)
    values = traitlets.List(traitlets.Float(), help="The pose the kernel shows (only the kernel writes it).").tag(
        sync=True)
    disabled = traitlets.Bool(False, help="No drags (during a run, or a view no longer live).").tag(sync=True)
    epoch = traitlets.Int(0, help="Counts runs and arm changes; a drag names the one it was made in.").tag(sync=True)

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        # called with (joint index, value) for each drag the user made that passed the checks
        self.dragged: Callable[[int, float], None] | None = None
        self.stale_drags = 0

    def _handle_custom_msg(self, content, buffers) -> None:
        kind = content.get("type")
        if kind != "drag":
            raise BrowserInputError(f"the joint sliders got a message they do not understand: type {kind!r}")
        i = index(content.get("joint"), "the joint of a slider drag", len(self.joints))
        joint = self.joints[i]
        value = number(content.get("value"), f"slider {joint['label']}", joint["min"], joint["max"])
        epoch = content.get("epoch")
        if isinstance(epoch, bool) or not isinstance(epoch, int):
            raise BrowserInputError(f"a slider drag from the browser without its epoch: {epoch!r}")
        if self.disabled or epoch != self.epoch:
            self.stale_drags += 1  # made before a run or an arm change the page had not seen yet
            return
        if self.dragged is not None:
            self.dragged(i, value)


class JointSlider:
    """Read-only access to one slider (tests and the stored view read ``value``, ``min``, ...)."""

    def __init__(self, sliders: JointSliders, i: int) -> None:
        self._sliders, self._i = sliders, i

    @property
    def value(self) -> float:
        return float(self._sliders.values[self._i])

    @property
    def min(self) -> float:
        return float(self._sliders.joints[self._i]["min"])

    @property
    def max(self) -> float:
        return float(self._sliders.joints[self._i]["max"])

    @property
    def step(self) -> float:
        return float(self._sliders.joints[self._i]["step"])

    @property
    def disabled(self) -> bool:
        return bool(self._sliders.disabled)

    @property
    def description(self) -> str:
        return str(self._sliders.joints[self._i]["label"])
