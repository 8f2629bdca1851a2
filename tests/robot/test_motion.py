"""The motion rules, each against numbers computed by hand (dt = 0.1 s, one joint unless said)."""

from fractions import Fraction

import numpy as np
import pytest

from jointlang_kernel.errors import JointLangRuntimeError, LimitSwitchError
from jointlang_kernel.robot import simulator as simulator_module
from jointlang_kernel.robot.controller import Controller
from jointlang_kernel.robot.events import EVENTS, RobotObserver
from jointlang_kernel.robot.models import load_arm
from jointlang_kernel.robot.robot import Robot
from jointlang_kernel.robot.simulator import Simulator, first_tick_at_or_after, ticks_for

FAST = 1e6  # an acceleration limit that never binds


def test_clamped_acceleration_steps_2_to_6(make_arm):
    """dv = 50 deg/s, MaxA = 180: a = 500 -> 180, 320 -> 180, 140, 0; p by the trapezoid."""
    robot = Robot(make_arm(max_accel=180))
    robot.push(1, [50.0], 0.4)
    robot.start()
    robot.finish()
    rec = robot.recording
    np.testing.assert_allclose(rec.acc[:5, 0], [0, 180, 180, 140, 0], atol=1e-9)
    np.testing.assert_allclose(rec.vel[:5, 0], [0, 18, 36, 50, 50], atol=1e-9)
    np.testing.assert_allclose(rec.pos[:5, 0], [0, 0.9, 3.6, 7.9, 12.9], atol=1e-9)


def test_run_goes_on_until_the_arm_is_at_rest_after_the_queue_is_used_up(make_arm):
    """50 deg/s for 0.3 s; then dv = 0 brakes at -180, -180, -140: at rest at t = 0.6."""
    robot = Robot(make_arm(max_accel=180))
    robot.push(1, [50.0], 0.3)
    robot.start()
    robot.finish()
    rec = robot.recording
    np.testing.assert_allclose(rec.t, [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6], atol=1e-12)
    np.testing.assert_allclose(rec.vel[:, 0], [0, 18, 36, 50, 32, 14, 0], atol=1e-9)
    np.testing.assert_allclose(rec.acc[:, 0], [0, 180, 180, 140, -180, -180, -140], atol=1e-9)
    np.testing.assert_allclose(rec.pos[:, 0], [0, 0.9, 3.6, 7.9, 12.0, 14.3, 15.0], atol=1e-9)
    assert rec.end_reason == "done"


def test_queue_hand_over_and_activity_boundaries(make_arm):
    """10 deg/s on (0, 0.25], 20 deg/s on (0.25, 0.45], then 0: ticks at 0.1 .. 0.5."""
    robot = Robot(make_arm(max_accel=FAST))
    robot.push(1, [10.0], 0.25)
    robot.push(1, [20.0], 0.2)
    robot.start()
    robot.finish()
    rec = robot.recording
    np.testing.assert_allclose(rec.vel[:, 0], [0, 10, 10, 20, 20, 0], atol=1e-9)
    np.testing.assert_allclose(rec.pos[:, 0], [0, 0.5, 1.5, 3.0, 5.0, 6.0], atol=1e-9)
    assert len(rec) == 6


def test_a_boundary_tick_belongs_to_the_polynomial_that_ends_there():
    """(0, 0.3] then (0.3, 0.6]: t_3 = 3*0.1 = 0.30000000000000004 is still the first (1e-9 tolerance)."""
    c = Controller(1)
    c.push(0, [1.0], 0.3)
    c.push(0, [2.0], 0.3)
    t = np.arange(1, 8) * 0.1
    np.testing.assert_array_equal(c.commanded(t, 0.0)[0][:, 0], [1, 1, 1, 2, 2, 2, 0])


def test_polynomial_is_evaluated_at_tau_from_its_own_start():
    """Second polynomial v = 1 + 2 tau starts at 0.2: at t = 0.3, 0.4 it gives 1.2, 1.4."""
    c = Controller(1)
    c.push(0, [5.0], 0.2)
    c.push(0, [[1.0], [2.0]], 0.2)
    np.testing.assert_allclose(c.commanded(np.arange(1, 6) * 0.1, 0.0)[0][:, 0], [5, 5, 1.2, 1.4, 0], atol=1e-12)


def test_push_during_a_run_starts_now_or_at_the_end_of_the_previous(make_arm):
    robot = Robot(make_arm(max_accel=FAST))
    robot.start()
    robot.wait(0.2)
    seg = robot.push(1, [10.0], 0.1)      # empty queue: starts now, t = 0.2
    assert seg.start == pytest.approx(0.2)
    later = robot.push(1, [20.0], 0.1)    # after the previous: starts at 0.3
    assert later.start == pytest.approx(0.3)
    robot.finish()
    np.testing.assert_allclose(robot.recording.vel[:, 0], [0, 0, 0, 10, 20, 0], atol=1e-9)


def test_a_gap_between_polynomials_asks_for_zero_velocity(make_arm):
    robot = Robot(make_arm(max_accel=FAST))
    robot.push(1, [10.0], 0.1)
    robot.start()
    robot.wait(0.3)
    robot.push(1, [10.0], 0.1)            # starts at t = 0.3: active at 0.4
    robot.finish()
    np.testing.assert_allclose(robot.recording.vel[:, 0], [0, 10, 0, 0, 10, 0], atol=1e-9)


def test_stop_timer_at_ends_at_the_first_tick_at_or_after_t(make_arm):
    robot = Robot(make_arm(max_accel=FAST))
    robot.push(1, [10.0], 5.0)
    robot.stop_at(0.25)
    robot.start()
    robot.finish()
    rec = robot.recording
    np.testing.assert_allclose(rec.t, [0, 0.1, 0.2, 0.3], atol=1e-12)
    assert rec.end_reason == "stopped"
    assert not robot.running and robot.v.tolist() == [0.0] and not robot.controller.pending


def test_stop_timer_at_keeps_an_idle_arm_running_until_t(make_arm):
    robot = Robot(make_arm())
    robot.stop_at(0.7)   # 7 * 0.1 = 0.7000000000000001 >= 0.7 - 1e-9
    robot.start()
    robot.finish()
    assert len(robot.recording) == 8


def test_stop_timer_at_during_a_wait_ends_the_wait_there(make_arm):
    robot = Robot(make_arm())
    robot.start()
    robot.stop_at(0.2)
    robot.wait(1.0)
    assert not robot.running and robot.time == pytest.approx(0.2)
    with pytest.raises(JointLangRuntimeError, match="no run is in progress"):
        robot.wait(0.1)


@pytest.mark.parametrize("seconds, ticks", [(0.0, 0), (0.05, 1), (0.1, 1), (0.25, 3), (0.3, 3), (0.7, 7), (1.0, 10)])
def test_wait_rounds_up_to_whole_ticks(seconds, ticks, make_arm):
    assert ticks_for(seconds, 0.1) == ticks
    robot = Robot(make_arm())
    robot.start()
    robot.wait(seconds)
    assert robot.k == ticks and len(robot.recording) == ticks + 1


def test_wait_moves_the_arm_and_getters_see_it(make_arm):
    robot = Robot(make_arm(max_accel=FAST))
    robot.push(1, [10.0], 1.0)
    robot.start()
    robot.wait(0.3)
    assert robot.time == pytest.approx(0.3)
    assert robot.q[0] == pytest.approx(2.5)   # 0.5 + 1 + 1
    assert robot.v[0] == pytest.approx(10.0)


def test_wait_before_start_timer_is_an_error(make_arm):
    with pytest.raises(JointLangRuntimeError, match="StartTimer"):
        Robot(make_arm()).wait(1.0)


def test_limit_switch_trip_records_the_tick_and_blocks_start_until_moved_back(make_arm):
    """Range [-1, 1], 10 deg/s: p = 0.5 at 0.1 s, 1.5 at 0.2 s -> trip at the upper limit."""
    robot = Robot(make_arm(lo=-1, hi=1, max_accel=FAST))
    robot.push(1, [10.0], 1.0)
    robot.start()
    with pytest.raises(LimitSwitchError) as info:
        robot.finish()
    message = info.value.message
    for part in ("joint 1", "upper limit", "1 deg", "t = 0.2 s", "1.5 deg"):
        assert part in message
    rec = robot.recording
    np.testing.assert_allclose(rec.pos[:, 0], [0, 0.5, 1.5], atol=1e-12)
    assert rec.end_reason == "limit" and robot.trip is not None
    assert robot.q[0] == pytest.approx(1.5) and robot.v[0] == 0.0 and not robot.running
    with pytest.raises(JointLangRuntimeError, match="outside its range"):
        robot.start()
    robot.set_joint(1, 0.5)
    assert robot.trip is None
    robot.start()


def test_lower_limit_trip_is_named(make_arm):
    robot = Robot(make_arm(lo=-1, hi=1, max_accel=FAST))
    robot.push(1, [-30.0], 1.0)
    robot.start()
    with pytest.raises(LimitSwitchError, match="lower limit"):
        robot.finish()
    assert len(robot.recording) == 2   # p = -1.5 at the first tick


def test_a_joint_driven_back_exactly_onto_its_limit_does_not_trip_on_rounding(make_arm):
    """Out to 0.3 and back by the same trapezoids: the sum lands a few ulps below 0, not a trip."""
    robot = Robot(make_arm(lo=0, hi=10, max_accel=FAST))
    robot.push(1, [0.1], 3.0)
    robot.push(1, [-0.1], 3.0)
    robot.start()
    robot.finish()
    rec = robot.recording
    assert rec.end_reason == "done" and robot.trip is None
    assert abs(rec.pos[-1, 0]) < 1e-12


def test_a_joint_past_its_limit_by_more_than_the_tolerance_trips(make_arm):
    robot = Robot(make_arm(lo=0, hi=10, max_accel=FAST))
    robot.push(1, [-1e-6], 1.0)
    robot.start()
    with pytest.raises(LimitSwitchError, match="lower limit"):
        robot.finish()
    assert len(robot.recording) == 2


def test_tick_times_come_from_k_not_a_running_sum(make_arm):
    robot = Robot(make_arm())
    robot.stop_at(100.0)
    robot.start()
    robot.finish()
    t = robot.recording.t
    np.testing.assert_array_equal(t, np.arange(1001) / 10)   # the decimal times: t_3 is 0.3
    assert repr(float(t[3])) == "0.3" and robot.time == 100.0


def test_recording_starts_with_the_state_at_start_timer():
    arm = load_arm("two_link_planar")
    robot = Robot(arm)
    robot.push(1, [10.0], 0.5)
    robot.start()
    rec = robot.recording
    assert len(rec) == 1 and rec.t[0] == 0.0
    np.testing.assert_array_equal(rec.pos[0], [0.0, 180.0])
    np.testing.assert_array_equal(rec.acc[0], [0.0, 0.0])
    np.testing.assert_allclose(rec.hand[0], arm.hand([0, 180]), atol=1e-12)
    robot.finish()
    np.testing.assert_allclose(rec.hand, arm.hands(rec.pos), atol=1e-12)


def test_start_timer_twice_is_an_error(make_arm):
    robot = Robot(make_arm())
    robot.start()
    with pytest.raises(JointLangRuntimeError, match="already called"):
        robot.start()


def test_a_run_longer_than_the_cap_stops_with_a_message(monkeypatch, make_arm):
    robot = Robot(make_arm())
    robot.simulator.max_ticks = 25
    robot.push(1, [1.0], 100.0)
    robot.start()
    with pytest.raises(JointLangRuntimeError, match="hours of simulated time"):
        robot.finish()
    assert len(robot.recording) == 26 and robot.recording.end_reason == "cap" and not robot.running
    assert simulator_module.MAX_RUN_SECONDS == 7200.0
    assert Simulator(make_arm()).max_ticks == 72000


def test_first_tick_at_or_after_uses_the_tolerance():
    assert first_tick_at_or_after(0.3, 0.1) == 3
    assert first_tick_at_or_after(0.3 + 5e-10, 0.1) == 3
    assert first_tick_at_or_after(0.3 + 2e-9, 0.1) == 4
    assert first_tick_at_or_after(0.0, 0.1) == 0


def _reference(arm, segments, ticks):
    """The paper's algorithm written out per joint and per tick with Python floats."""
    dt = arm.dt
    out = []
    for j, joint in enumerate(arm.joints):
        p, v, rows = joint.home, 0.0, []
        for k in range(1, ticks + 1):
            t = float(k * Fraction(repr(dt)))   # the decimal tick time, rounded once
            dv = 0.0
            for s, d, c in segments[j]:
                if s + 1e-9 < t <= s + d + 1e-9:
                    dv = 0.0
                    for x in reversed(c):
                        dv = dv * (t - s) + x
            a = (dv - v) / dt
            if a > joint.max_accel:
                a = joint.max_accel
            elif a < -joint.max_accel:
                a = -joint.max_accel
            pv = v
            v = v + a * dt
            p = p + (v + pv) / 2 * dt
            rows.append((p, v, a))
        out.append(rows)
    return np.array(out).transpose(1, 0, 2)  # (ticks, joints, 3)


def test_vectorised_simulator_equals_the_per_joint_algorithm_exactly():
    arm = load_arm("ur5")
    rng = np.random.default_rng(7)
    robot = Robot(arm)
    segments = [[] for _ in range(arm.n)]
    for j in range(arm.n):
        for _ in range(3):
            c = rng.uniform(-20, 20, size=rng.integers(1, 4)).tolist()
            seg = robot.push(j + 1, c, float(rng.choice([0.25, 0.5, 1.0])))
            segments[j].append((seg.start, seg.duration, c))
    robot.stop_at(4.0)
    robot.start()
    robot.finish()
    ref = _reference(arm, segments, 40)
    rec = robot.recording
    np.testing.assert_array_equal(rec.pos[1:], ref[:, :, 0])
    np.testing.assert_array_equal(rec.vel[1:], ref[:, :, 1])
    np.testing.assert_array_equal(rec.acc[1:], ref[:, :, 2])


def test_same_program_same_numbers():
    def run():
        robot = Robot("puma560")
        for j in range(1, 7):
            robot.push(j, [5.0, -1.0], 3.0)
        robot.start()
        robot.finish()
        return robot.recording

    a, b = run(), run()
    np.testing.assert_array_equal(a.pos, b.pos)
    np.testing.assert_array_equal(a.hand, b.hand)


def test_push_errors_name_the_problem():
    robot = Robot(load_arm("two_link_planar"))
    with pytest.raises(JointLangRuntimeError, match="joints 1 to 2"):
        robot.push(3, [1.0], 1.0)
    with pytest.raises(JointLangRuntimeError, match="row or column vector"):
        robot.push(1, np.ones((2, 2)), 1.0)
    with pytest.raises(JointLangRuntimeError, match="must be positive"):
        robot.push(1, [1.0], 0.0)


def test_set_joint_only_without_a_run_and_inside_the_range():
    robot = Robot(load_arm("two_link_planar"))
    with pytest.raises(JointLangRuntimeError, match="range is -180 to 180"):
        robot.set_joint(1, 200.0)
    robot.start()
    with pytest.raises(JointLangRuntimeError, match="while a run is in progress"):
        robot.set_joint(1, 10.0)


def test_keyboard_interrupt_is_an_emergency_stop_that_keeps_the_recording(make_arm):
    from jointlang_kernel.errors import EmergencyStop

    class Interrupter(RobotObserver):
        def ticks(self, robot, start, stop):
            if stop - 1 == 4:
                raise KeyboardInterrupt

    robot = Robot(make_arm(max_accel=FAST))
    robot.pace = 1e-9   # paced: one tick per block
    robot.observers.append(Interrupter())
    robot.push(1, [10.0], 10.0)
    robot.start()
    with pytest.raises(EmergencyStop, match="emergency stop"):
        robot.finish()
    assert not robot.running and robot.recording.end_reason == "estop"
    assert robot.v.tolist() == [0.0] and len(robot.recording) >= 5


def test_observers_see_every_event_in_order(make_arm):
    events = []

    class Log(RobotObserver):
        pass

    for name in EVENTS:
        setattr(Log, name, lambda self, robot, *a, event=name: events.append((event, *a)))

    robot = Robot(make_arm(max_accel=FAST))
    robot.observers.append(Log())
    robot.set_joint(1, 1.0)
    robot.set_trace(True)
    robot.push(1, [10.0], 0.2)
    robot.start()
    robot.finish()
    assert events == [("pose_changed",), ("trace_changed",), ("run_started",),
                      ("ticks", 1, 4), ("run_ended",)]


def _fake_wall_clock(monkeypatch, late: float = 0.0) -> tuple[list[float], list[float]]:
    """The run loop's wall clock made a fake one: each sleep advances it by what was asked plus
    ``late`` (a busy machine wakes the thread late); (the sleeps asked, the clock)."""
    from jointlang_kernel.robot import run as run_module

    slept, clock = [], [0.0]

    def sleep(seconds: float) -> None:
        slept.append(seconds)
        clock[0] += seconds + late

    monkeypatch.setattr(run_module._wallclock, "sleep", sleep)
    monkeypatch.setattr(run_module._wallclock, "monotonic", lambda: clock[0])
    return slept, clock


def test_pace_sleeps_but_leaves_the_numbers_alone(monkeypatch, make_arm):
    fast, paced = Robot(make_arm(max_accel=180)), Robot(make_arm(max_accel=180))
    fast.push(1, [50.0], 0.3)
    fast.start()
    fast.finish()
    slept, clock = _fake_wall_clock(monkeypatch)
    paced.pace = 1.0
    paced.push(1, [50.0], 0.3)
    paced.start()
    paced.finish()
    np.testing.assert_array_equal(fast.recording.pos, paced.recording.pos)
    assert len(slept) == 6 and all(0 < s <= 0.1 + 1e-12 for s in slept)
    assert clock[0] == pytest.approx(0.6)


def test_late_wake_ups_on_a_busy_machine_do_not_add_up_in_a_paced_run(monkeypatch, make_arm):
    """Every tick is due at its own time counted from the first, so a run whose sleeps each end
    30 ms late still takes its simulated time plus one lateness, not one per tick."""
    slept, clock = _fake_wall_clock(monkeypatch, late=0.03)
    robot = Robot(make_arm(max_accel=180))
    robot.pace = 1.0
    robot.push(1, [50.0], 3.0)
    robot.start()
    robot.finish()
    ticks = len(robot.recording) - 1
    assert ticks > 30 and clock[0] == pytest.approx(ticks * robot.arm.dt + 0.03)


def test_set_pose_validates_each_joint_and_reset_clears_everything():
    robot = Robot(load_arm("two_link_planar"))
    with pytest.raises(JointLangRuntimeError, match="joint 2"):
        robot.set_pose([0, 195])
    robot.set_pose([10, 20])
    robot.push(1, [1.0], 1.0)
    robot.start()
    robot.finish()
    robot.reset()
    assert robot.recording is None and not robot.controller.pending and robot.q.tolist() == [0.0, 180.0]


def test_tick_observers_see_each_block_in_the_recording_and_the_state_of_its_last_tick(make_arm):
    seen = []

    class Watch(RobotObserver):
        def ticks(self, robot, start, stop):
            seen.append((start, stop, robot.k, float(robot.q[0]), robot.recording.pos[start:stop, 0].tolist(),
                         len(robot.recording)))

    robot = Robot(make_arm(max_accel=FAST))
    robot.observers.append(Watch())
    robot.push(1, [10.0], 0.3)
    robot.start()
    robot.finish()
    assert [(start, stop, k) for start, stop, k, _, _, _ in seen] == [(1, 5, 4)]
    np.testing.assert_allclose(seen[0][4], [0.5, 1.5, 2.5, 3.0], atol=1e-9)
    assert seen[0][3] == 3.0 and seen[0][5] >= 5


def test_a_runaway_polynomial_trips_a_switch_instead_of_going_nan(make_arm):
    robot = Robot(make_arm(max_accel=FAST))
    robot.push(1, [1e308, 1e308], 1.0)
    robot.start()
    with pytest.raises(LimitSwitchError):
        robot.finish()
    assert not robot.running


def test_an_arm_with_its_own_dt_ticks_at_k_times_dt(make_arm):
    """dt = 0.05, 10 deg/s for 0.1 s with no binding limit: two ticks of 0.5 deg, then at rest."""
    robot = Robot(make_arm(max_accel=FAST, dt=0.05))
    robot.push(1, [10.0], 0.1)
    robot.start()
    robot.finish()
    rec = robot.recording
    np.testing.assert_array_equal(rec.t, [0, 0.05, 0.1, 0.15])   # 3 * 0.05 would be 0.15000000000000002
    np.testing.assert_allclose(rec.pos[:, 0], [0, 0.25, 0.75, 1.0], atol=1e-12)
