"""Gripping, carrying, releasing and collisions on scripted scenes with hand-computed expectations.

The pick-and-place SCARA (arms/scara_gripper.toml): links 25 and 20 cm at z = 30, the hand at
z = 25 - q3 straight below the end of link 2, the wrist turning the hand about the downward axis;
grip tolerance 2 cm, link radii 2.5, 2, 1, 0.8 cm.  At home the hand is at (45, 0, 25).
"""

import math
import shutil
import subprocess

import numpy as np
import pytest

from jointlang_kernel.errors import JointLangError, LimitSwitchError
from jointlang_kernel.robot.collision import CollisionError


def value(s, expression):
    s.execute(f"disp({expression});")
    return s.out.pop()


def position(s, ident):
    return s.robot.workspace.things[ident - 1].position


def test_gripping_needs_the_hand_within_tolerance_of_the_top_centre(session):
    session.execute('int box = PlaceBox(45, 0, 4, 4, 4, 0, "red");')
    session.execute("SetJointAngle(3, 18.9); Grip(1);")        # the hand at z = 6.1: 2.1 above the top
    assert session.robot.workspace.held == 0
    session.execute("Grip(0); SetJointAngle(3, 19.1); Grip(1);")   # 1.9 above it
    assert session.robot.workspace.held == 1
    session.execute("int h = Holding();")
    assert {v.name: v.value for v in session.interpreter.variables()}["h"] == 1


def test_the_held_object_moves_rigidly_with_set_joint_angle_and_is_set_down_straight_below(session):
    session.execute('int box = PlaceBox(45, 0, 4, 4, 4, 0, "red"); SetJointAngle(3, 21); Grip(1);')
    session.execute("SetJointAngle(3, 11);")                  # lift by 10
    assert position(session, 1) == pytest.approx((45.0, 0.0, 10.0))
    session.execute("SetJointAngle(1, 90);")                  # the whole arm turns a quarter
    assert position(session, 1) == pytest.approx((0.0, 45.0, 10.0), abs=1e-12)
    assert session.robot.workspace.things[0].yaw == pytest.approx(90.0)
    session.execute("SetJointAngle(4, 30);")                  # the wrist turns about the downward axis
    assert session.robot.workspace.things[0].yaw == pytest.approx(60.0)
    assert position(session, 1) == pytest.approx((0.0, 45.0, 10.0), abs=1e-12)
    session.robot.set_pose([90.0, -90.0, 11.0, 30.0])         # a slider move: the elbow folds
    hand = session.robot.hand()
    assert hand == pytest.approx([20.0, 25.0, 14.0], abs=1e-12)
    assert position(session, 1) == pytest.approx((20.0, 25.0, 10.0), abs=1e-12)
    session.execute("Grip(0);")
    assert session.robot.workspace.held == 0
    assert position(session, 1) == pytest.approx((20.0, 25.0, 0.0), abs=1e-12)
    session.execute("matrix p = GetObjectPosition(1);")
    p = {v.name: v.value for v in session.interpreter.variables()}["p"]
    assert p.shape == (3, 1) and p[:, 0] == pytest.approx([20.0, 25.0, 0.0], abs=1e-12)


def test_carried_by_a_trajectory_the_object_follows_every_sample(session):
    session.execute('int box = PlaceBox(45, 0, 4, 4, 4, 0, "red"); SetJointAngle(3, 21); Grip(1);')
    # lift 20 cm, then turn the shoulder 45 degrees: profiles within the acceleration limits
    session.execute("""
PushJointPoly(3, [0; -30; 15], 2);        // -15 t^2 + 5 t^3 over 2 s: up 20
PushJointPoly(1, [0; 0; 0], 2);
PushJointPoly(1, [0; 67.5; -33.75], 2);   // 67.5/2 t^2 - 33.75/3 t^3 over 2 s = 45 degrees
StartTimer();
""")
    rec = session.robot.recording
    hands = rec.hand
    objects = rec.objects[:, 0]
    assert objects[:, :3] == pytest.approx(hands - [0.0, 0.0, 4.0], abs=1e-9)
    assert objects[:, 3] == pytest.approx(np.degrees(np.arctan2(hands[:, 1], hands[:, 0])), abs=1e-9)
    assert position(session, 1) == pytest.approx(tuple(hands[-1] - [0.0, 0.0, 4.0]), abs=1e-9)
    assert rec.object_kinds == ["object 1 (box)"]


def test_the_recording_and_the_m_export_carry_object_positions(session, tmp_path):
    session.execute('int box = PlaceBox(45, 0, 4, 4, 4, 0, "red"); int ob = PlaceObstacle(-30, 0, 5, 5, 5, 0);')
    session.execute("SetJointAngle(3, 21); Grip(1); PushJointPoly(3, [-10], 1); StartTimer(); ExportM(\"pick.m\");")
    rec = session.robot.recording
    assert rec.objects.shape == (len(rec), 2, 4)
    assert (rec.objects[:, 1] == [-30.0, 0.0, 0.0, 0.0]).all()
    assert rec.objects[-1, 0, 2] == pytest.approx(rec.hand[-1, 2] - 4.0)
    text = (tmp_path / "pick.m").read_text()
    assert "objects = [" in text and "object_names = {'object 1 (box)', 'obstacle 2 (box)'};" in text
    if shutil.which("octave-cli"):
        proc = subprocess.run(["octave-cli", "--no-gui", "--norc", "--eval",
                               "pick; printf('%d %d %.17g\\n', size(objects), objects(end, 3));"],
                              cwd=tmp_path, capture_output=True, text=True, timeout=120, check=True)
        rows, cols, z = proc.stdout.split()[-3:]
        assert (int(rows), int(cols)) == (len(rec), 8) and float(z) == rec.objects[-1, 0, 2]


def _first_tick(condition, samples):
    """Index of the first sample meeting ``condition``."""
    return next(i for i, q in enumerate(samples) if condition(q))


def test_a_link_hitting_an_obstacle_stops_the_run_like_a_limit_switch(session):
    # a tall obstacle at (0, 45): the end of link 2 (radius 2, at radius 45 from the base) reaches
    # its face x = 3 when 45 cos(q1) < 3 + 2
    session.execute("int ob = PlaceObstacle(0, 45, 6, 6, 40, 0);")
    with pytest.raises(CollisionError) as caught:
        session.execute("PushJointPoly(1, [45], 4); StartTimer();")
    rec = session.robot.recording
    q1 = rec.pos[:, 0]
    first = _first_tick(lambda q: 45 * math.cos(math.radians(q)) < 5.0, q1)
    assert len(rec) == first + 1                               # the touching sample is the last one
    t = rec.t[-1]
    assert str(caught.value.message) == f"link 2 (elbow) hit obstacle 1 (box, z 0 to 40) at t = {t:g} s; the run stopped"
    assert isinstance(caught.value, LimitSwitchError)
    assert session.robot.q[0] == q1[-1] and not session.robot.running   # the arm stays there
    with pytest.raises(JointLangError, match="link 2 .elbow. is touching obstacle 1 .box, z 0 to 40., so the timer cannot start"):
        session.execute("StartTimer();")
    session.execute("SetJointAngle(1, 60); PushJointPoly(1, [-10], 1); StartTimer();")   # clear again: it runs
    assert session.robot.recording.end_reason == "done"


def test_the_held_object_hitting_an_obstacle_stops_the_run(session):
    session.execute('int box = PlaceBox(45, 0, 4, 4, 4, 0, "red"); int ob = PlaceObstacle(0, 45, 6, 6, 8, 0);')
    session.execute("SetJointAngle(3, 21); Grip(1); SetJointAngle(3, 15);")   # the box from z = 6 to 10
    with pytest.raises(CollisionError, match=r"the held object 1 \(red box, z 6 to 10\) hit obstacle 2 \(box, z 0 to 8\) at t = "):
        session.execute("PushJointPoly(1, [45], 4); StartTimer();")
    rec = session.robot.recording
    # the box (4 x 4, turned with the arm) reaches the obstacle's face x = 3: its nearest corner
    # is at 45 cos(q1) - 2 cos(q1) - 2 sin(q1) from the y axis... only just before 45 cos(q1) < 3 + 2 sqrt(2)
    q1 = rec.pos[-1, 0]
    assert 45 * math.cos(math.radians(q1)) < 3 + 2 * math.sqrt(2)
    assert 45 * math.cos(math.radians(rec.pos[-2, 0])) > 3 + 2   # the sample before: the box's centre edge was clear
    assert session.robot.workspace.held == 1


def test_coming_down_onto_the_object_to_grip_is_not_a_collision(session):
    session.execute('int box = PlaceBox(45, 0, 4, 4, 4, 0, "red");')
    session.execute("PushJointPoly(3, [0; 31.5; -15.75], 2); StartTimer();")   # 21 cm down in 2 s
    rec = session.robot.recording
    assert rec.end_reason == "done"
    assert rec.hand[-1, 2] == pytest.approx(4.0, abs=0.1)
    session.execute("Grip(1);")
    assert session.robot.workspace.held == 1


def test_coming_down_beside_the_object_is_a_collision(session):
    # the box's edge at x = 45.5, 2.5 cm from the hand's axis (more than the grip tolerance):
    # the hand's end sphere (radius 0.8) touches its top edge when z - 4 < sqrt(0.8^2 - 0.5^2)
    session.execute('int box = PlaceBox(47.5, 0, 4, 4, 4, 0, "red");')
    with pytest.raises(CollisionError, match=r"link 4 \(wrist\) hit object 1 \(red box, z 0 to 4\)"):
        session.execute("PushJointPoly(3, [0; 31.5; -15.75], 2); StartTimer();")
    z = session.robot.recording.hand[:, 2]
    edge = 4.0 + math.sqrt(0.8 ** 2 - 0.5 ** 2)
    assert z[-1] < edge <= z[-2]


def test_placing_errors_are_clear(session):
    with pytest.raises(JointLangError, match="unknown colour 'purple'"):
        session.execute('int b = PlaceBox(1, 2, 3, 4, 5, 0, "purple");')
    with pytest.raises(JointLangError, match="the height of a box must be positive"):
        session.execute('int b2 = PlaceBox(1, 2, 3, 4, 0, 0, "red");')
    with pytest.raises(JointLangError, match="there is no object 1: nothing has been placed"):
        session.execute("matrix p = GetObjectPosition(1);")
    session.execute('int c = PlaceCylinder(10, 10, 2, 3, "Blue");')
    assert session.robot.workspace.things[0].color == (40, 80, 220)
