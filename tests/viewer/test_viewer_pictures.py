"""The stored picture of a view: the arm drawn link by link as the 3D view builds it, framed on its
reach and its table, with the sheet, the ink, the held object and ``Plot()``'s colours and legend.

Expected numbers are worked out by hand from the arm files (SCARA: a1 = 325, a2 = 275, d1 = 387,
d4 = 20 mm, link 2 turning z over; pen arm: a1 = a2 = 35 cm, the sheet 60 x 30 cm at z = -10)."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgba

from jointlang_kernel.robot.plots import trace_figure
from jointlang_kernel.robot.robot import Robot
from jointlang_kernel.session import Session
from jointlang_kernel.viewer.publish import MARGIN, picture_figure

from viewer_helpers import move


def _artist(ax, gid):
    found = [a for a in [*ax.lines, *ax.collections, *ax.patches] if a.get_gid() == gid]
    return found


def _line(ax, gid):
    (line,) = [a for a in ax.lines if a.get_gid() == gid]
    return np.asarray(line.get_xydata())


def _labels(ax) -> list[str]:
    legend = ax.get_legend()
    return [t.get_text() for t in legend.get_texts()] if legend is not None else []


def test_the_scara_column_is_drawn_upright_then_its_arms_level_then_the_quill_down():
    robot = Robot("scara")
    q = np.array([30.0, 45.0, 50.0, 0.0])
    robot.set_pose(q)
    above, side = picture_figure(robot.arm, robot.q, None).axes
    c1, s1 = np.cos(np.radians(30)), np.sin(np.radians(30))
    c12, s12 = np.cos(np.radians(75)), np.sin(np.radians(75))
    elbow = np.array([325 * c1, 325 * s1])
    wrist = elbow + 275 * np.array([c12, s12])
    expected = np.array([
        [0, 0, 0],                      # base
        [0, 0, 387],                    # top of the column (d1 along z0)
        [*elbow, 387],                  # end of link 1 (a1)
        [*elbow, 387],                  # link 2 has no d
        [*wrist, 387],                  # end of link 2 (a2); its z points down from here on
        [*wrist, 387 - 50],             # the quill out by q3 = 50
        [*wrist, 387 - 50],
        [*wrist, 387 - 50 - 20],        # d4 of the wrist
        [*wrist, 387 - 50 - 20],
    ])
    np.testing.assert_allclose(_line(above, "links"), expected[:, [0, 1]], atol=1e-9)
    np.testing.assert_allclose(_line(side, "links"), expected[:, [0, 2]], atol=1e-9)


def test_the_scara_picture_is_framed_on_its_reach_not_a_fixed_square():
    arm = Robot("scara").arm
    above, side = picture_figure(arm, arm.home(), None).axes
    reach = 325 + 275                   # stretched out, any shoulder angle
    pad = MARGIN * 2 * reach
    assert above.get_xlim() == pytest.approx((-reach - pad, reach + pad))
    assert above.get_ylim() == pytest.approx((-reach - pad, reach + pad))
    assert side.get_xlim() == pytest.approx((-reach - pad, reach + pad))
    assert side.get_ylim() == pytest.approx((0 - pad, 387 + pad))   # the base up to the column's top


def test_a_small_arm_fills_its_picture():
    arm = Robot("two_link_planar").arm
    (above,) = picture_figure(arm, arm.home(), None).axes
    assert above.get_xlim() == pytest.approx((-70 * (1 + 2 * MARGIN), 70 * (1 + 2 * MARGIN)))


def test_a_thing_beyond_the_reach_widens_the_frame_to_hold_it():
    s = Session("scara_gripper", warn=lambda text: None)
    arm = s.robot.arm
    s.execute('int b = PlaceBox(90, 0, 10, 10, 4, 0, "red");')
    things = s.robot.workspace.things
    above = picture_figure(arm, s.robot.q, None, things).axes[0]
    reach = sum(abs(j.a) for j in arm.joints)
    assert reach < 95
    lo, hi = above.get_xlim()
    assert hi == pytest.approx(95 + MARGIN * (95 + reach))


def _pen_robot(ink: bool) -> Robot:
    robot = Robot("pen_arm")
    robot.set_pose([60.0, 90.0, 10.0 if ink else 0.0])   # the pen at (-12.8, 47.8), over the sheet
    robot.set_trace(True)
    move(robot, [75.0, 90.0, 10.0 if ink else 0.0], 2.0)
    return robot


def test_the_pen_arm_picture_shows_the_sheet_and_black_ink_as_plot_does():
    robot = _pen_robot(ink=True)
    assert robot.recording.ink.sum() > 5
    figure = picture_figure(robot.arm, robot.q, robot.recording)
    above = figure.axes[0]
    (sheet,) = _artist(above, "paper")
    np.testing.assert_allclose(sheet.get_xy()[:4], [[-30, 20], [30, 20], [30, 50], [-30, 50]])
    plot = trace_figure(robot.recording).axes[0]
    plot_paper = [p for p in plot.patches if p.get_label() == "paper"][0]
    assert sheet.get_facecolor() == plot_paper.get_facecolor()
    ink = _artist(above, "ink")
    plot_ink = [ln for ln in plot.lines if ln.get_label() == "ink"][0]
    assert ink and to_rgba(ink[0].get_color()) == to_rgba(plot_ink.get_color()) == to_rgba("black")
    inked = robot.recording.hand[robot.recording.ink]
    np.testing.assert_allclose(np.vstack([a.get_xydata() for a in ink]), inked[:, :2])
    assert _labels(above) == ["paper", "pen path", "ink"]
    assert [t.get_text() for t in plot.get_legend().get_texts()] == ["paper", "pen path", "ink"]
    lo, hi = above.get_xlim()
    assert (lo, hi) == pytest.approx((-70 - 140 * MARGIN, 70 + 140 * MARGIN))
    (_, side) = figure.axes
    assert side.get_ylim() == pytest.approx((-10 - 140 * MARGIN, 0 + 140 * MARGIN))


def test_a_pen_drawing_with_no_inked_tick_shows_no_letter_in_either_picture():
    robot = _pen_robot(ink=False)
    assert robot.recording.traced.any() and not robot.recording.ink.any()
    above = picture_figure(robot.arm, robot.q, robot.recording).axes[0]
    assert not _artist(above, "ink") and not _artist(above, "trace")
    plot = trace_figure(robot.recording).axes[0]
    assert not any(to_rgba(ln.get_color()) in (to_rgba("tab:blue"), to_rgba("black")) for ln in plot.lines)
    assert "0 inked ticks" in plot.get_title()


@pytest.mark.parametrize("traced", [False, True])
def test_the_trace_entry_is_in_both_legends_only_when_there_is_a_trace(traced):
    robot = Robot("two_link_planar")
    robot.set_trace(traced)
    move(robot, [60.0, 30.0], 2.0)
    above = picture_figure(robot.arm, robot.q, robot.recording).axes[0]
    plot = trace_figure(robot.recording).axes[0]
    plot_labels = [t.get_text() for t in plot.get_legend().get_texts()]
    assert any("trace" in label for label in _labels(above)) is traced
    assert any("trace" in label for label in plot_labels) is traced
    if traced:
        dots = _artist(above, "trace")[0]
        plot_dots = [ln for ln in plot.lines if "trace" in ln.get_label()][0]
        assert to_rgba(dots.get_color()) == to_rgba(plot_dots.get_color())
        assert dots.get_label() == plot_dots.get_label()
        np.testing.assert_allclose(dots.get_xydata(), robot.recording.hand[robot.recording.traced][:, :2])


def test_the_held_block_is_drawn_over_the_hand_marker_which_stays_a_ring():
    s = Session("scara_gripper", warn=lambda text: None)
    s.execute('int b = PlaceBox(45, 0, 16, 16, 4, 30, "yellow"); SetJointAngle(3, 21); Grip(1);'
              "PushJointPoly(1, [0; 67.5; -33.75], 2); StartTimer();")
    ws = s.robot.workspace
    assert ws.held == 1
    for ax in picture_figure(s.robot.arm, s.robot.q, s.robot.recording, ws.things, ws.held).axes:
        (hand,) = _artist(ax, "hand")
        (block,) = _artist(ax, "thing1")
        assert block.get_zorder() > hand.get_zorder()
        assert hand.get_facecolor().size == 0 or hand.get_facecolor()[0][3] == 0  # a ring: no fill
        x, y = hand.get_offsets()[0]
        assert block.get_path().contains_point((x, y), transform=None) or ax.get_title().startswith("from the side")


# -- the 3D view's hand and camera ---------------------------------------------------------------
def _scene(arm_name):
    from jointlang_kernel.viewer.scene import ArmScene, SetObject

    scene = ArmScene(Robot(arm_name).arm)
    built = scene.commands()
    objects = {c.path: c for c in built if isinstance(c, SetObject)}
    others = {c.path: c for c in built if not isinstance(c, SetObject)}
    return scene, {**others, **objects}


@pytest.mark.parametrize("arm_name", ["scara_gripper", "pen_arm"])
def test_the_hand_and_what_sits_at_it_are_see_through_so_the_held_block_and_the_ink_show(arm_name):
    from jointlang_kernel.viewer.scene import path_of

    scene, commands = _scene(arm_name)
    n = scene.arm.n
    at_hand = [path_of(f"frame{n}", "hand"), path_of(f"frame{n-1}", f"joint{n}")]
    if not scene.arm.joints[-1].revolute:
        at_hand.append(path_of(f"frame{n}", f"ram{n}"))
    for path in at_hand:
        material = commands[path].lower()["object"]["materials"][0]
        assert material["transparent"] and material["opacity"] < 0.5, path
    # the links away from the hand stay solid
    first = commands[path_of("frame1", "link1", "a")].lower()["object"]["materials"][0]
    assert first.get("opacity", 1.0) == 1.0


def _camera(commands):
    """(the arm point meshcat's orbit controls look at -- the world's origin -- in arm units, the eye
    relative to it in world units)."""
    from jointlang_kernel.viewer.scene import ROOT

    root = commands[ROOT].matrix
    looked_at = np.linalg.solve(root, [0.0, 0.0, 0.0, 1.0])[:3]
    assert np.allclose(commands["/Cameras/default"].matrix, np.eye(4))
    x, y_up, minus_y = commands["/Cameras/default/rotated/<object>"].value
    return looked_at, np.array([x, -minus_y, y_up])


def test_the_pen_arm_camera_looks_at_the_sheet_and_the_sheet_fills_the_view():
    scene, commands = _scene("pen_arm")
    target, eye = _camera(commands)
    np.testing.assert_allclose(target, [0.0, 25.0, -5.0], atol=1e-9)   # the sheet (y 20..50, z -10) and the base
    half = np.linalg.norm([60, 50, 10]) / 2 * scene.scale
    seen = np.degrees(np.arctan(half / np.linalg.norm(eye)))
    assert 30.0 < seen < 37.5          # inside meshcat's 75 degree view, and most of it
    assert eye[2] / np.linalg.norm(eye) > np.sin(np.radians(55))   # looked at steeply: the arm hides little


def test_the_scara_camera_frames_its_reach_not_the_whole_table():
    scene, commands = _scene("scara")
    target, eye = _camera(commands)
    np.testing.assert_allclose(target, [0.0, 0.0, 387 / 2], atol=1e-6)
    half = np.linalg.norm([1200, 1200, 387]) / 2 * scene.scale
    assert 30.0 < np.degrees(np.arctan(half / np.linalg.norm(eye))) < 37.5
