"""The simulation engine: the paper's Steps 2-6 at ticks t_k = k·dt.

At tick k, for every joint at once (numpy over joints):

    dv = the controller's desired velocity at t_k
    a  = (dv - v) / dt, clamped to [-max_accel, +max_accel]
    pv = v;  v = v + a·dt;  p = p + (v + pv)/2·dt

then the limit switches: a joint with p < min or p > max trips the run at that tick
(by more than LIMIT_TOLERANCE, so a joint driven back exactly onto a limit does not
trip on a rounding error of the position sum).

A joint is *held back* at a tick when the acceleration it needed exceeded its limit
(|dv - v|/dt > max_accel, so the clamp cut it).  Beside the state, a block carries
what the polynomials commanded: the desired velocity and the position it leads to
(the run's start pose plus the exact integral of the polynomials), so a run can be
shown and explained against what the program asked for.
A block of ticks is simulated at once: desired velocities come from the
controller for the whole block, the velocity recurrence runs tick by tick, the
positions are the running (sequential) sum of the trapezoids, and the first
tick that trips a switch or meets an end rule cuts the block there.
Tick times are always ``k * dt`` from the integer k, never a running sum, and they are
the decimal product rounded once (:func:`tick_time`): with dt = 0.1, t_3 is 0.3, not
0.30000000000000004 -- in GetTime(), plots and .m files alike.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.robot.arm import Arm
from jointlang_kernel.robot.controller import EPS, Controller

#: A run stops with an error once it reaches this much simulated time without ending.
MAX_RUN_SECONDS = 7200.0
LIMIT_TOLERANCE = 1e-9  # how far past a limit a position must be to trip its switch
HELD_TOLERANCE = 1e-9   # relative: an acceleration asked for exactly at the limit is not held back


@functools.lru_cache(maxsize=16)
def _decimal_step(dt: float) -> tuple[int, int] | None:
    """dt as digits / 10^places from its shortest decimal text (0.1 -> (1, 10)), if it has one."""
    text = repr(float(dt))
    if "e" in text or "n" in text:
        return None
    whole, _, frac = text.partition(".")
    frac = frac.rstrip("0")
    if len(frac) > 22:          # 10^places must be an exact double
        return None
    return int(whole + frac), 10 ** len(frac)


def tick_time(k, dt: float):
    """t_k: the decimal k·dt rounded once to a double (k an int or an array of ints).

    Both k·digits and 10^places are exact doubles, so their quotient is the correctly
    rounded decimal time; past 2^53 (or for a dt without a short decimal form) it is k·dt.
    """
    step = _decimal_step(float(dt))
    k = np.asarray(k)
    if step is None or (k.size and int(np.max(np.abs(k))) * step[0] >= 2 ** 53):
        return k * dt
    digits, scale = step
    return (k * digits).astype(float) / scale


def first_tick_at_or_after(time: float, dt: float) -> int:
    """The smallest k >= 0 with k·dt >= time - 1e-9 (exactly as the end rules compare)."""
    target = time - EPS
    k = max(0, math.ceil(target / dt))
    while k > 0 and (k - 1) * dt >= target:
        k -= 1
    while k * dt < target:
        k += 1
    return k


def ticks_within(start: float, end: float, dt: float) -> int:
    """How many ticks t_k the controller samples inside a polynomial's (start, end] (1e-9 tolerance)."""
    low, high = start + EPS, end + EPS
    first = max(1, math.floor(low / dt) + 1)       # the smallest k with k·dt > low
    while first > 1 and (first - 1) * dt > low:
        first -= 1
    while first * dt <= low:
        first += 1
    last = math.floor(high / dt)                   # the largest k with k·dt <= high
    while (last + 1) * dt <= high:
        last += 1
    while last > 0 and last * dt > high:
        last -= 1
    return max(0, last - first + 1)


def ticks_for(seconds: float, dt: float) -> int:
    """Whole ticks in a wait of ``seconds``: ceil(seconds/dt) with a 1e-9 tolerance (0.3 s -> 3 at dt 0.1)."""
    return first_tick_at_or_after(seconds, dt)


@dataclass
class Block:
    """Ticks k0+1 .. k0+m of a run: times, states, and why it ended early (if it did)."""

    k: np.ndarray          # (m,) tick numbers
    t: np.ndarray          # (m,) k·dt
    pos: np.ndarray        # (m, n)
    vel: np.ndarray        # (m, n)
    acc: np.ndarray        # (m, n)
    cmd_vel: np.ndarray    # (m, n) the polynomials' velocity at each tick
    cmd_pos: np.ndarray    # (m, n) the position the polynomials lead to by each tick
    held: np.ndarray       # (m, n) bool: the acceleration limit cut the joint's acceleration
    reason: str | None     # None, "limit", "stopped" (StopTimerAt), "done" (queues used up, at rest)
    tripped: int | None = None   # 0-based joint index that tripped, for "limit"


class Simulator:
    """The physics of an arm: acceleration-limited velocity following and limit switches."""

    def __init__(self, arm: Arm) -> None:
        self.dt = float(arm.dt)
        self.lower = arm.lower()
        self.upper = arm.upper()
        self.max_accel = arm.max_accel()
        self.max_ticks = first_tick_at_or_after(MAX_RUN_SECONDS, self.dt)

    def advance(
        self,
        p: np.ndarray,
        v: np.ndarray,
        cmd_p: np.ndarray,
        k0: int,
        controller: Controller,
        count: int,
        *,
        stop_k: int | None = None,
        done_k: int | None = None,
    ) -> Block:
        """Simulate up to ``count`` ticks after tick ``k0``; ``cmd_p`` is the commanded position at k0.

        The block ends early at a limit trip, at tick ``stop_k`` (StopTimerAt), or at the
        first tick >= ``done_k`` where every |v| <= 1e-9 (queues used up); ``None`` disables a rule.
        """
        with np.errstate(all="ignore"):  # a runaway polynomial trips a switch instead of warning
            return self._advance(p, v, cmd_p, k0, controller, count, stop_k, done_k)

    def _advance(self, p, v, cmd_p, k0, controller, count, stop_k, done_k) -> Block:
        dt = self.dt
        n = p.shape[0]
        k = np.arange(k0 + 1, k0 + count + 1)
        t = tick_time(k, dt)
        dv, travel = controller.commanded(t, float(tick_time(k0, dt)))
        acc = np.empty((count, n))
        vel = np.empty((count, n))
        amax, amin = self.max_accel, -self.max_accel
        vcur = np.array(v, dtype=float)
        a = np.empty(n)
        for i in range(count):
            np.subtract(dv[i], vcur, out=a)
            np.divide(a, dt, out=a)
            np.minimum(a, amax, out=a)
            np.maximum(a, amin, out=a)
            acc[i] = a
            row = vel[i]
            np.multiply(a, dt, out=row)
            np.add(vcur, row, out=row)
            vcur = row
        prev = np.vstack([np.asarray(v, dtype=float)[None, :], vel[:-1]])
        steps = (vel + prev) / 2 * dt
        pos = np.cumsum(np.vstack([np.asarray(p, dtype=float)[None, :], steps]), axis=0)[1:]
        held = np.abs(dv - prev) / dt > self.max_accel * (1 + HELD_TOLERANCE)
        cmd_pos = np.cumsum(np.vstack([np.asarray(cmd_p, dtype=float)[None, :], travel]), axis=0)[1:]

        end, reason, tripped = count, None, None
        outside = ((pos < self.lower - LIMIT_TOLERANCE) | (pos > self.upper + LIMIT_TOLERANCE)
                   | ~np.isfinite(pos))
        rows = np.flatnonzero(outside.any(axis=1))
        if rows.size:
            end, reason = int(rows[0]) + 1, "limit"
            tripped = int(np.flatnonzero(outside[rows[0]])[0])
        if stop_k is not None and k0 < stop_k <= k0 + end and (reason is None or stop_k - k0 < end):
            end, reason, tripped = stop_k - k0, "stopped", None
        if done_k is not None:
            at_rest = np.abs(vel[:end]).max(axis=1) <= EPS
            at_rest &= k[:end] >= done_k
            hits = np.flatnonzero(at_rest)
            if hits.size and (reason is None or hits[0] + 1 < end):
                end, reason, tripped = int(hits[0]) + 1, "done", None
        return Block(k[:end], t[:end], pos[:end], vel[:end], acc[:end], dv[:end], cmd_pos[:end], held[:end],
                     reason, tripped)
