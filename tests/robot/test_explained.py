"""What the polynomials commanded beside what the arm did, and the notes that explain the difference.

Every expected number is derived by hand in the test's docstring, or by an independent computation
(numpy's polynomial integration, a per-tick loop written out with Python floats).
"""

import numpy as np
import pytest
from numpy.polynomial import polynomial as P

from jointlang_kernel.robot.controller import Controller
from jointlang_kernel.robot.recording import held_back_note
from jointlang_kernel.robot.robot import Robot
from jointlang_kernel.session import Session

FAST = 1e6  # an acceleration limit that never binds

# notebook 03's program, with its "going further" move time as a parameter
NOTEBOOK_03 = """
matrix derivative(matrix c)
{
    return [c[2,1]; 2*c[3,1]; 3*c[4,1]; 0];
}
matrix cubic_velocity(double start, double finish, double tf)
{
    matrix A = [1, 0,  0,    0;
                1, tf, tf^2, tf^3;
                0, 1,  0,    0;
                0, 1,  2*tf, 3*tf^2];
    matrix b = [start; finish; 0; 0];
    return derivative(A^-1 * b);
}
double start1 = 0;
double finish1 = 90;
double start2 = 180;
double finish2 = 0;
double move_time = MOVE_TIME;

SetJointAngle(1, start1);
SetJointAngle(2, start2);

PushJointPoly(1, cubic_velocity(start1, finish1, move_time), move_time);
PushJointPoly(2, cubic_velocity(start2, finish2, move_time), move_time);

Trace(1);
StartTimer();
"""


def test_travel_is_the_exact_integral_of_the_polynomials_between_ticks():
    """v = 1 + 2 tau on (0, 0.25]: over (0, 0.1] 0.1 + 0.01 = 0.11, over (0.1, 0.2] 0.1 + 0.03 = 0.13,
    over (0.2, 0.3] only up to 0.25: 0.05 + 0.0225 = 0.0725; then nothing."""
    c = Controller(1)
    c.push(0, [1.0, 2.0], 0.25)
    vel, travel = c.commanded(np.array([0.1, 0.2, 0.3, 0.4]), 0.0)
    np.testing.assert_allclose(vel[:, 0], [1.2, 1.4, 0, 0], atol=1e-12)
    np.testing.assert_allclose(travel[:, 0], [0.11, 0.13, 0.0725, 0], atol=1e-12)


def test_a_polynomial_between_two_ticks_is_still_integrated():
    """10 deg/s on (0, 0.05]: no tick sees it, but it leads 0.5 deg away; the next block still counts it."""
    c = Controller(1)
    c.push(0, [10.0], 0.05)
    vel, travel = c.commanded(np.array([0.1]), 0.0)
    assert vel[0, 0] == 0 and travel[0, 0] == pytest.approx(0.5)


def test_unlimited_constant_velocity_is_followed_exactly(make_arm):
    """With a limit that never binds, a constant velocity is matched tick for tick: the actual
    series equal the commanded ones and nothing is held back."""
    robot = Robot(make_arm(max_accel=FAST))
    robot.push(1, [10.0], 0.5)
    robot.start()
    robot.finish()
    rec = robot.recording
    np.testing.assert_allclose(rec.cmd_vel[:, 0], [0, 10, 10, 10, 10, 10, 0], atol=1e-12)
    np.testing.assert_allclose(rec.cmd_pos[:, 0], [0, 1, 2, 3, 4, 5, 5], atol=1e-12)
    np.testing.assert_allclose(rec.vel[:, 0], rec.cmd_vel[:, 0], atol=1e-9)
    assert not rec.held.any() and rec.held_back() == []


def test_held_back_ticks_are_where_the_clamp_cut_the_acceleration(make_arm):
    """50 deg/s for 0.4 s, limit 180: the wanted accelerations are 500, 320 (cut), 140 (not), 0, then
    braking -500, -320 (cut), -140: held back 4 ticks = 0.4 s; it ends at 20.0, where 50 * 0.4 leads."""
    robot = Robot(make_arm(max_accel=180))
    robot.push(1, [50.0], 0.4)
    robot.start()
    robot.finish()
    rec = robot.recording
    assert rec.held[:, 0].tolist() == [False, True, True, False, False, True, True, False]
    [held] = rec.held_back()
    assert held.seconds == pytest.approx(0.4)
    assert held.commanded_end == pytest.approx(20.0) and held.actual_end == pytest.approx(20.0)
    assert held_back_note(rec, held) == ("joint 1 (joint1) was held back by its 180°/s² limit for 0.4 s and "
                                         "ended 0.0° from where its polynomials lead (20.0°)")


def _independent_run(coeffs, start, tf, max_accel=180.0, dt=0.1):
    """The paper's Steps 2-6 for one joint, written out with Python floats: (end, held ticks)."""
    p, v, held, k = start, 0.0, 0, 0
    while True:
        k += 1
        t = k / 10 if dt == 0.1 else k * dt
        dv = sum(c * t ** i for i, c in enumerate(coeffs)) if t <= tf + 1e-9 else 0.0
        wanted = (dv - v) / dt
        held += abs(wanted) > max_accel
        a = max(-max_accel, min(max_accel, wanted))
        pv, v = v, v + a * dt
        p += (v + pv) / 2 * dt
        if t > tf and abs(v) <= 1e-9:
            return p, held


def _cubic_velocity(start, finish, tf):
    """Notebook 03's cubic, solved independently: the velocity coefficients, lowest order first."""
    a = np.array([[1, 0, 0, 0], [1, tf, tf ** 2, tf ** 3], [0, 1, 0, 0], [0, 1, 2 * tf, 3 * tf ** 2]], float)
    return P.polyder(np.linalg.solve(a, [start, finish, 0, 0]))


def test_notebook_03_with_move_time_1_5_notes_the_held_back_joints(session, sink):
    """joint 2 ends at 19.8 deg instead of 0: the clamp cuts 9 ticks speeding up and 8 slowing down."""
    session.execute(NOTEBOOK_03.replace("MOVE_TIME", "1.5"), "In[5]", cell=True)
    rec = session.robot.recording
    notes = [w for w in sink.warnings if "held back" in w]
    assert len(notes) == 2 and all(w.startswith("warning: joint ") for w in notes)
    for j, (start, finish) in enumerate(((0, 90), (180, 0))):
        coeffs = _cubic_velocity(start, finish, 1.5)
        end, held_ticks = _independent_run(list(coeffs), start, 1.5)
        leads = start + P.polyval(1.5, P.polyint(coeffs))     # the integral of the commanded velocity
        assert rec.pos[-1, j] == pytest.approx(end, abs=1e-9)
        assert rec.cmd_pos[-1, j] == pytest.approx(leads, abs=1e-9)
        name = ("shoulder", "elbow")[j]
        assert notes[j] == (f"warning: joint {j + 1} ({name}) was held back by its 180°/s² limit for "
                            f"{held_ticks / 10:g} s and ended {abs(end - leads):.1f}° from where its "
                            f"polynomials lead ({leads + 0.0:.1f}°)")
    assert notes[1] == ("warning: joint 2 (elbow) was held back by its 180°/s² limit for 1.7 s and ended "
                        "19.8° from where its polynomials lead (0.0°)")
    assert notes[0].endswith("for 0.5 s and ended 1.1° from where its polynomials lead (90.0°)")


def test_notebook_03_with_move_time_0_5_ends_about_60_degrees_short(session, sink):
    session.execute(NOTEBOOK_03.replace("MOVE_TIME", "0.5"), "In[5]", cell=True)
    end = session.robot.recording.pos[-1]
    assert end[0] == pytest.approx(_independent_run(list(_cubic_velocity(0, 90, 0.5)), 0, 0.5)[0], abs=1e-9)
    assert 55 < 90 - end[0] < 65
    assert "ended 61.2° from where its polynomials lead (90.0°)" in sink.warnings[0]


def test_the_shipped_move_time_of_3_s_is_not_held_back(session, sink):
    session.execute(NOTEBOOK_03.replace("MOVE_TIME", "3"), "In[5]", cell=True)
    assert sink.warnings == [] and not session.robot.recording.held.any()


def test_a_prismatic_joint_is_noted_in_its_length_unit(sink, tmp_path):
    session = Session("scara", warn=sink.warnings.append, workdir=tmp_path, write=sink.out.append)
    prismatic = next(i for i, j in enumerate(session.robot.arm.joints) if j.type == "prismatic") + 1
    joint = session.robot.arm.joints[prismatic - 1]
    session.execute(f"PushJointPoly({prismatic}, [1000], 0.3); StartTimer();", "p.jc", cell=True)
    unit = session.robot.arm.length_unit
    assert any(f"joint {prismatic} ({joint.name}) was held back by its {joint.max_accel:g} {unit}/s² limit" in w
               and w.endswith(f" {unit})") for w in sink.warnings)


SHORT = ("the polynomial for joint {j} lasts {d} s, no more than one tick (dt = 0.1 s): the simulator asks for "
         "its velocity at one tick at most, or at none when it falls between two ticks; give a polynomial several ticks")


def test_a_push_of_one_tick_or_less_warns_at_its_call(session, sink):
    session.execute("void main() {\n    PushJointPoly(1, [10], 0.2);\n    PushJointPoly(1, [10], 0.1);\n"
                    "    PushJointPoly(2, [10], 0.04);\n    StartTimer();\n}", "short.jc")
    short = [w for w in sink.warnings if "one tick" in w]
    assert short == ["short.jc:3:5: warning: " + SHORT.format(j=1, d=0.1),
                     "short.jc:4:5: warning: " + SHORT.format(j=2, d=0.04)]
    rec = session.robot.recording
    # 0.04 s falls between t = 0 and the first tick: joint 2 never moves, though its polynomial leads 0.4 deg
    assert (rec.pos[:, 1] == 180).all() and rec.cmd_pos[-1, 1] == pytest.approx(180.4)


def test_a_loop_of_short_pushes_warns_once_for_its_line(session, sink):
    session.execute("for (int i = 1; i <= 40; i++) {\n    PushJointPoly(1, [45], 0.1);\n}\nStartTimer();",
                    "In[2]", cell=True)
    assert [w for w in sink.warnings if "one tick" in w] == ["In[2]:2:5: warning: " + SHORT.format(j=1, d=0.1)]
    session.execute("PushJointPoly(1, [45], 0.1);", "In[3]", cell=True)   # a new run of code warns again
    assert sum("one tick" in w for w in sink.warnings) == 2


def test_one_tick_feedback_pushes_during_a_run_are_not_warned(session, sink):
    """Notebook 06's servo: push for one tick, Wait one tick. Each push is sampled once and steers the arm."""
    session.execute("StartTimer();\nfor (int i = 1; i <= 5; i++) {\n    PushJointPoly(1, [10], 0.1);\n    Wait(0.1);\n}",
                    "In[1]", cell=True)
    assert sink.warnings == [] and session.robot.recording.pos[-1, 0] > 4


def test_a_push_during_a_run_that_no_tick_sees_is_warned(session, sink):
    """Pushed at t = 0.1 for 0.05 s: (0.1, 0.15] holds no tick (the next is 0.2), so it does nothing."""
    session.execute("StartTimer();\nWait(0.1);\n  PushJointPoly(1, [10], 0.05);", "In[1]", cell=True)
    assert sink.warnings == [
        "In[1]:3:3: warning: the polynomial for joint 1 lasts 0.05 s and falls between two ticks (dt = 0.1 s), so "
        "the simulator never asks for its velocity: it does nothing; give it at least one tick"]
    assert (session.robot.recording.pos[:, 0] == 0).all()


@pytest.mark.parametrize("start, end, ticks", [
    (0.0, 0.1, 1), (0.0, 0.05, 0), (0.1, 0.15, 0), (0.1, 0.2, 1), (0.0, 0.3, 3), (0.25, 0.45, 2),
    (0.3, 0.30000000000000004 + 0.1, 1), (0.05, 0.1 - 5e-10, 1),
])
def test_ticks_within_counts_the_ticks_the_controller_samples(start, end, ticks):
    from jointlang_kernel.robot.simulator import ticks_within

    c = Controller(1)
    c.push(0, [1.0], end - start, now=start)
    sampled = int((c.commanded(np.arange(1, 8) / 10, 0.0)[0][:, 0] != 0).sum())
    assert ticks_within(start, end, 0.1) == sampled == ticks
