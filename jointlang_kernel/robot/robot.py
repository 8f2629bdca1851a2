"""The virtual arm: its joint state, controller queues, simulator and recording.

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

import time as _wallclock
import numpy as np

from jointlang_kernel.errors import EmergencyStop, JointLangRuntimeError, LimitSwitchError
from jointlang_kernel.robot.arm import Arm
from jointlang_kernel.robot.camera import reach
from jointlang_kernel.robot.collision import TABLE, CollisionError, can_collide, first_hit, touching
from jointlang_kernel.robot.controller import MAX_QUEUED, Controller
from jointlang_kernel.robot.models import load_arm
from jointlang_kernel.robot.recording import Recording
from jointlang_kernel.robot.simulator import (LIMIT_TOLERANCE, MAX_RUN_SECONDS, Block, Simulator,
                                                first_tick_at_or_after, tick_time, ticks_for)
from jointlang_kernel.robot.workspace import Workspace

BLOCK = 4096  # ticks simulated per block at full speed


def _fmt(x: float) -> str:
    return f"{x:.6g}"


class Robot:
    """One simulated arm; observers (see docs/architecture.md) are told of every change."""

    def __init__(self, arm: Arm | str = "two_link_planar") -> None:
        self.observers: list[object] = []
        self.pace: float | None = None
        self.trace = False
        self.keep_traces = False  # views keep earlier runs' trace dots (%trace keep); else each run starts fresh
        self.workspace = Workspace()
        self._set_arm(load_arm(arm) if isinstance(arm, str) else arm)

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
        self._notify("arm_changed")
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
        self._notify("arm_changed")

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
        if self.trip is not None and self._outside() is None and self.collision_now() is None:
            self.trip = None
        self._notify("pose_changed")

    def in_range(self) -> bool:
        """Whether every joint is inside its range (within the simulator's tolerance)."""
        return self._outside() is None

    def _outside(self) -> int | None:
        # the simulator's tolerance: a run that ended without a trip can always start again
        lo, hi = self.arm.lower() - LIMIT_TOLERANCE, self.arm.upper() + LIMIT_TOLERANCE
        bad = np.flatnonzero((self.q < lo) | (self.q > hi))
        return int(bad[0]) if bad.size else None

    def hand(self) -> np.ndarray:
        return self.arm.hand(self.q)

    # ---- the workspace ----------------------------------------------------------------------
    def place(self, shape: str, x: float, y: float, size, yaw: float, color, movable: bool) -> int:
        """Put an object (movable) or an obstacle on the table; its id."""
        ident = self.workspace.place(shape, x, y, size, yaw, color, movable, self.arm.table_z)
        self._notify("scene_changed")
        return ident

    def load_scene(self, path, shown: str | None = None) -> None:
        """Replace the workspace by a scene file's (only with no run in progress); ``shown`` is the
        file's name in messages (as the student wrote it)."""
        if self.running:
            raise JointLangRuntimeError("the scene cannot be changed while a run is in progress")
        self.workspace.load_scene(path, self.arm.table_z, shown)
        self._notify("scene_changed")

    def grip(self, close: bool) -> None:
        """Grip(1) takes hold of the object within grip tolerance of the hand; Grip(0) sets it down."""
        self.workspace.grip(close, self.arm.frames(self.q)[-1], self.arm.grip_tolerance, self.arm.table_z)
        self._notify("scene_changed")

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
        self._notify("trace_changed")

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

    def start(self) -> None:
        """StartTimer: begin a run at t = 0 with the t = 0 sample recorded."""
        if self.running:
            raise JointLangRuntimeError("StartTimer() was already called: the timer is running",
                                        hint="call StartTimer() once per run")
        bad = self._outside()
        if bad is not None:
            j = self.arm.joints[bad]
            unit = j.unit(self.arm.length_unit)
            raise JointLangRuntimeError(
                f"joint {bad + 1} ({j.name}) is at {_fmt(self.q[bad])} {unit}, outside its range "
                f"{_fmt(j.range[0])} to {_fmt(j.range[1])} {unit}, so the timer cannot start",
                hint=f"move it back first, e.g. SetJointAngle({bad + 1}, {_fmt(min(max(0.0, j.range[0]), j.range[1]))})",
            )
        hit = self.collision_now()
        if hit is not None:
            raise JointLangRuntimeError(
                f"{hit.what} is touching {hit.target}, so the timer cannot start",
                hint="move the arm clear first (SetJointAngle, %pose or the sliders)")
        rec = Recording.for_arm(self.arm)       # made first: a run is never on without its recording
        rec.object_kinds = [t.kind() for t in self.workspace.things]
        rec.append([0.0], self.q[None, :], np.zeros((1, self.arm.n)), np.zeros((1, self.arm.n)),
                   self.arm.hand(self.q)[None, :], [self.trace],    # nothing is commanded at t = 0
                   objects=self.workspace.positions()[None])
        self.trip = None
        self.running = True
        self.k = 0
        self.v = np.zeros(self.arm.n)
        self.commanded_q = self.q.copy()
        self.recording = rec
        self._notify("run_started")

    def stop_at(self, t: float) -> None:
        """StopTimerAt: the run ends at the first tick with t_k >= t - 1e-9."""
        t = float(t)
        if not np.isfinite(t) or t < 0:
            raise JointLangRuntimeError(f"StopTimerAt() needs a time of 0 or more seconds, got {_fmt(t)}")
        self.stop_time = t
        if self.running and self.k >= first_tick_at_or_after(t, self.arm.dt):
            self._end("stopped")

    def wait(self, seconds: float) -> None:
        """Advance a running timer by whole ticks (see the module doc for the rounding)."""
        seconds = float(seconds)
        if not np.isfinite(seconds) or seconds < 0:
            raise JointLangRuntimeError(f"Wait() needs 0 or more seconds, got {_fmt(seconds)}")
        if not self.running:
            raise JointLangRuntimeError("Wait() needs a running timer: no run is in progress",
                                        hint="call StartTimer() before Wait()")
        self._run(target=self.k + ticks_for(seconds, self.arm.dt), until_done=False)

    def finish(self) -> None:
        """The program has ended: let a run in progress continue to its end."""
        if self.running:
            self._run(target=None, until_done=True)

    def emergency_stop(self) -> EmergencyStop:
        """Stop the arm where it is (the recording is kept) and return the error to raise."""
        if self.running:
            if self.recording is not None:
                self.recording.truncate(self.k + 1)  # the arm is at tick k: later samples never happened
                self.q = self.recording.pos[-1].copy()
                self.workspace.follow(self.arm.frames(self.q)[-1])
            self._end("estop", message=f"emergency stop at t = {_fmt(self.time)} s")
        return EmergencyStop(f"emergency stop at t = {_fmt(self.time)} s: the arm stopped where it was",
                             hint="the recording up to this moment is kept")

    # ---- the run loop -----------------------------------------------------------------------
    def _run(self, target: int | None, until_done: bool) -> None:
        dt = self.arm.dt
        sim = self.simulator
        try:
            while self.running:
                stop_k = None if self.stop_time is None else first_tick_at_or_after(self.stop_time, dt)
                if stop_k is not None and self.k >= stop_k:
                    self._end("stopped")
                    return
                done_k = None
                if until_done and stop_k is None:
                    done_k = first_tick_at_or_after(self.controller.last_end(), dt)
                    if self.k >= done_k and np.abs(self.v).max(initial=0.0) <= 1e-9:
                        self._end("done")
                        return
                limit = sim.max_ticks
                if target is not None:
                    if self.k >= target:
                        return
                    limit = min(limit, target)
                if self.k >= sim.max_ticks:
                    self._end("cap")
                    raise JointLangRuntimeError(
                        f"the run was stopped after {MAX_RUN_SECONDS / 3600:g} hours of simulated time",
                        hint="a run must end: make the polynomials bring every joint to rest, or call StopTimerAt()",
                    )
                count = 1 if self.pace else min(BLOCK, limit - self.k)
                started = _wallclock.monotonic()
                block = sim.advance(self.q, self.v, self.commanded_q, self.k, self.controller, count,
                                    stop_k=stop_k, done_k=done_k)
                block, carried, hit = self._collide(block)
                self._record(block, carried)
                if self.pace:
                    delay = self.pace * dt * len(block.k) - (_wallclock.monotonic() - started)
                    if delay > 0:
                        _wallclock.sleep(delay)
                if hit is not None:
                    self._collided(hit)
                elif block.reason == "limit":
                    self._trip(block.tripped)
                elif block.reason is not None:
                    self._end(block.reason)
        except KeyboardInterrupt:
            raise self.emergency_stop() from None
        except Exception:
            self.abort()    # whatever failed, no run stays "in progress" behind it
            raise

    def abort(self) -> None:
        """End a run that cannot go on (an internal error) where the arm is; a no-op with no run."""
        if self.running:
            self._end("error", message=f"the run stopped at t = {_fmt(self.time)} s on an internal error")

    def _collide(self, block: Block):
        """Cut the block at its first colliding tick; also the held object's poses along it."""
        ws = self.workspace
        if len(block.k) == 0 or not can_collide(self.arm, ws):
            return block, None, None
        frames = self.arm.frames_batch(block.pos)
        carried = ws.carried_pose(frames[:, -1]) if ws.held else None
        hit = first_hit(self.arm, frames, ws, reach(self.arm), carried)
        if hit is None:
            return block, carried, None
        end = hit.index + 1
        cut = Block(block.k[:end], block.t[:end], block.pos[:end], block.vel[:end], block.acc[:end],
                    block.cmd_vel[:end], block.cmd_pos[:end], block.held[:end], "collision")
        if carried is not None:
            carried = (carried[0][:end], carried[1][:end])
        return cut, carried, hit

    def _collided(self, hit) -> None:
        unit = self.arm.length_unit
        err = CollisionError(
            f"{hit.what} hit {hit.target} at t = {_fmt(self.time)} s; the run stopped",
            hint=f"move the arm clear (SetJointAngle, %pose or the sliders) before the next StartTimer(); "
                 f"plan the path around it (positions in {unit})",
        )
        self.trip = err
        self._end("limit", message=err.message)
        raise err

    def _objects_along(self, count: int, carried):
        """(count, M, 4) positions of every thing over a block (only the held one moves)."""
        ws = self.workspace
        if not ws.things:
            return None
        objects = np.repeat(ws.positions()[None], count, axis=0)
        if carried is not None:
            objects[:, ws.held - 1, :3] = carried[0]
            objects[:, ws.held - 1, 3] = carried[1]
        return objects

    def _record(self, block, carried=None) -> None:
        if len(block.k) == 0:
            return
        hands = self.arm.hands(block.pos)
        objects = self._objects_along(len(block.k), carried)
        if len(self.recording.object_kinds) < len(self.workspace.things):
            self.recording.object_kinds = [t.kind() for t in self.workspace.things]
        self.recording.append(block.t, block.pos, block.vel, block.acc, hands, np.full(len(block.k), self.trace),
                              cmd_vel=block.cmd_vel, cmd_pos=block.cmd_pos, held=block.held, objects=objects)
        if carried is not None:
            self.workspace.move(self.workspace.held, carried[0][-1], float(carried[1][-1]))
        self.commanded_q = block.cmd_pos[-1].copy()
        if any(hasattr(o, "ticked") for o in self.observers):
            # observers see each tick's own state: q, v, k (and time) as of tick k
            for i, k in enumerate(block.k):
                self.q, self.v, self.k = block.pos[i].copy(), block.vel[i].copy(), int(k)
                self._notify("ticked", int(k))
        self.q = block.pos[-1].copy()
        self.v = block.vel[-1].copy()
        self.k = int(block.k[-1])

    def _trip(self, i: int) -> None:
        j = self.arm.joints[i]
        lo, hi = j.range
        value = float(self.q[i])
        which, limit = ("lower", lo) if value < lo else ("upper", hi)
        unit = j.unit(self.arm.length_unit)
        err = LimitSwitchError(
            f"joint {i + 1} ({j.name}) tripped its {which} limit switch ({_fmt(limit)} {unit}) "
            f"at t = {_fmt(self.time)} s, at {_fmt(value)} {unit}; the run stopped",
            hint=f"move joint {i + 1} back inside {_fmt(lo)} to {_fmt(hi)} {unit} (SetJointAngle) before the next StartTimer()",
        )
        self.trip = err
        self._end("limit", message=err.message)
        raise err

    def _end(self, reason: str, message: str = "") -> None:
        self.running = False
        self.v = np.zeros(self.arm.n)
        self.controller.clear()
        self.stop_time = None
        if self.recording is not None:
            self.recording.end_reason = reason
            self.recording.message = message
        self._notify("run_ended")

    def _notify(self, event: str, *args) -> None:
        for obs in list(self.observers):
            method = getattr(obs, event, None)
            if method is not None:
                method(self, *args)

