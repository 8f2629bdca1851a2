"""The virtual arm: its joint state, controller queues, simulator and recording, and the guards on them
(the run loop itself is ``robot/run.py``; what observers are told, ``robot/events.py``).

Time rules (simulated time only; the wall clock is used for nothing but pacing):

* Statements take no simulated time.  ``start()`` (StartTimer) starts a run at t = 0 and
  records the t = 0 sample; ticks k = 1, 2, ... happen at t_k = k·dt.
* ``wait(s)`` advances the run by ``ceil(s/dt)`` ticks (with a 1e-9 tolerance, so 0.3 s is
  3 ticks at dt = 0.1); a run that StopTimerAt ends during the wait ends the wait there.
  Waiting while no run is in progress is an error.
* ``finish()`` (the program ended) runs on until the end rule: with StopTimerAt(T), the first
  tick with t_k >= T - 1e-9; otherwise the first tick at which every queue is used up and
  every |v| <= 1e-9.  A run reaching ``MAX_RUN_SECONDS`` (2 h simulated) stops with an error.
* A limit-switch trip ends the run at that tick (its out-of-range sample is recorded);
  the arm stays there with v = 0 and ``start()`` refuses until every joint is back in range.
* When a run ends, the queues and the StopTimerAt time are cleared and every velocity is 0.
* A collision (``robot/collision.py``) stops a run like a limit switch: the touching sample is
  recorded, the arm stays there, and ``start()`` refuses until the arm is moved clear.  The held
  object moves rigidly with the hand on every tick, ``set_joint`` and ``set_pose``.
* Outside runs, ``set_joint`` and ``set_pose`` (SetJointAngle, %pose, the sliders) refuse a pose at
  which a link or the held object would touch something it does not touch already, as they refuse a
  value outside a joint's range: the arm stays where it was.  (So an arm a collision stopped can be
  moved out of the contact step by step.)
"""

from __future__ import annotations

from typing import Callable

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import EmergencyStop, JointLangRuntimeError, LimitSwitchError
from jointlang_kernel.robot.arm import Arm
from jointlang_kernel.robot.camera import reach
from jointlang_kernel.robot import run
from jointlang_kernel.robot.collision import TABLE, can_collide, first_hit, touching
from jointlang_kernel.robot.controller import MAX_QUEUED, Controller
from jointlang_kernel.robot.events import RobotObserver
from jointlang_kernel.robot.models import load_arm, shipped_arm
from jointlang_kernel.robot.recording import Recording
from jointlang_kernel.robot.run import fmt as _fmt
from jointlang_kernel.robot.simulator import LIMIT_TOLERANCE, Simulator, tick_time
from jointlang_kernel.robot.workspace import Workspace


class Robot:
    """One simulated arm; its observers (``robot/events.py``) are told of every change."""

    def __init__(self, arm: Arm | str = "two_link_planar") -> None:
        self.observers: list[RobotObserver] = []
        self.pace: float | None = None
        self.trace = False
        self.keep_traces = False  # views keep earlier runs' trace dots (%trace keep); else each run starts fresh
        self.workspace = Workspace()
        if isinstance(arm, str) and shipped_arm(arm) is not None:
            self._shipped = arm   # loaded on first use (__getattr__): a program that never uses the arm needs no numpy
        else:
            self._set_arm(load_arm(arm) if isinstance(arm, str) else arm)   # a file's errors come now

    @property
    def loaded(self) -> bool:
        """Whether the arm is loaded (a shipped arm is loaded when the robot is first used)."""
        return "_shipped" not in self.__dict__

    def __getattr__(self, name: str):
        """Reached only for a name the robot lacks: before a shipped arm is loaded, every name
        ``_set_arm`` makes (``arm``, ``q``, ``controller``, ``running`` ...); so load it, and answer."""
        shipped = self.__dict__.get("_shipped")
        if shipped is None:
            raise AttributeError(f"'{type(self).__name__}' object has no attribute '{name}'")
        self._set_arm(load_arm(shipped))
        del self.__dict__["_shipped"]
        return getattr(self, name)

    # ---- arm and pose ----------------------------------------------------------------------
    def _set_arm(self, arm: Arm) -> None:
        self.arm = arm
        self.q = arm.home()
        self.v = np.zeros(arm.n)
        self.commanded_q = self.q.copy()   # where the polynomials lead, during a run
        self.controller = Controller(arm.n)
        self.simulator = Simulator(arm)
        self.recording: Recording | None = None
        self.running = False
        self.k = 0
        self.stop_time: float | None = None
        self.trip: LimitSwitchError | None = None

    def load_arm(self, arm: Arm | str) -> Arm:
        """Replace the arm (a run in progress is not allowed); the pose goes to the new arm's home."""
        if self.running:
            raise JointLangRuntimeError("cannot change the arm while a run is in progress")
        self._set_arm(load_arm(arm) if isinstance(arm, str) else arm)
        self._seat_on_table()
        self.notify(lambda o: o.arm_changed(self))
        return self.arm

    def _seat_on_table(self) -> None:
        """A new arm may have another table height: every thing is set down on its table, the gripper opened."""
        ws = self.workspace
        ws.held, ws.held_offset, ws.closed = 0, None, False
        for thing in list(ws.things):
            ws.move(thing.id, (thing.position[0], thing.position[1], self.arm.table_z), thing.yaw)

    def reset(self) -> None:
        """Back to the home pose with empty queues, no recording, no trip and an empty table."""
        self._set_arm(self.arm)
        self.workspace.clear()
        self.trace = False
        self.notify(lambda o: o.arm_changed(self))

    @property
    def time(self) -> float:
        """The run clock: t_k (k·dt to 12 decimals) during and after a run, 0 before the first."""
        return float(tick_time(self.k, self.arm.dt))

    def joint_index(self, joint: int) -> int:
        """1-based joint number -> 0-based index, or a clear error naming the valid range."""
        n = self.arm.n
        if isinstance(joint, bool) or not isinstance(joint, (int, np.integer)) or not 1 <= joint <= n:
            raise JointLangRuntimeError(
                f"there is no joint {joint}: this arm ({self.arm.name}) has joints 1 to {n}",
                hint="joints are numbered from 1",
            )
        return int(joint) - 1

    def _check_in_range(self, i: int, value: float) -> None:
        j = self.arm.joints[i]
        lo, hi = j.range
        if not np.isfinite(value) or not lo <= value <= hi:
            unit = j.unit(self.arm.length_unit)
            raise JointLangRuntimeError(
                f"joint {i + 1} ({j.name}) cannot be set to {_fmt(value)} {unit}: "
                f"its range is {_fmt(lo)} to {_fmt(hi)} {unit}")

    def set_joint(self, joint: int, value: float) -> None:
        """Move one joint instantly (the paper's sliders): only with no run, only inside its range."""
        if self.running:
            raise JointLangRuntimeError("a joint cannot be set while a run is in progress",
                                        hint="set joints before StartTimer(), or after the run ends")
        i = self.joint_index(joint)
        value = float(value)
        self._check_in_range(i, value)
        q = self.q.copy()
        q[i] = value
        j = self.arm.joints[i]
        self._check_clear(q, f"joint {i + 1} ({j.name}) cannot be set to {_fmt(value)} {j.unit(self.arm.length_unit)}")
        self._move_to(q)

    def set_pose(self, q) -> None:
        """Set every joint at once (``%pose``, the slider panel), each validated against its range."""
        if self.running:
            raise JointLangRuntimeError("the pose cannot be set while a run is in progress")
        q = np.asarray(q, dtype=float).ravel()
        if q.shape[0] != self.arm.n:
            raise JointLangRuntimeError(f"a pose of {self.arm.name} has {self.arm.n} joint values, not {q.shape[0]}")
        for i, value in enumerate(q):
            self._check_in_range(i, float(value))
        self._check_clear(q, "the arm cannot be moved to that pose")
        self._move_to(q)

    def _move_to(self, q) -> None:
        """Put the arm at a checked pose at once, at rest, the held object with the hand; a trip
        is over once the arm is back in range and clear of what it hit."""
        self.q = q.copy()
        self.v = np.zeros(self.arm.n)
        self.workspace.follow(self.arm.frames(self.q)[-1])
        if self.trip is not None and self.first_joint_out_of_range() is None and self.collision_now() is None:
            self.trip = None
        self.notify(lambda o: o.pose_changed(self))

    def in_range(self) -> bool:
        """Whether every joint is inside its range (within the simulator's tolerance)."""
        return self.first_joint_out_of_range() is None

    def first_joint_out_of_range(self) -> int | None:
        """The index of the first joint outside its range, None when all are inside (within the
        simulator's tolerance, so a run that ended without a trip can always start again)."""
        lo, hi = self.arm.lower() - LIMIT_TOLERANCE, self.arm.upper() + LIMIT_TOLERANCE
        bad = np.flatnonzero((self.q < lo) | (self.q > hi))
        return int(bad[0]) if bad.size else None

    def hand(self) -> np.ndarray:
        return self.arm.hand(self.q)

    # ---- the workspace ----------------------------------------------------------------------
    def place(self, shape: str, x: float, y: float, size, yaw: float, color, movable: bool) -> int:
        """Put an object (movable) or an obstacle on the table; its id."""
        ident = self.workspace.place(shape, x, y, size, yaw, color, movable, self.arm.table_z)
        self.notify(lambda o: o.scene_changed(self))
        return ident

    def load_scene(self, path, shown: str | None = None) -> None:
        """Replace the workspace by a scene file's (only with no run in progress); ``shown`` is the
        file's name in messages (as the student wrote it)."""
        if self.running:
            raise JointLangRuntimeError("the scene cannot be changed while a run is in progress")
        self.workspace.load_scene(path, self.arm.table_z, shown)
        self.notify(lambda o: o.scene_changed(self))

    def grip(self, close: bool) -> None:
        """Grip(1) takes hold of the object within grip tolerance of the hand; Grip(0) sets it down."""
        self.workspace.grip(close, self.arm.frames(self.q)[-1], self.arm.grip_tolerance, self.arm.table_z)
        self.notify(lambda o: o.scene_changed(self))

    def collision_now(self):
        """What the arm at its current pose (or its held object) touches, as a collision Hit, or None."""
        return self._hit_at(self.q)

    def _hit_at(self, q, ignore=frozenset()):
        ws = self.workspace
        if not can_collide(self.arm, ws):
            return None
        frames = self.arm.frames(q)[None]
        held = ws.carried_pose(frames[:, -1]) if ws.held else None
        return first_hit(self.arm, frames, ws, reach(self.arm), held, ignore=ignore)

    def _check_clear(self, q, refused: str) -> None:
        """Refuse pose ``q`` (the arm stays) when a link or the held object would touch there something it
        does not touch at the current pose; ``refused`` begins the message."""
        ws = self.workspace
        hit = self._hit_at(q)
        if hit is not None:   # only then ask what the arm touches already (the usual move touches nothing)
            frames = self.arm.frames(self.q)[None]
            now = touching(self.arm, frames, ws, reach(self.arm), ws.carried_pose(frames[:, -1]) if ws.held else None)
            hit = self._hit_at(q, ignore=now) if now else hit
        if hit is not None:
            unit = self.arm.length_unit
            where = ", ".join(_fmt(round(c, 9) + 0.0) for c in hit.point)
            raise JointLangRuntimeError(
                f"{refused}: {hit.what} would hit {hit.target} at ({where}) {unit}",
                hint="the arm stays where it was; move it around what is in the way "
                     + (f"(the table is at z = {_fmt(self.arm.table_z)} {unit})" if hit.target_id == TABLE
                        else "(another joint first, or a value that keeps it clear)"))

    def set_trace(self, on: bool) -> None:
        self.trace = bool(on)
        self.notify(lambda o: o.trace_changed(self))

    # ---- the program interface ---------------------------------------------------------------
    def push(self, joint: int, coeffs, duration: float):
        """Queue a velocity polynomial (lowest order first) on a joint for ``duration`` seconds."""
        i = self.joint_index(joint)
        c = np.asarray(coeffs, dtype=float)
        if c.size == 0 or c.ndim > 2 or (c.ndim == 2 and min(c.shape) != 1) or c.ndim == 0:
            shape = "x".join(str(s) for s in c.shape) if c.ndim else "scalar"
            raise JointLangRuntimeError(
                f"the polynomial for joint {joint} must be a row or column vector, not a {shape} matrix",
                hint="write the coefficients lowest order first, e.g. [c0; c1; c2]",
            )
        if not np.isfinite(c).all():
            raise JointLangRuntimeError(f"the polynomial for joint {joint} has a coefficient that is not a finite number")
        duration = float(duration)
        if not np.isfinite(duration) or duration <= 0:
            raise JointLangRuntimeError(f"the duration of a polynomial must be positive, got {_fmt(duration)}")
        if len(self.controller.queues[i]) >= MAX_QUEUED:
            raise JointLangRuntimeError(
                f"joint {joint} already has {MAX_QUEUED} polynomials queued, the most one joint can hold",
                hint="a polynomial can last many seconds: push fewer, longer ones (or let a run use some up "
                     "with Wait() before pushing more)")
        return self.controller.push(i, c.ravel(), duration, self.time if self.running else 0.0)

    # ---- the run (robot/run.py) ---------------------------------------------------------------
    def start(self) -> None:
        """StartTimer: begin a run at t = 0 with the t = 0 sample recorded."""
        run.start(self)

    def stop_at(self, t: float) -> None:
        """StopTimerAt: the run ends at the first tick with t_k >= t - 1e-9."""
        run.stop_at(self, t)

    def wait(self, seconds: float) -> None:
        """Advance a running timer by whole ticks (see the module doc for the rounding)."""
        run.wait(self, seconds)

    def finish(self) -> None:
        """The program has ended: let a run in progress continue to its end."""
        run.finish(self)

    def emergency_stop(self) -> EmergencyStop:
        """Stop the arm where it is (the recording is kept) and return the error to raise."""
        return run.emergency_stop(self)

    def abort(self) -> None:
        """End a run that cannot go on (an internal error) where the arm is; a no-op with no run."""
        run.abort(self)

    def notify(self, event: Callable[[RobotObserver], None]) -> None:
        """Tell every observer, in order, of one event (``event(observer)`` calls its method)."""
        for observer in list(self.observers):
            event(observer)
