"""Properties of the simulator for random arms, polynomial queues and durations.

For every generated run: |acceleration| <= max_accel; positions move at most max|v|·dt per tick;
two runs of the same program are bit-for-bit identical; the recorded hand is the forward
kinematics of the recorded joints (computed here from the DH table, independently of arm.py);
a limit trip ends the run at the first sample outside a range (by more than the simulator's
LIMIT_TOLERANCE), and a run that does not trip never leaves the ranges.
"""

from __future__ import annotations

import math
from decimal import Decimal

import numpy as np
import pytest
from robust_support import CI
from hypothesis import given, settings, strategies as st
from reliability import record

from jointlang_kernel.errors import JointLangRuntimeError, LimitSwitchError
from jointlang_kernel.robot.models import arm_from_dict
from jointlang_kernel.robot.robot import Robot
from jointlang_kernel.robot.simulator import LIMIT_TOLERANCE

TOL = 1e-9
finite = lambda lo, hi: st.floats(lo, hi, allow_nan=False, allow_infinity=False)  # noqa: E731


@st.composite
def arm_tables(draw):
    joints = []
    for i in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["revolute", "revolute", "prismatic"]))
        if kind == "revolute":
            lo = draw(finite(-360, 0))
            hi = draw(finite(0, 360))
        else:
            lo = draw(finite(0, 5))
            hi = lo + draw(finite(0.5, 100))
        home = draw(finite(lo, hi))
        joints.append({
            "name": f"j{i + 1}", "type": kind, "theta": draw(finite(-180, 180)), "d": draw(finite(-20, 20)),
            "a": draw(finite(-50, 50)), "alpha": draw(finite(-180, 180)), "range": [lo, hi],
            "max_accel": draw(finite(1, 500)), "home": home,
        })
    return {"name": "random", "length_unit": "cm", "dt": draw(st.sampled_from([0.001, 0.01, 0.03, 0.05, 0.1, 0.2, 0.25])),
            "joints": joints}


@st.composite
def scenarios(draw):
    """An arm and what a program does with it: pushes before the run, an optional wait and more pushes."""
    table = draw(arm_tables())
    n = len(table["joints"])
    poly = st.tuples(st.integers(1, n), st.lists(finite(-60, 60), min_size=1, max_size=4), finite(0.01, 3))
    before = draw(st.lists(poly, max_size=5))
    wait = draw(st.one_of(st.none(), finite(0, 2)))
    during = draw(st.lists(poly, max_size=3)) if wait is not None else []
    stop = draw(st.one_of(st.none(), finite(0, 6)))
    return table, before, wait, during, stop


def perform(table, before, wait, during, stop):
    """Run the scenario on a fresh robot; the robot and the limit trip (if any)."""
    robot = Robot(arm_from_dict(table, "random.toml"))
    trip = None
    try:
        for j, c, d in before:
            robot.push(j, c, d)
        if stop is not None:
            robot.stop_at(stop)
        robot.start()
        if wait is not None:
            robot.wait(wait)
            for j, c, d in during:
                robot.push(j, c, d)
        robot.finish()
    except LimitSwitchError as err:
        trip = err
    return robot, trip


def dh_hand(table, q) -> np.ndarray:
    """Standard DH forward kinematics straight from the table: Rz(theta+q)·Tz(d)·Tx(a)·Rx(alpha)."""
    T = np.eye(4)
    for joint, qi in zip(table["joints"], q):
        theta, d = joint["theta"], joint["d"]
        if joint["type"] == "revolute":
            theta += qi
        else:
            d += qi
        ct, stt = math.cos(math.radians(theta)), math.sin(math.radians(theta))
        ca, sa = math.cos(math.radians(joint["alpha"])), math.sin(math.radians(joint["alpha"]))
        a = joint["a"]
        T = T @ np.array([[ct, -stt * ca, stt * sa, a * ct],
                          [stt, ct * ca, -ct * sa, a * stt],
                          [0.0, sa, ca, d],
                          [0.0, 0.0, 0.0, 1.0]])
    return T[:3, 3]


STATS = {"runs": 0, "ticks": 0, "limit": 0, "stopped": 0, "done": 0}


@pytest.fixture(scope="module", autouse=True)
def simulator_figures():
    """Writes how much the property tests of this file checked."""
    yield
    if STATS["runs"]:
        record("simulator properties", "random runs checked", STATS["runs"])
        record("simulator properties", "ticks checked", STATS["ticks"])
        record("simulator properties", "runs ended by a limit trip", STATS["limit"])


@pytest.mark.slow
@pytest.mark.fuzz
@settings(CI, max_examples=250, deadline=None)
@given(scenarios())
def test_random_runs_obey_the_motion_rules(scenario):
    table, *_ = scenario
    robot, trip = perform(*scenario)
    rec = robot.recording
    amax = np.array([j["max_accel"] for j in table["joints"]])
    lo = np.array([j["range"][0] for j in table["joints"]])
    hi = np.array([j["range"][1] for j in table["joints"]])
    dt = table["dt"]
    STATS["runs"] += 1
    STATS["ticks"] += len(rec.t) - 1
    STATS[rec.end_reason] = STATS.get(rec.end_reason, 0) + 1

    # the acceleration limit
    assert np.all(np.abs(rec.acc) <= amax + TOL), np.abs(rec.acc).max(axis=0)
    # continuity: a tick moves a joint by the trapezoid of its velocities, so at most max|v|·dt
    step = np.abs(np.diff(rec.pos, axis=0))
    vmax = np.maximum(np.abs(rec.vel[1:]), np.abs(rec.vel[:-1]))
    assert np.all(step <= vmax * dt * (1 + 1e-12) + TOL)
    # tick times are the decimal k·dt rounded once (Python's decimal as the reference: 3 ticks of 0.1 s are 0.3)
    assert rec.t.tolist() == [float(Decimal(k) * Decimal(repr(dt))) for k in range(len(rec.t))]
    # forward kinematics of the recorded joints
    want = np.array([dh_hand(table, q) for q in rec.pos])
    scale = 1.0 + np.abs(want).max()
    assert np.allclose(rec.hand, want, rtol=0, atol=1e-9 * scale)
    # limit switches: the run ends at the first sample outside a range, and only then
    outside = ((rec.pos < lo - LIMIT_TOLERANCE) | (rec.pos > hi + LIMIT_TOLERANCE)).any(axis=1)
    if trip is not None:
        assert rec.end_reason == "limit" and robot.trip is trip
        assert outside[-1] and not outside[:-1].any()
        assert np.all(robot.v == 0) and not robot.running
        try:
            robot.start()
        except JointLangRuntimeError as err:
            assert "cannot start" in err.message
        else:
            raise AssertionError("StartTimer() started with a joint outside its range")
    else:
        assert not outside.any()
        assert rec.end_reason in ("done", "stopped")
        assert np.all(robot.v == 0)
        robot.start()               # a run that did not trip leaves the arm ready for the next one
        assert robot.running


@settings(CI, max_examples=60, deadline=None)
@given(scenarios())
def test_the_same_program_gives_a_bit_identical_run(scenario):
    a, trip_a = perform(*scenario)
    b, trip_b = perform(*scenario)
    ra, rb = a.recording, b.recording
    for name in ("t", "pos", "vel", "acc", "hand"):
        assert getattr(ra, name).tobytes() == getattr(rb, name).tobytes(), name
    assert (ra.end_reason, ra.message) == (rb.end_reason, rb.message)
    assert (trip_a is None) == (trip_b is None)
    assert a.q.tobytes() == b.q.tobytes()


def test_a_run_ending_a_rounding_error_past_its_limit_can_start_again():
    """0.1 deg/s for 3 s ends at 0.30000000000000004 on a joint whose range ends at 0.3: no trip
    (the simulator's tolerance), so StartTimer() must not call the joint out of range."""
    arm = arm_from_dict({"name": "edge", "length_unit": "cm", "joints": [
        {"theta": 0.0, "d": 0.0, "a": 1.0, "alpha": 0.0, "range": [-1.0, 0.3], "max_accel": 1e6, "home": 0.0}]})
    robot = Robot(arm)
    robot.push(1, [0.1], 3.0)
    robot.start()
    robot.finish()
    assert robot.recording.end_reason == "done" and robot.q[0] > 0.3
    robot.start()
    assert robot.running
