"""How fast a run plays, decided in one place.

Three things decide ``robot.pace`` (wall seconds per simulated second, None = as
fast as possible): the ``%speed`` factor (also the live view's speed control),
``JOINTLANG_SPEED`` in the environment (``max`` forces full speed, e.g. in CI and
graders; a number is the initial factor), and whether a live view is on screen
(without one nobody watches, so runs go at full speed).  The kernel, the magics
and the view panel read and change them through one :class:`Pacing`.
"""

from __future__ import annotations

import os
from typing import Callable, Mapping

from jointlang_kernel.errors import JointLangError

__all__ = ["ENV_VAR", "FULL_SPEED", "MAX_SPEED", "MIN_SPEED", "SPEED_CHOICES", "SPEED_USAGE", "Pacing", "parse_speed"]

ENV_VAR = "JOINTLANG_SPEED"
FULL_SPEED = "max"  # the word for "as fast as possible" (%speed, JOINTLANG_SPEED, the view's menu)
SPEED_USAGE = f"%speed FACTOR|{FULL_SPEED}"
#: The live view's speed menu: (label, factor), None being full speed.
SPEED_CHOICES: tuple[tuple[str, float | None], ...] = (
    ("0.25x", 0.25), ("0.5x", 0.5), ("1x (real time)", 1.0), ("2x", 2.0), ("4x", 4.0), ("10x", 10.0), (FULL_SPEED, None),
)


MIN_SPEED, MAX_SPEED = 0.01, 1000.0   # a tick at 0.01x lasts 10 s of wall time per 0.1 s simulated


def parse_speed(text: str) -> float | None:
    """``'max'`` -> None (full speed); a number from MIN_SPEED to MAX_SPEED -> that factor."""
    text = text.strip().lower()
    if text == FULL_SPEED:
        return None
    problem = JointLangError(f"%speed takes a number from {MIN_SPEED:g} to {MAX_SPEED:g} or '{FULL_SPEED}', not '{text}'",
                             hint=f"usage: {SPEED_USAGE} (1 is real time, '{FULL_SPEED}' as fast as possible)")
    try:
        value = float(text)
    except ValueError:
        raise problem from None
    if not MIN_SPEED <= value <= MAX_SPEED:     # NaN and the infinities fail too
        raise problem
    return value


class Pacing:
    """The %speed factor, the environment's override and the live view -> ``robot.pace``."""

    def __init__(self, environ: Mapping[str, str] | None = None, *, live_view: bool = False) -> None:
        raw = (os.environ if environ is None else environ).get(ENV_VAR, "").strip().lower()
        self.forced_max = raw == FULL_SPEED
        self.factor: float | None = 1.0
        if raw and not self.forced_max:
            try:
                self.factor = parse_speed(raw)
            except JointLangError:
                pass  # an unreadable setting leaves real time
        self.live_view = live_view
        self.listeners: list[Callable[[], None]] = []  # told when the factor changes (the views' speed controls)

    @property
    def pace(self) -> float | None:
        """Wall seconds per simulated second, or None for full speed."""
        if not self.live_view or self.forced_max or self.factor is None:
            return None
        return 1.0 / self.factor

    @property
    def label(self) -> str:
        return FULL_SPEED if self.factor is None else f"{self.factor:g}x"

    def apply(self, robot) -> None:
        if robot is not None:
            robot.pace = self.pace

    def set_factor(self, factor: float | None, robot=None) -> None:
        self.factor = factor
        self.apply(robot)
        for listener in list(self.listeners):
            listener()

    def view_shown(self, robot=None) -> None:
        self.live_view = True
        self.apply(robot)
