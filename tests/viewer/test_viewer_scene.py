"""The scene a view sends for an arm: object paths, and transforms equal to the kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from jointlang_kernel.robot.models import available_arms, load_arm
from jointlang_kernel.viewer import HeadlessView
from jointlang_kernel.viewer.scene import ROOT, ArmScene, frame_path

from jointlang_kernel.robot.robot import Robot


def _matrix(command) -> np.ndarray:
    """meshcat sends column-major 4x4 matrices."""
    return np.asarray(command["matrix"], dtype=float).reshape(4, 4).T


def _objects(commands) -> set[str]:
    return {c["path"] for c in commands if c["type"] == "set_object"}


def test_two_link_scene_has_base_links_joints_and_hand(robot):
    view = HeadlessView(robot)
    paths = _objects(view.commands)
    assert f"{ROOT}/frame0/base" in paths
    assert {f"{ROOT}/frame0/joint1", f"{ROOT}/frame1/joint2"} <= paths
    assert {f"{ROOT}/frame1/link1/a", f"{ROOT}/frame2/link2/a"} <= paths
    assert f"{ROOT}/frame2/hand" in paths
    assert not any("paper" in p for p in paths)


def test_pose_transforms_equal_the_forward_kinematics(robot):
    view = HeadlessView(robot)
    q = np.array([30.0, -45.0])
    before = len(view.messages)
    view.show_pose(q)
    assert len(view.messages) == before + 1
    sent = view.commands[-robot.arm.n:]
    frames = robot.arm.frames(q)
    assert [c["path"] for c in sent] == [frame_path(i) for i in range(1, robot.arm.n + 1)]
    for i, command in enumerate(sent, start=1):
        assert command["type"] == "set_transform"
        np.testing.assert_allclose(_matrix(command), frames[i], atol=1e-4)
    # the hand marker sits at the last frame's origin, i.e. at arm.hand(q)
    np.testing.assert_allclose(_matrix(sent[-1])[:3, 3], robot.arm.hand(q), atol=1e-4)


def test_pose_update_sends_transforms_only(robot):
    view = HeadlessView(robot)
    first = len(view.commands)
    robot.observers.append(view)
    robot.set_pose([10.0, 20.0])
    robot.set_pose([-90.0, 5.0])
    kinds = {c["type"] for c in view.commands[first:]}
    assert kinds == {"set_transform"}


def test_link_solids_join_consecutive_frames():
    """The far end of each link solid, placed through its frame, lands on the previous frame's origin."""
    arm = load_arm("puma560")
    scene = ArmScene(arm)
    q = np.linspace(-40, 40, arm.n)
    frames = arm.frames(q)
    by_path = {c.path: c for c in scene.commands() if type(c).__name__ == "PackedTransform"}
    for i, joint in enumerate(arm.joints, start=1):
        ends = []
        for part in ("d", "a"):
            node = by_path.get(f"{ROOT}/frame{i}/link{i}/{part}")
            if node is None:
                continue
            length = abs(joint.d) if part == "d" else abs(joint.a)
            local = node.matrix @ np.array([[0, 0, -length / 2, 1], [0, 0, length / 2, 1]]).T
            ends.append((frames[i] @ local)[:3].T)
        if not ends:
            continue
        points = np.vstack(ends)
        near_prev = np.min(np.linalg.norm(points - frames[i - 1][:3, 3], axis=1))
        near_this = np.min(np.linalg.norm(points - frames[i][:3, 3], axis=1))
        assert near_prev < 1e-9 and near_this < 1e-9


def test_prismatic_joint_is_a_sliding_box_whose_end_follows_the_slide():
    robot = Robot("stanford")
    view = HeadlessView(robot)
    objects = {c["path"]: c for c in view.commands if c["type"] == "set_object"}
    sleeve = objects[f"{ROOT}/frame2/joint3"]["object"]["geometries"][0]
    ram = objects[f"{ROOT}/frame3/ram3"]["object"]["geometries"][0]
    assert sleeve["type"] == ram["type"] == "BoxGeometry"
    ram_pose = _matrix(next(c for c in view.commands if c["path"] == f"{ROOT}/frame3/ram3" and c["type"] == "set_transform"))
    joint = robot.arm.joints[2]
    for boom in (0.1, 0.45, 0.9):
        q = robot.arm.home()
        q[2] = boom
        frames = robot.arm.frames(q)
        # the slider point: frame 2, turned by theta, pushed out by d + q along its z axis
        slide = frames[2] @ np.array([0.0, 0.0, joint.d + boom, 1.0])
        ends = frames[3] @ ram_pose @ np.array([[0, 0, -ram["depth"] / 2, 1], [0, 0, ram["depth"] / 2, 1]]).T
        assert np.min(np.linalg.norm(ends[:3].T - slide[:3], axis=1)) < 1e-9


def test_pen_arm_scene_has_the_paper_sheet_on_its_plane():
    robot = Robot("pen_arm")
    view = HeadlessView(robot)
    paper = robot.arm.paper
    sheet = [c for c in view.commands if c["path"] == f"{ROOT}/frame0/paper"]
    box = next(c for c in sheet if c["type"] == "set_object")["object"]["geometries"][0]
    assert (box["width"], box["height"]) == paper.extent
    placed = _matrix(next(c for c in sheet if c["type"] == "set_transform"))
    centre = paper.origin + 0.5 * paper.extent[0] * paper.u + 0.5 * paper.extent[1] * paper.v
    top = placed[:3, 3] + 0.5 * box["depth"] * placed[:3, 2]
    np.testing.assert_allclose(top, centre, atol=1e-4)
    np.testing.assert_allclose(placed[:3, 2], paper.normal, atol=1e-6)


def test_frame_axes_are_optional_and_toggle_by_visibility(robot):
    view = HeadlessView(robot)
    visible = [c for c in view.commands if c["type"] == "set_property" and c["path"].endswith("/axes")]
    assert len(visible) == robot.arm.n + 1 and not any(c["value"] for c in visible)
    view.set_axes(True)
    toggled = view.commands[-(robot.arm.n + 1):]
    assert all(c["property"] == "visible" and c["value"] is True for c in toggled)


def test_scene_scales_the_arm_into_the_viewer_and_sets_a_near_camera(robot):
    view = HeadlessView(robot)
    root = next(c for c in view.commands if c["path"] == ROOT and c["type"] == "set_transform")
    scale = _matrix(root)[0, 0]
    assert scale == pytest.approx(1.0 / 70.0, rel=1e-6)  # the reach of two 35 cm links
    camera = next(c for c in view.commands if c["path"] == "/Cameras/default/rotated/<object>")
    assert 0.5 < np.linalg.norm(camera["value"]) < 3.0


@pytest.mark.parametrize("name", available_arms())
def test_every_shipped_arm_builds_a_scene_with_identical_bytes_each_time(name):
    first = HeadlessView(Robot(name)).messages
    second = HeadlessView(Robot(name)).messages
    assert first == second and len(first) == 1
