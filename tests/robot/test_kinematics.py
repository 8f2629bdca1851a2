"""Forward kinematics against closed forms (planar arms, SCARA) and published poses."""

import numpy as np
import pytest

from jointlang_kernel.robot.models import load_arm

ANGLES = [(0, 0), (30, 45), (90, -90), (-120, 170), (0, 180)]


@pytest.mark.parametrize("q1, q2", ANGLES)
def test_two_link_hand_matches_the_closed_form(q1, q2):
    arm = load_arm("two_link_planar")
    r1, r12 = np.radians(q1), np.radians(q1 + q2)
    expected = [35 * np.cos(r1) + 35 * np.cos(r12), 35 * np.sin(r1) + 35 * np.sin(r12), 0.0]
    np.testing.assert_allclose(arm.hand([q1, q2]), expected, atol=1e-12)


def test_folded_two_link_arm_puts_the_hand_at_the_origin():
    np.testing.assert_allclose(load_arm("two_link_planar").hand([0, 180]), [0, 0, 0], atol=1e-12)


def test_three_link_hand_matches_the_closed_form():
    arm = load_arm("three_link_planar")
    q = np.array([20.0, -35.0, 60.0])
    c = np.cumsum(np.radians(q))
    a = np.array([35.0, 35.0, 20.0])
    np.testing.assert_allclose(arm.hand(q), [a @ np.cos(c), a @ np.sin(c), 0.0], atol=1e-12)


def test_scara_hand_matches_the_closed_form():
    arm = load_arm("scara")
    q1, q2, d3, q4 = 30.0, -60.0, 50.0, 15.0
    r1, r12 = np.radians(q1), np.radians(q1 + q2)
    expected = [325 * np.cos(r1) + 275 * np.cos(r12), 325 * np.sin(r1) + 275 * np.sin(r12), 387 - 50 - 20]
    np.testing.assert_allclose(arm.hand([q1, q2, d3, q4]), expected, atol=1e-9)


def test_puma560_published_poses():
    """Corke, Robotics Toolbox: fkine(qz) and fkine(qn) of mdl_puma560."""
    arm = load_arm("puma560")
    np.testing.assert_allclose(arm.hand(np.zeros(6)), [0.4521, -0.15005, 0.4318], atol=1e-9)
    tn = arm.frames([0, 45, 180, 0, 45, 0])[-1]
    np.testing.assert_allclose(tn[:3, 3], [0.5963, -0.1501, -0.0144], atol=1e-4)
    np.testing.assert_allclose(tn[:3, :3], [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], atol=1e-12)


def test_ur5_zero_pose():
    np.testing.assert_allclose(load_arm("ur5").hand(np.zeros(6)), [-0.81725, -0.19145, -0.005491], atol=1e-9)


def test_stanford_boom_extends_along_the_vertical_at_zero():
    arm = load_arm("stanford")
    np.testing.assert_allclose(arm.hand([0, 0, 0.5, 0, 0, 0]), [0, 0.154, 0.412 + 0.5 + 0.263], atol=1e-12)


def test_frames_start_with_the_base_and_are_rigid():
    arm = load_arm("puma560")
    frames = arm.frames([10, -20, 30, 40, -50, 60])
    assert frames.shape == (7, 4, 4)
    np.testing.assert_array_equal(frames[0], np.eye(4))
    for f in frames:
        np.testing.assert_allclose(f[:3, :3] @ f[:3, :3].T, np.eye(3), atol=1e-12)


def test_joint_transform_is_rz_tz_tx_rx():
    j = load_arm("puma560").joints[2]
    q = 25.0
    th, al = np.radians(j.theta + q), np.radians(j.alpha)
    rz = np.array([[np.cos(th), -np.sin(th), 0, 0], [np.sin(th), np.cos(th), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    tz = np.eye(4); tz[2, 3] = j.d
    tx = np.eye(4); tx[0, 3] = j.a
    rx = np.array([[1, 0, 0, 0], [0, np.cos(al), -np.sin(al), 0], [0, np.sin(al), np.cos(al), 0], [0, 0, 0, 1]])
    np.testing.assert_allclose(j.transform(q), rz @ tz @ tx @ rx, atol=1e-12)


def test_batched_hands_equal_one_at_a_time():
    arm = load_arm("stanford")
    rng = np.random.default_rng(1)
    qs = rng.uniform(-90, 90, size=(20, 6))
    qs[:, 2] = rng.uniform(0, 1, 20)
    np.testing.assert_allclose(arm.hands(qs), np.array([arm.hand(q) for q in qs]), atol=1e-15)


def test_pen_touches_the_paper_only_at_its_height_and_over_the_sheet():
    arm = load_arm("pen_arm")
    paper = arm.paper
    inside = arm.hand([45, 90, 10.0])       # (0, 49.5, -10): on the sheet
    over_sheet = arm.hand([60, 60, 10.0])   # (0, 60.6, -10): beyond the far edge (y = 50)
    assert paper.contact(inside[None, :]).tolist() == [True]
    assert paper.contact(arm.hand([45, 90, 9.0])[None, :]).tolist() == [False]  # lifted 1 cm
    assert paper.contact(over_sheet[None, :]).tolist() == [False]               # beyond the far edge
