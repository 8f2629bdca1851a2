"""The recording of a run: one sample at t = 0 and one per tick.

Each sample holds every joint's position, velocity and the acceleration
applied in that tick (0 for the t = 0 sample), the hand position, whether the
trace was on, and -- for an arm with a sheet of paper -- whether the pen left ink.
Beside what the arm did it keeps what the polynomials commanded (velocity, and
the position it leads to) and where the acceleration limit held a joint back,
so plots, exports and the end-of-run notes can show the difference.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.robot.arm import Arm, Paper


class HeldBack(NamedTuple):
    """How the acceleration limit held one joint back during a run."""

    joint: int             # 0-based
    seconds: float         # simulated time spent at the clamp
    commanded_end: float   # where the polynomials lead by the end of the run
    actual_end: float      # where the joint ended


class _Filled:
    """A recording's column: the filled part of its growing buffer (``_<name>``), read-only in
    spirit (a view, no copy)."""

    def __init__(self, doc: str) -> None:
        self.__doc__ = doc

    def __set_name__(self, owner, name: str) -> None:
        self.buffer = "_" + name

    def __get__(self, recording, owner=None):
        if recording is None:
            return self
        return getattr(recording, self.buffer)[: recording._n]


@dataclass
class Recording:
    """The samples of one run, stored in growing arrays (views are returned, never copies)."""

    arm_name: str
    joint_names: tuple[str, ...]
    joint_units: tuple[str, ...]
    length_unit: str
    dt: float
    paper: Paper | None = None
    end_reason: str | None = None  # "done", "stopped", "limit", "estop", "cap", "error"; None while running
    message: str = ""
    _n: int = field(default=0, repr=False)
    _t: np.ndarray = field(default=None, repr=False)
    _pos: np.ndarray = field(default=None, repr=False)
    _vel: np.ndarray = field(default=None, repr=False)
    _acc: np.ndarray = field(default=None, repr=False)
    _hand: np.ndarray = field(default=None, repr=False)
    _traced: np.ndarray = field(default=None, repr=False)
    _cmd_vel: np.ndarray = field(default=None, repr=False)
    _cmd_pos: np.ndarray = field(default=None, repr=False)
    _held: np.ndarray = field(default=None, repr=False)
    max_accel: tuple[float, ...] = ()
    object_kinds: list[str] = field(default_factory=list)   # "object 1 (box)", "obstacle 2 (box)", ... by id
    _objects: np.ndarray = field(default=None, repr=False)  # (capacity, M, 4): x, y, z, yaw of each thing

    @classmethod
    def for_arm(cls, arm: Arm) -> "Recording":
        return cls(
            arm_name=arm.name,
            joint_names=tuple(j.name for j in arm.joints),
            joint_units=tuple(j.unit(arm.length_unit) for j in arm.joints),
            length_unit=arm.length_unit,
            dt=arm.dt,
            paper=arm.paper,
            max_accel=tuple(float(j.max_accel) for j in arm.joints),
        )

    def __post_init__(self) -> None:
        if self._t is None:
            self._allocate(64)

    def _allocate(self, capacity: int) -> None:
        j = len(self.joint_names)
        old = self._n
        grown = {
            "_t": np.empty(capacity),
            "_pos": np.empty((capacity, j)),
            "_vel": np.empty((capacity, j)),
            "_acc": np.empty((capacity, j)),
            "_hand": np.empty((capacity, 3)),
            "_traced": np.empty(capacity, dtype=bool),
            "_cmd_vel": np.empty((capacity, j)),
            "_cmd_pos": np.empty((capacity, j)),
            "_held": np.empty((capacity, j), dtype=bool),
        }
        grown["_objects"] = np.full((capacity, 0 if self._objects is None else self._objects.shape[1], 4), np.nan)
        for name, arr in grown.items():
            prev = getattr(self, name)
            if prev is not None and old:
                arr[:old] = prev[:old]
            setattr(self, name, arr)

    def _widen_objects(self, count: int) -> None:
        """Room for ``count`` things (one placed during the run): earlier samples have NaN for it."""
        if count > self._objects.shape[1]:
            wider = np.full((self._objects.shape[0], count, 4), np.nan)
            wider[:, : self._objects.shape[1]] = self._objects
            self._objects = wider

    def append(self, t, pos, vel, acc, hand, traced, *, cmd_vel=None, cmd_pos=None, held=None, objects=None) -> None:
        """Add a block of samples (arrays with one row per sample).

        Without ``cmd_vel``/``cmd_pos`` the samples are taken as commanded exactly as they
        happened (and then, without ``held``, as never held back): a recording put together
        by hand rather than by the simulator.  ``objects`` (samples, M, 4) are the positions
        (bottom centre) and yaws of the workspace's things at each sample.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        m = t.shape[0]
        need = self._n + m
        if need > self._t.shape[0]:
            self._allocate(max(need, 2 * self._t.shape[0]))
        sl = slice(self._n, need)
        self._t[sl] = t
        self._pos[sl] = pos
        self._vel[sl] = vel
        self._acc[sl] = acc
        self._hand[sl] = hand
        self._traced[sl] = traced
        self._cmd_vel[sl] = vel if cmd_vel is None else cmd_vel
        self._cmd_pos[sl] = pos if cmd_pos is None else cmd_pos
        self._held[sl] = False if held is None else held
        if objects is not None:
            objects = np.asarray(objects, dtype=float)
            self._widen_objects(objects.shape[1])
            self._objects[sl, : objects.shape[1]] = objects
        self._n = need

    def truncate(self, n: int) -> None:
        """Keep only the first ``n`` samples (an emergency stop in the middle of a block)."""
        self._n = max(0, min(self._n, int(n)))

    def __len__(self) -> int:
        return self._n

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    t = _Filled("(N,) the time of each sample, in s.")
    pos = _Filled("(N, J) each joint's position at each sample.")
    vel = _Filled("(N, J) each joint's velocity at each sample.")
    acc = _Filled("(N, J) each joint's acceleration at each sample.")
    hand = _Filled("(N, 3) the hand (the origin of the last frame) at each sample.")
    traced = _Filled("(N,) bool: the trace was on at this sample.")
    cmd_vel = _Filled("(N, J) the velocity the polynomials asked for at each sample (0 where none was active).")
    cmd_pos = _Filled("(N, J) the position the polynomials lead to: the start pose plus their exact integral so far.")
    held = _Filled("(N, J) bool: at this tick the joint needed more than its acceleration limit.")
    objects = _Filled("(N, M, 4): each thing's bottom centre x, y, z and yaw (degrees) at each sample, by id.")

    def held_back(self) -> list[HeldBack]:
        """Every joint the acceleration limit held back during the run, in joint order."""
        if self._n == 0:
            return []
        ticks = self.held.sum(axis=0)
        return [HeldBack(j, float(ticks[j]) * self.dt, float(self.cmd_pos[-1, j]), float(self.pos[-1, j]))
                for j in np.flatnonzero(ticks).tolist()]

    @property
    def ink(self) -> np.ndarray:
        """Samples where the pen touched the paper while the trace was on (all False without paper)."""
        return self.ink_between(0, self._n)

    def ink_between(self, start: int, stop: int) -> np.ndarray:
        """:attr:`ink` of the samples in [start, stop) only (a live view's chunk of dots)."""
        start, stop = max(0, start), min(stop, self._n)
        if self.paper is None or stop <= start:
            return np.zeros(max(0, stop - start), dtype=bool)
        return self.traced[start:stop] & self.paper.contact(self.hand[start:stop])

    @property
    def duration(self) -> float:
        return float(self.t[-1]) if self._n else 0.0


def _amount(value: float, unit: str) -> str:
    value = round(value, 1) + 0.0   # never "-0.0"
    return f"{value:.1f}°" if unit == "deg" else f"{value:.1f} {unit}"


def held_back_note(rec: Recording, held: HeldBack) -> str:
    """The sentence that tells a student how the limit changed one joint's motion."""
    j, unit = held.joint, rec.joint_units[held.joint]
    limit = f"{rec.max_accel[j]:g}°/s²" if unit == "deg" else f"{rec.max_accel[j]:g} {unit}/s²"
    seconds = round(held.seconds, 6)
    return (f"joint {j + 1} ({rec.joint_names[j]}) was held back by its {limit} limit for {seconds:g} s and "
            f"ended {_amount(abs(held.actual_end - held.commanded_end), unit)} from where its polynomials "
            f"lead ({_amount(held.commanded_end, unit)})")
