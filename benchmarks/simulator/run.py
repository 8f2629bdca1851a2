"""Simulator benchmark: a 6-joint arm driven for one hour of simulated time (36,000 ticks).

Each joint gets a queue of 360 ten-second velocity polynomials (alternating sign, so
the arm swings back and forth inside its range).  The timed part is the whole run as
a program sees it: StartTimer, the ticks, the recording and the hand (forward
kinematics) at every tick.  A table then shows how the cost grows with ticks and joints.

    python benchmarks/simulator/run.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from jointlang_kernel.robot.models import arm_from_dict, load_arm  # noqa: E402
from jointlang_kernel.robot.robot import Robot  # noqa: E402

TARGET_SECONDS = 0.5
SEGMENT = 10.0


def chain(n: int):
    """An n-joint revolute chain (UR5-like twists) for the joint-count column."""
    twists = [90.0, 0.0, 0.0, 90.0, -90.0, 0.0]
    joints = [{"theta": 0.0, "d": 0.1, "a": 0.3, "alpha": twists[i % 6], "range": [-360.0, 360.0]} for i in range(n)]
    return arm_from_dict({"name": f"chain{n}", "length_unit": "m", "joints": joints}, filename=f"chain{n}")


def swinging_robot(arm, seconds: float) -> Robot:
    """A robot whose every joint has ``seconds`` of ten-second velocity polynomials queued, of
    alternating sign (v = 0.2 tau (10 - tau)), so the arm swings inside its range; stops at ``seconds``."""
    robot = Robot(arm)
    for j in range(1, arm.n + 1):
        for i in range(int(seconds / SEGMENT)):
            sign = 1.0 if i % 2 == 0 else -1.0
            robot.push(j, [0.0, 2.0 * sign, -0.2 * sign], SEGMENT)
    robot.stop_at(seconds)
    return robot


def timed_run(robot, clock=time.perf_counter) -> float:
    """``clock`` seconds of the run as a program sees it: StartTimer to the end of its queues."""
    start = clock()
    robot.start()
    robot.finish()
    elapsed = clock() - start
    assert robot.recording.end_reason == "stopped", robot.recording.end_reason
    return elapsed


def run(arm, seconds: float) -> float:
    """Wall time of one run of ``seconds`` simulated seconds (best of three)."""
    best = float("inf")
    for _ in range(3):
        robot = swinging_robot(arm, seconds)
        best = min(best, timed_run(robot))
        assert len(robot.recording) == round(seconds / arm.dt) + 1
    return best


def main() -> int:
    run(chain(6), 100.0)  # warm up imports and caches
    hour = run(load_arm("ur5"), 3600.0)
    verdict = "ok" if hour < TARGET_SECONDS else "SLOWER THAN TARGET"
    print(f"ur5, 1 h simulated (36,000 ticks, 6 joints): {hour:.3f} s  (target < {TARGET_SECONDS} s: {verdict})")
    print()
    ticks_list = [4500, 9000, 18000, 36000]
    joints_list = [1, 2, 3, 6, 12, 24]
    print("wall seconds per run (rows: joints, columns: ticks); us/tick in the last column")
    print("joints " + "".join(f"{t:>10}" for t in ticks_list) + f"{'us/tick':>10}")
    for n in joints_list:
        arm = chain(n)
        times = [run(arm, t * arm.dt) for t in ticks_list]
        per_tick = times[-1] / ticks_list[-1] * 1e6
        print(f"{n:>6} " + "".join(f"{x:>10.3f}" for x in times) + f"{per_tick:>10.2f}")
    return 0 if hour < TARGET_SECONDS else 1


if __name__ == "__main__":
    sys.exit(main())
