"""The run loop of a robot: StartTimer to the end of the run, block by block.

The time rules are those of ``robot.py``'s module text.  At full speed the simulator
advances ``BLOCK`` ticks at a time; paced (``robot.pace``), one tick at a time, sleeping
until the wall time it stands for, counted from the first tick of the Wait.  Each block is cut at its first collision, appended to the
recording, and told to the observers once (``RobotObserver.ticks``).
"""

from __future__ import annotations

import time as _wallclock

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import EmergencyStop, JointLangRuntimeError, LimitSwitchError
from jointlang_kernel.robot.camera import reach
from jointlang_kernel.robot.collision import CollisionError, can_collide, first_hit
from jointlang_kernel.robot.recording import Recording
from jointlang_kernel.robot.simulator import MAX_RUN_SECONDS, Block, first_tick_at_or_after, ticks_for

BLOCK = 4096  # ticks simulated per block at full speed


def fmt(x: float) -> str:
    """A number as the run's messages write it."""
    return f"{x:.6g}"


def start(robot) -> None:
    """StartTimer: begin a run at t = 0 with the t = 0 sample recorded."""
    if robot.running:
        raise JointLangRuntimeError("StartTimer() was already called: the timer is running",
                                    hint="call StartTimer() once per run")
    bad = robot.first_joint_out_of_range()
    if bad is not None:
        j = robot.arm.joints[bad]
        unit = j.unit(robot.arm.length_unit)
        raise JointLangRuntimeError(
            f"joint {bad + 1} ({j.name}) is at {fmt(robot.q[bad])} {unit}, outside its range "
            f"{fmt(j.range[0])} to {fmt(j.range[1])} {unit}, so the timer cannot start",
            hint=f"move it back first, e.g. SetJointAngle({bad + 1}, {fmt(min(max(0.0, j.range[0]), j.range[1]))})",
        )
    hit = robot.collision_now()
    if hit is not None:
        raise JointLangRuntimeError(
            f"{hit.what} is touching {hit.target}, so the timer cannot start",
            hint="move the arm clear first (SetJointAngle, %pose or the sliders)")
    rec = Recording.for_arm(robot.arm)       # made first: a run is never on without its recording
    rec.object_kinds = [t.kind() for t in robot.workspace.things]
    rec.append([0.0], robot.q[None, :], np.zeros((1, robot.arm.n)), np.zeros((1, robot.arm.n)),
               robot.arm.hand(robot.q)[None, :], [robot.trace],    # nothing is commanded at t = 0
               objects=robot.workspace.positions()[None])
    robot.trip = None
    robot.running = True
    robot.k = 0
    robot.v = np.zeros(robot.arm.n)
    robot.commanded_q = robot.q.copy()
    robot.recording = rec
    robot.notify(lambda o: o.run_started(robot))


def stop_at(robot, t: float) -> None:
    """StopTimerAt: the run ends at the first tick with t_k >= t - 1e-9."""
    t = float(t)
    if not np.isfinite(t) or t < 0:
        raise JointLangRuntimeError(f"StopTimerAt() needs a time of 0 or more seconds, got {fmt(t)}")
    robot.stop_time = t
    if robot.running and robot.k >= first_tick_at_or_after(t, robot.arm.dt):
        _end(robot, "stopped")


def wait(robot, seconds: float) -> None:
    """Advance a running timer by whole ticks (see the module doc for the rounding)."""
    seconds = float(seconds)
    if not np.isfinite(seconds) or seconds < 0:
        raise JointLangRuntimeError(f"Wait() needs 0 or more seconds, got {fmt(seconds)}")
    if not robot.running:
        raise JointLangRuntimeError("Wait() needs a running timer: no run is in progress",
                                    hint="call StartTimer() before Wait()")
    _run(robot, target=robot.k + ticks_for(seconds, robot.arm.dt), until_done=False)


def finish(robot) -> None:
    """The program has ended: let a run in progress continue to its end."""
    if robot.running:
        _run(robot, target=None, until_done=True)


def emergency_stop(robot) -> EmergencyStop:
    """Stop the arm where it is (the recording is kept) and return the error to raise."""
    if robot.running:
        if robot.recording is not None:
            robot.recording.truncate(robot.k + 1)  # the arm is at tick k: later samples never happened
            robot.q = robot.recording.pos[-1].copy()
            robot.workspace.follow(robot.arm.frames(robot.q)[-1])
        _end(robot, "estop", message=f"emergency stop at t = {fmt(robot.time)} s")
    return EmergencyStop(f"emergency stop at t = {fmt(robot.time)} s: the arm stopped where it was",
                         hint="the recording up to this moment is kept")


def _run(robot, target: int | None, until_done: bool) -> None:
    dt = robot.arm.dt
    sim = robot.simulator
    paced_from: tuple[float, int] | None = None  # (wall clock, ticks done) at this call's first paced block
    ticks_done = 0
    try:
        while robot.running:
            stop_k = None if robot.stop_time is None else first_tick_at_or_after(robot.stop_time, dt)
            if stop_k is not None and robot.k >= stop_k:
                _end(robot, "stopped")
                return
            done_k = None
            if until_done and stop_k is None:
                done_k = first_tick_at_or_after(robot.controller.last_end(), dt)
                if robot.k >= done_k and np.abs(robot.v).max(initial=0.0) <= 1e-9:
                    _end(robot, "done")
                    return
            limit = sim.max_ticks
            if target is not None:
                if robot.k >= target:
                    return
                limit = min(limit, target)
            if robot.k >= sim.max_ticks:
                _end(robot, "cap")
                raise JointLangRuntimeError(
                    f"the run was stopped after {MAX_RUN_SECONDS / 3600:g} hours of simulated time",
                    hint="a run must end: make the polynomials bring every joint to rest, or call StopTimerAt()",
                )
            count = 1 if robot.pace else min(BLOCK, limit - robot.k)
            if robot.pace and paced_from is None:
                paced_from = (_wallclock.monotonic(), ticks_done)
            block = sim.advance(robot.q, robot.v, robot.commanded_q, robot.k, robot.controller, count,
                                stop_k=stop_k, done_k=done_k)
            block, carried, hit = _collide(robot, block)
            _record(robot, block, carried)
            ticks_done += len(block.k)
            if robot.pace:
                # each tick's wall time is counted from the first, so late wake-ups on a busy machine
                # never add up: a tick that came late is followed by the next one at once
                due = paced_from[0] + robot.pace * dt * (ticks_done - paced_from[1])
                delay = due - _wallclock.monotonic()
                if delay > 0:
                    _wallclock.sleep(delay)
            if hit is not None:
                _collided(robot, hit)
            elif block.reason == "limit":
                _trip(robot, block.tripped)
            elif block.reason is not None:
                _end(robot, block.reason)
    except KeyboardInterrupt:
        raise emergency_stop(robot) from None
    except Exception:
        abort(robot)    # whatever failed, no run stays "in progress" behind it
        raise


def abort(robot) -> None:
    """End a run that cannot go on (an internal error) where the arm is; a no-op with no run."""
    if robot.running:
        _end(robot, "error", message=f"the run stopped at t = {fmt(robot.time)} s on an internal error")


def _collide(robot, block: Block):
    """Cut the block at its first colliding tick; also the held object's poses along it."""
    ws = robot.workspace
    if len(block.k) == 0 or not can_collide(robot.arm, ws):
        return block, None, None
    frames = robot.arm.frames_batch(block.pos)
    carried = ws.carried_pose(frames[:, -1]) if ws.held else None
    hit = first_hit(robot.arm, frames, ws, reach(robot.arm), carried)
    if hit is None:
        return block, carried, None
    end = hit.index + 1
    cut = Block(block.k[:end], block.t[:end], block.pos[:end], block.vel[:end], block.acc[:end],
                block.cmd_vel[:end], block.cmd_pos[:end], block.held[:end], "collision")
    if carried is not None:
        carried = (carried[0][:end], carried[1][:end])
    return cut, carried, hit


def _collided(robot, hit) -> None:
    unit = robot.arm.length_unit
    err = CollisionError(
        f"{hit.what} hit {hit.target} at t = {fmt(robot.time)} s; the run stopped",
        hint=f"move the arm clear (SetJointAngle, %pose or the sliders) before the next StartTimer(); "
             f"plan the path around it (positions in {unit})",
    )
    robot.trip = err
    _end(robot, "limit", message=err.message)
    raise err


def _objects_along(robot, count: int, carried):
    """(count, M, 4) positions of every thing over a block (only the held one moves)."""
    ws = robot.workspace
    if not ws.things:
        return None
    objects = np.repeat(ws.positions()[None], count, axis=0)
    if carried is not None:
        objects[:, ws.held - 1, :3] = carried[0]
        objects[:, ws.held - 1, 3] = carried[1]
    return objects


def _record(robot, block, carried=None) -> None:
    if len(block.k) == 0:
        return
    hands = robot.arm.hands(block.pos)
    objects = _objects_along(robot, len(block.k), carried)
    if len(robot.recording.object_kinds) < len(robot.workspace.things):
        robot.recording.object_kinds = [t.kind() for t in robot.workspace.things]
    robot.recording.append(block.t, block.pos, block.vel, block.acc, hands, np.full(len(block.k), robot.trace),
                           cmd_vel=block.cmd_vel, cmd_pos=block.cmd_pos, held=block.held, objects=objects)
    if carried is not None:
        robot.workspace.move(robot.workspace.held, carried[0][-1], float(carried[1][-1]))
    robot.commanded_q = block.cmd_pos[-1].copy()
    robot.q = block.pos[-1].copy()
    robot.v = block.vel[-1].copy()
    robot.k = int(block.k[-1])
    start, stop = int(block.k[0]), int(block.k[-1]) + 1   # sample k is tick k
    robot.notify(lambda o: o.ticks(robot, start, stop))


def _trip(robot, i: int) -> None:
    j = robot.arm.joints[i]
    lo, hi = j.range
    value = float(robot.q[i])
    which, limit = ("lower", lo) if value < lo else ("upper", hi)
    unit = j.unit(robot.arm.length_unit)
    err = LimitSwitchError(
        f"joint {i + 1} ({j.name}) tripped its {which} limit switch ({fmt(limit)} {unit}) "
        f"at t = {fmt(robot.time)} s, at {fmt(value)} {unit}; the run stopped",
        hint=f"move joint {i + 1} back inside {fmt(lo)} to {fmt(hi)} {unit} (SetJointAngle) before the next StartTimer()",
    )
    robot.trip = err
    _end(robot, "limit", message=err.message)
    raise err


def _end(robot, reason: str, message: str = "") -> None:
    robot.running = False
    robot.v = np.zeros(robot.arm.n)
    robot.controller.clear()
    robot.stop_time = None
    if robot.recording is not None:
        robot.recording.end_reason = reason
        robot.recording.message = message
    robot.notify(lambda o: o.run_ended(robot))

