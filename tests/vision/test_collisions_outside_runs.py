"""Collisions outside runs (SetJointAngle, %pose, the sliders) and with the table, hand-computed.

The pick-and-place SCARA (arms/scara_gripper.toml, table_z = 0): link 1 a column 30 cm up the base's
z axis then 25 cm out, link 2 20 cm at z = 30, the quill (link 3) from z = 30 down to z = 30 - q3,
the wrist (link 4) on to the hand at z = 25 - q3; link radii 2.5, 2, 1, 0.8 cm.  The end of link 2
is at 45 (cos q1, sin q1, 30) with the elbow straight.
"""

import re

import pytest

from jointlang_kernel.errors import JointLangError, JointLangRuntimeError
from jointlang_kernel.robot.collision import CollisionError
from jointlang_kernel.robot.models import available_arms, parse_arm
from jointlang_kernel.robot.events import RobotObserver
from jointlang_kernel.robot.robot import Robot


class PoseProbe(RobotObserver):
    def __init__(self):
        self.poses = 0

    def pose_changed(self, robot):
        self.poses += 1


def test_set_joint_angle_refuses_to_put_a_link_into_the_table_and_the_arm_stays(session):
    session.execute("SetJointAngle(3, 24.2);")      # the wrist's capsule (0.8) just reaches z = 0: contact only
    probe = PoseProbe()
    session.robot.observers.append(probe)
    with pytest.raises(JointLangRuntimeError) as caught:
        session.execute("SetJointAngle(3, 24.5);")  # the hand at z = 0.5: the capsule 0.3 below the table
    assert caught.value.message == ("joint 3 (quill) cannot be set to 24.5 cm: link 4 (wrist) would hit the "
                                    "table at (45, 0, 0.5) cm")
    assert "the table is at z = 0 cm" in caught.value.hint
    assert session.robot.q[2] == 24.2 and probe.poses == 0     # as for a value outside the range: no move


def test_a_run_into_the_table_stops_like_a_limit_switch_and_recovery_follows_its_rule(session):
    session.execute("SetJointAngle(3, 20);")
    # down at 5 cm/s, reached in the first tick (50 cm/s^2): q3 = 20.25, 20.75, ... ; the capsule's
    # bottom 25 - q3 - 0.8 goes below 0 at q3 = 24.25, tick 9
    with pytest.raises(CollisionError) as caught:
        session.execute("PushJointPoly(3, [5], 2); StartTimer();")
    rec = session.robot.recording
    assert len(rec) == 10 and rec.pos[-1, 2] == pytest.approx(24.25) and rec.pos[-2, 2] == pytest.approx(23.75)
    assert caught.value.message == "link 4 (wrist) hit the table at t = 0.9 s; the run stopped"
    with pytest.raises(JointLangError, match=r"link 4 \(wrist\) is touching the table, so the timer cannot start"):
        session.execute("StartTimer();")
    session.execute("SetJointAngle(3, 24.4);")   # still in the contact it already has: allowed, as a limit trip allows
    session.execute("SetJointAngle(3, 10); PushJointPoly(3, [-5], 1); StartTimer();")
    assert session.robot.recording.end_reason == "done" and session.robot.trip is None


def test_set_joint_angle_refuses_to_swing_a_link_into_an_obstacle(session):
    # the obstacle's face x = 3; link 2 (radius 2) touches it once 45 cos(q1) < 5: q1 > 83.62 degrees
    session.execute("int ob = PlaceObstacle(0, 45, 6, 6, 40, 0);")
    session.execute("SetJointAngle(1, 83);")      # 45 cos 83 = 5.48: clear
    with pytest.raises(JointLangRuntimeError) as caught:
        session.execute("SetJointAngle(1, 84);")  # 45 cos 84 = 4.70: 0.3 into the capsule
    match = re.fullmatch(r"joint 1 \(shoulder\) cannot be set to 84 deg: link 2 \(elbow\) would hit obstacle 1 "
                         r"\(box, z 0 to 40\) at \((\S+), (\S+), 30\) cm", caught.value.message)
    assert match, caught.value.message
    # where: the axis point of link 2 (sampled every cm from r = 25) nearest the obstacle's corner (3, 42):
    # r = 42 at 1.41 cm (r = 41: 1.78, r = 43: 1.50, the end r = 45: 1.70)
    x, y = float(match[1]), float(match[2])
    assert x ** 2 + y ** 2 == pytest.approx(42 ** 2, abs=0.01) and y / x == pytest.approx(9.514, abs=1e-3)
    assert session.robot.q[0] == 83.0
    with pytest.raises(JointLangRuntimeError) as caught:
        session.robot.set_pose([90.0, 0.0, 0.0, 0.0])       # %pose and the sliders
    assert caught.value.message == ("the arm cannot be moved to that pose: link 2 (elbow) would hit obstacle 1 "
                                    "(box, z 0 to 40) at (0, 42, 30) cm")
    assert list(session.robot.q) == [83.0, 0.0, 0.0, 0.0]


def test_the_held_object_is_kept_out_of_obstacles_and_the_table(session):
    session.execute('int box = PlaceBox(45, 0, 4, 4, 4, 0, "red"); int ob = PlaceObstacle(0, 45, 6, 6, 8, 0);')
    session.execute("SetJointAngle(3, 21); Grip(1);")          # the hand on the box's top: its bottom at 0
    with pytest.raises(JointLangRuntimeError) as caught:
        session.execute("SetJointAngle(3, 22);")                # the box's bottom at -1
    assert caught.value.message == ("joint 3 (quill) cannot be set to 22 cm: the held object 1 (red box, z -1 to 3) would hit "
                                    "the table at (45, 0, -1) cm")
    session.execute("SetJointAngle(3, 15);")                    # the box from z = 6 to 10
    with pytest.raises(JointLangRuntimeError) as caught:
        session.execute("SetJointAngle(1, 90);")                # over the obstacle (0 to 8 high); the links clear it
    assert caught.value.message == ("joint 1 (shoulder) cannot be set to 90 deg: the held object 1 (red box, z 6 to 10) "
                                    "would hit obstacle 2 (box, z 0 to 8) at (0, 45, 6) cm")
    assert session.robot.workspace.things[0].position == pytest.approx((45.0, 0.0, 6.0))   # it stayed in the hand
    session.execute("SetJointAngle(3, 9); SetJointAngle(1, 90);")   # lifted to 12 to 16: over the top
    assert session.robot.workspace.things[0].position == pytest.approx((0.0, 45.0, 12.0), abs=1e-12)


def _drag(panel, joint, value):
    """The user dragging a slider in the browser: the sliders' message over their comm."""
    controls = panel.controls
    content = {"type": "drag", "joint": joint, "value": value, "epoch": controls.epoch}
    controls.comm.handle_msg({"content": {"data": {"method": "custom", "content": content}}, "buffers": []})


def test_a_slider_move_into_contact_is_refused_and_the_sliders_show_where_the_arm_is(session):
    from jointlang_kernel.viewer import view_panel

    session.execute("int ob = PlaceObstacle(0, 45, 6, 6, 40, 0);")
    panel = view_panel(session).panel
    _drag(panel, 0, 90.0)
    assert session.robot.q[0] == 0.0 and panel.sliders[0].value == 0.0
    assert "would hit obstacle 1 (box, z 0 to 40)" in panel.controls.status
    _drag(panel, 0, 60.0)
    assert session.robot.q[0] == 60.0 and panel.controls.status == ""


def _arm(text):
    return parse_arm('name = "t"\nlength_unit = "cm"\n' + text, "t.toml")


PLANAR_ON_A_TABLE = """link_radii = 1
[[joints]]
name = "shoulder"
theta = 0
d = 0
a = 35
alpha = 0
[[joints]]
name = "elbow"
theta = 0
d = 0
a = 35
alpha = 0
"""


def test_planar_arms_lie_in_their_plane_unless_their_file_sets_a_table():
    robot = Robot("two_link_planar")
    assert not robot.arm.stands_on_table
    robot.place("box", 0.0, -50.0, (4.0, 4.0, 4.0), 0.0, (220, 40, 40), True)
    robot.set_joint(1, 30.0)
    robot.push(1, [10.0], 1.0)
    robot.start()
    robot.finish()
    assert robot.recording.end_reason == "done"
    # the same arm on a table at z = 0 with links of radius 1: link 1 lies on its stand, link 2 in the table
    robot = Robot(_arm("table_z = 0\n" + PLANAR_ON_A_TABLE))
    assert robot.arm.stands_on_table
    with pytest.raises(JointLangError, match=r"link 2 \(elbow\) is touching the table, so the timer cannot start"):
        robot.start()
    robot = Robot(_arm("table_z = -1\n" + PLANAR_ON_A_TABLE))     # the table under the links: free to move
    robot.set_joint(2, 90.0)
    robot.push(1, [10.0], 1.0)
    robot.start()
    robot.finish()
    assert robot.recording.end_reason == "done"


def test_a_prismatic_first_joint_moves_its_link_into_the_table_but_not_its_column():
    # joint 1 lifts a 10 cm arm (radius 1) up a column that stands on the table at z = 0
    robot = Robot(_arm('table_z = 0\nlink_radii = 1\n[[joints]]\nname = "lift"\ntype = "prismatic"\n'
                       "theta = 0\nd = 0\na = 10\nalpha = 0\nrange = [0, 20]\nhome = 10\n"))
    robot.set_joint(1, 1.0)                                       # the arm's underside on the table
    with pytest.raises(JointLangRuntimeError) as caught:
        robot.set_joint(1, 0.5)
    assert caught.value.message == ("joint 1 (lift) cannot be set to 0.5 cm: link 1 (lift) would hit the table "
                                    "at (0, 0, 0.5) cm")
    assert robot.q[0] == 1.0


def test_pose_magic_refusing_a_collision_is_a_cell_error_and_the_arm_stays(kernel):
    from kernel_harness import execute

    assert execute(kernel, "%arm scara_gripper\nint ob = PlaceObstacle(0, 45, 6, 6, 40, 0);").reply["status"] == "ok"
    result = execute(kernel, "%pose 90 0 0 0")
    assert result.reply["status"] == "error"
    assert "the arm cannot be moved to that pose: link 2 (elbow) would hit obstacle 1 (box, z 0 to 40)" in result.error_text
    assert "Traceback" not in result.error_text
    result = execute(kernel, 'printf("%g\\n", GetJointAngle(1));')
    assert result.stdout == "0\n"


def test_the_view_keeps_the_collision_message_until_the_arm_is_clear(session):
    from jointlang_kernel.viewer import HeadlessView

    view = HeadlessView(session.robot)
    session.robot.observers.append(view)
    session.execute("int ob = PlaceObstacle(0, 45, 6, 6, 40, 0);")
    with pytest.raises(CollisionError):
        session.execute("PushJointPoly(1, [45], 4); StartTimer();")
    assert "link 2 (elbow) hit obstacle 1 (box, z 0 to 40)" in view.overlay_text
    session.execute("SetJointAngle(4, 30);")     # the wrist turns: link 2 still touches the obstacle
    assert "hit obstacle 1 (box, z 0 to 40)" in view.overlay_text
    session.execute("SetJointAngle(1, 60);")     # clear
    assert view.overlay_text == ""


@pytest.mark.parametrize("name", available_arms())
def test_every_shipped_arm_moves_freely_at_home_and_only_scara_gripper_stands_on_a_table(name):
    robot = Robot(name)
    assert robot.arm.stands_on_table == (name == "scara_gripper")
    assert robot.collision_now() is None
    robot.set_pose(robot.arm.home())
    robot.push(1, [5.0], 1.0)
    robot.start()
    robot.finish()
    assert robot.recording.end_reason == "done"


def test_an_arm_saved_as_toml_keeps_its_table():
    from jointlang_kernel.robot.models import arm_to_toml, load_arm

    arm = load_arm("scara_gripper")
    text = arm_to_toml(arm)
    assert "table_z = 0" in text
    again = parse_arm(text, "again.toml")
    assert again.stands_on_table and again.table_z == 0.0
    assert "table_z" not in arm_to_toml(load_arm("two_link_planar"))
