"""The stored picture of a view (SVG): the arm drawn link by link as the 3D view builds it, framed on
its reach and its table, with the sheet, the ink, the held object and ``Plot()``'s colours and legend.

The SVG is read back with the standard library's XML parser, its pixels mapped back to arm units
through each view's frame and axes box.  Expected numbers are worked out by hand from the arm files
(SCARA: a1 = 325, a2 = 275, d1 = 387, d4 = 20 mm, link 2 turning z over; pen arm: a1 = a2 = 35 cm,
the sheet 60 x 30 cm at z = -10)."""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.path import Path as PolygonPath

from jointlang_kernel.robot.plots import trace_figure
from jointlang_kernel.robot.robot import Robot
from jointlang_kernel.session import Session
from jointlang_kernel.viewer.picture import MARGIN, picture_svg

from lab_harness import REPO
from viewer_helpers import move

SVG = "{http://www.w3.org/2000/svg}"
EVIL = "<img src=x onerror=window.__pwned=1>"


class View:
    """One view of a picture read back: its frame (arm units), its axes box (pixels), its elements."""

    def __init__(self, node) -> None:
        self.node = node
        x0, x1, y0, y1 = (float(v) for v in node.get("data-frame").split())
        self.xlim, self.ylim = (x0, x1), (y0, y1)
        box = node.find(f"{SVG}rect[@class='axes']")
        self.left, self.top = float(box.get("x")), float(box.get("y"))
        self.width, self.height = float(box.get("width")), float(box.get("height"))
        self.title = node.find(f"{SVG}text[@class='view-title']").text
        # what two decimals of a pixel (in the points and in the box) can be off by, in arm units
        self.atol = 0.02 * (x1 - x0) / self.width

    def elements(self, cls: str) -> list:
        """The elements drawn as ``cls`` in the order drawn, those of the legend left out."""
        legend = self.node.find(f"{SVG}g[@class='legend']")
        skip = set(legend.iter()) if legend is not None else set()
        return [e for e in self.node.iter() if cls in (e.get("class") or "").split() and e not in skip]

    def arm_units(self, px) -> np.ndarray:
        px = np.asarray(px, dtype=float).reshape(-1, 2)
        return np.column_stack([
            self.xlim[0] + (px[:, 0] - self.left) / self.width * (self.xlim[1] - self.xlim[0]),
            self.ylim[1] - (px[:, 1] - self.top) / self.height * (self.ylim[1] - self.ylim[0])])

    def points(self, element) -> np.ndarray:
        """A polyline's or polygon's points, or a circle's centre, in arm units."""
        if element.tag == f"{SVG}circle":
            return self.arm_units([float(element.get("cx")), float(element.get("cy"))])
        return self.arm_units([[float(v) for v in pair.split(",")] for pair in element.get("points").split()])

    def circles(self, cls: str) -> list:
        """The circles of ``cls``: those of a group of that class, or circles of that class."""
        found = []
        for e in self.elements(cls):
            found += [e] if e.tag == f"{SVG}circle" else list(e.iter(f"{SVG}circle"))
        return found

    def legend(self) -> list[str]:
        legend = self.node.find(f"{SVG}g[@class='legend']")
        return [t.text for t in legend.iter(f"{SVG}text")] if legend is not None else []


def _read(svg: str) -> tuple[ET.Element, list[View]]:
    root = ET.fromstring(svg)
    return root, [View(g) for g in root.iter(f"{SVG}g") if g.get("class") == "view"]


def _views(arm, q, recording, things=(), held=0) -> list[View]:
    return _read(picture_svg(arm, q, recording, things, held))[1]


def test_the_scara_column_is_drawn_upright_then_its_arms_level_then_the_quill_down():
    robot = Robot("scara")
    q = np.array([30.0, 45.0, 50.0, 0.0])
    robot.set_pose(q)
    above, side = _views(robot.arm, robot.q, None)
    assert (above.title, side.title) == ("from above (x, y)", "from the side (x, z)")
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
    (links,) = above.elements("links")
    assert above.atol < 0.15                     # mm: two decimals of a pixel at this scale
    np.testing.assert_allclose(above.points(links), expected[:, [0, 1]], atol=above.atol)
    (links,) = side.elements("links")
    np.testing.assert_allclose(side.points(links), expected[:, [0, 2]], atol=side.atol)
    # a joint at the base and at each frame's origin up to the quill's top; the hand's ring at its end
    joints = np.vstack([above.points(c) for c in above.circles("joints")])
    np.testing.assert_allclose(joints, [[0, 0], elbow, wrist, wrist], atol=above.atol)
    (hand,) = side.elements("hand")
    np.testing.assert_allclose(side.points(hand), [[*wrist[:1], 387 - 70]], atol=side.atol)


def test_the_scara_picture_is_framed_on_its_reach_not_a_fixed_square():
    arm = Robot("scara").arm
    above, side = _views(arm, arm.home(), None)
    reach = 325 + 275                   # stretched out, any shoulder angle
    pad = MARGIN * 2 * reach
    assert above.xlim == pytest.approx((-reach - pad, reach + pad))
    assert above.ylim == pytest.approx((-reach - pad, reach + pad))
    assert side.xlim == pytest.approx((-reach - pad, reach + pad))
    assert side.ylim == pytest.approx((0 - pad, 387 + pad))   # the base up to the column's top
    # equal scales: the axes box has the frame's proportions
    assert above.width / above.height == pytest.approx(1, abs=1e-3)
    assert side.width / side.height == pytest.approx((2 * reach + 2 * pad) / (387 + 2 * pad), rel=1e-3)


def test_a_small_arm_fills_its_picture_seen_only_from_above():
    arm = Robot("two_link_planar").arm
    (above,) = _views(arm, arm.home(), None)
    assert above.xlim == pytest.approx((-70 * (1 + 2 * MARGIN), 70 * (1 + 2 * MARGIN)))
    assert above.width > 200


def test_a_thing_beyond_the_reach_widens_the_frame_to_hold_it():
    s = Session("scara_gripper", warn=lambda text: None)
    arm = s.robot.arm
    s.execute('int b = PlaceBox(90, 0, 10, 10, 4, 0, "red");')
    things = s.robot.workspace.things
    above = _views(arm, s.robot.q, None, things)[0]
    reach = sum(abs(j.a) for j in arm.joints)
    assert reach < 95
    lo, hi = above.xlim
    assert hi == pytest.approx(95 + MARGIN * (95 + reach))
    (box,) = above.elements("thing1")
    np.testing.assert_allclose(above.points(box), [[85, -5], [95, -5], [95, 5], [85, 5]], atol=above.atol)
    assert box.get("fill") == "#dc2828"          # red, (220, 40, 40) as robot/workspace.py declares it


def _pen_robot(ink: bool) -> Robot:
    robot = Robot("pen_arm")
    robot.set_pose([60.0, 90.0, 10.0 if ink else 0.0])   # the pen at (-12.8, 47.8), over the sheet
    robot.set_trace(True)
    move(robot, [75.0, 90.0, 10.0 if ink else 0.0], 2.0)
    return robot


def test_the_pen_arm_picture_shows_the_sheet_and_black_ink_as_plot_does():
    robot = _pen_robot(ink=True)
    assert robot.recording.ink.sum() > 5
    above, side = _views(robot.arm, robot.q, robot.recording)
    (sheet,) = above.elements("paper")
    np.testing.assert_allclose(above.points(sheet), [[-30, 20], [30, 20], [30, 50], [-30, 50]], atol=above.atol)
    plot = trace_figure(robot.recording).axes[0]
    plot_paper = [p for p in plot.patches if p.get_label() == "paper"][0]
    assert to_rgba(sheet.get("fill")) == plot_paper.get_facecolor()
    ink = above.elements("ink")
    plot_ink = [ln for ln in plot.lines if ln.get_label() == "ink"][0]
    assert ink and to_rgba(ink[0].get("stroke")) == to_rgba(plot_ink.get_color()) == to_rgba("black")
    inked = robot.recording.hand[robot.recording.ink]
    np.testing.assert_allclose(np.vstack([above.points(a) for a in ink]), inked[:, :2], atol=above.atol)
    assert above.legend() == ["paper", "pen path", "ink"]
    assert [t.get_text() for t in plot.get_legend().get_texts()] == ["paper", "pen path", "ink"]
    assert side.legend() == []          # one legend, in the first view
    assert above.xlim == pytest.approx((-70 - 140 * MARGIN, 70 + 140 * MARGIN))
    assert side.ylim == pytest.approx((-10 - 140 * MARGIN, 0 + 140 * MARGIN))
    # from the side the sheet is its edge at z = -10, the pen's end on it
    (edge,) = side.elements("paper")
    np.testing.assert_allclose(side.points(edge), [[-30, -10], [30, -10]], atol=side.atol)


def test_a_pen_drawing_with_no_inked_tick_shows_no_letter_in_either_picture():
    robot = _pen_robot(ink=False)
    assert robot.recording.traced.any() and not robot.recording.ink.any()
    above = _views(robot.arm, robot.q, robot.recording)[0]
    assert not above.elements("ink") and not above.elements("trace")
    assert above.legend() == ["paper", "pen path"]
    plot = trace_figure(robot.recording).axes[0]
    assert not any(to_rgba(ln.get_color()) in (to_rgba("tab:blue"), to_rgba("black")) for ln in plot.lines)
    assert "0 inked ticks" in plot.get_title()


def test_a_pen_lifted_at_once_leaves_one_inked_tick_drawn_as_a_dot():
    robot = Robot("pen_arm")
    robot.set_trace(True)
    robot.set_pose([60.0, 90.0, 10.0])          # on the sheet (z = -10) at (-12.8, 47.8)
    robot.push(3, [-8.0], 1.0)                  # lifted: 0.25 cm up after one tick, the tolerance 0.05
    robot.push(1, [10.0], 1.0)
    robot.start()
    robot.finish()
    assert robot.recording.ink.tolist() == [True] + [False] * (len(robot.recording) - 1)
    above = _views(robot.arm, robot.q, robot.recording)[0]
    (dot,) = above.elements("ink")
    assert dot.tag == f"{SVG}circle" and dot.get("fill") == "#000000"
    c, s = np.cos(np.radians(60)), np.sin(np.radians(60))
    c12, s12 = np.cos(np.radians(150)), np.sin(np.radians(150))
    np.testing.assert_allclose(above.points(dot), [[35 * (c + c12), 35 * (s + s12)]], atol=above.atol)
    assert above.legend() == ["paper", "pen path", "ink"]


@pytest.mark.parametrize("traced", [False, True])
def test_the_trace_entry_is_in_both_legends_only_when_there_is_a_trace(traced):
    robot = Robot("two_link_planar")
    robot.set_trace(traced)
    move(robot, [60.0, 30.0], 2.0)
    (above,) = _views(robot.arm, robot.q, robot.recording)
    plot = trace_figure(robot.recording).axes[0]
    plot_labels = [t.get_text() for t in plot.get_legend().get_texts()]
    assert any("trace" in label for label in above.legend()) is traced
    assert any("trace" in label for label in plot_labels) is traced
    assert above.legend()[0] == "hand path"
    (path,) = above.elements("path")
    np.testing.assert_allclose(above.points(path), robot.recording.hand[:, :2], atol=above.atol)
    if traced:
        dots = above.circles("trace")
        plot_dots = [ln for ln in plot.lines if "trace" in ln.get_label()][0]
        assert {to_rgba(d.get("fill")) for d in dots} == {to_rgba(plot_dots.get_color())}
        assert above.legend()[1] == plot_dots.get_label()
        np.testing.assert_allclose(np.vstack([above.points(d) for d in dots]),
                                   robot.recording.hand[robot.recording.traced][:, :2], atol=above.atol)
    else:
        assert not above.elements("trace")


def test_without_a_run_the_legend_is_left_out_and_the_hand_is_at_the_stretched_arm():
    robot = Robot("two_link_planar")
    robot.set_pose([90.0, 0.0])
    root, (above,) = _read(picture_svg(robot.arm, robot.q, None))
    assert above.legend() == [] and not above.elements("path")
    (hand,) = above.elements("hand")
    np.testing.assert_allclose(above.points(hand), [[0, 70]], atol=above.atol)   # a1 + a2 = 35 + 35 straight up
    (title,) = [t for t in root.iter(f"{SVG}text") if t.get("class") == "title"]
    assert title.text == "two_link_planar (cm)"


def test_the_held_block_is_drawn_over_the_hand_marker_which_stays_a_ring():
    s = Session("scara_gripper", warn=lambda text: None)
    s.execute('int b = PlaceBox(45, 0, 16, 16, 4, 30, "yellow"); SetJointAngle(3, 21); Grip(1);'
              "PushJointPoly(1, [0; 67.5; -33.75], 2); StartTimer();")
    ws = s.robot.workspace
    assert ws.held == 1
    for view in _views(s.robot.arm, s.robot.q, s.robot.recording, ws.things, ws.held):
        order = list(view.node.iter())
        (hand,) = view.elements("hand")
        (block,) = view.elements("thing1")
        assert order.index(block) > order.index(hand)          # drawn after: over it
        assert hand.get("fill") == "none" and hand.get("stroke")   # a ring
        assert block.get("fill") == "#e6c828"
        centre = view.points(hand)[0]
        if view.title.startswith("from above"):
            assert PolygonPath(view.points(block)).contains_point(centre)


# -- bytes and text -------------------------------------------------------------------------------
def _ran_scara_picture() -> str:
    s = Session("scara_gripper", warn=lambda text: None)
    s.execute('int b = PlaceBox(45, 0, 16, 16, 4, 30, "yellow"); int c = PlaceCylinder(-20, 30, 5, 6, "blue");'
              "Trace(1); PushJointPoly(1, [0; 67.5; -33.75], 2); StartTimer();")
    ws = s.robot.workspace
    return picture_svg(s.robot.arm, s.robot.q, s.robot.recording, ws.things, ws.held)


def test_the_same_arm_pose_run_and_things_give_the_same_bytes_in_another_process():
    here = _ran_scara_picture()
    assert here == _ran_scara_picture()
    code = ("import sys; sys.path.insert(0, 'tests/viewer'); from test_viewer_pictures import _ran_scara_picture;"
            " sys.stdout.write(_ran_scara_picture())")
    env = {**os.environ, "PYTHONPATH": str(REPO), "PYTHONHASHSEED": "12345"}
    there = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True,
                           check=True).stdout
    assert there == here
    robot = Robot("two_link_planar")
    home = picture_svg(robot.arm, robot.q, None)
    robot.set_pose([10.0, 20.0])
    assert picture_svg(robot.arm, robot.q, None) != home


def test_every_number_is_finite_with_at_most_two_decimals():
    import re

    svg = _ran_scara_picture()
    numbers = re.findall(r' (?:points|x|y|x1|y1|x2|y2|cx|cy|r|width|height|stroke-width|font-size)="([^"]*)"', svg)
    values = [v for n in numbers for v in re.split(r"[ ,]", n)]
    assert values and [v for v in values if not re.fullmatch(r"-?\d+(\.\d{1,2})?", v)] == []
    assert "nan" not in svg.lower() and "inf" not in svg.lower()


def test_an_arm_named_as_markup_is_text_in_the_picture(tmp_path):
    text = (REPO / "arms" / "two_link_planar.toml").read_text(encoding="utf-8")
    path = tmp_path / "evil.toml"
    path.write_text(text.replace('name = "two_link_planar"', f'name = "{EVIL} & \'x\'"', 1), encoding="utf-8")
    robot = Robot(str(path))
    robot.set_trace(True)
    move(robot, [30.0, 30.0], 1.0)
    svg = picture_svg(robot.arm, robot.q, robot.recording)
    assert "<img" not in svg and "onerror=window" in svg
    root, _ = _read(svg)                                         # still well-formed XML
    assert not [e for e in root.iter() if e.tag.endswith("img")]
    (title,) = [t for t in root.iter(f"{SVG}text") if t.get("class") == "title"]
    assert title.text == f"{EVIL} & 'x' (cm)"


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


# -- what a view costs ----------------------------------------------------------------------------
A_VIEW_AND_A_RUN = """
import contextlib, io, json, sys
from jointlang_kernel import viewer
from jointlang_kernel.session import Session

session = Session("pen_arm", warn=lambda text: None)
panel = viewer.view_panel(session)
shown = io.StringIO()
with contextlib.redirect_stdout(shown):
    panel._ipython_display_()          # the panel and its stored view, as %view displays them
    session.execute("SetJointAngle(1, 60); SetJointAngle(2, 90); SetJointAngle(3, 10); Trace(1);"
                    "PushJointPoly(1, [0; 6*15/4; -6*15/8], 2); StartTimer();")
json.dump({"plotting": sorted(m for m in sys.modules if m.split(".")[0] == "matplotlib"),
           "inked": int(session.robot.recording.ink.sum()),
           "stored": shown.getvalue().count("jointlang-stored-view"),
           "redrawn": shown.getvalue().count("end of the last run")}, sys.stdout)
"""


def test_a_view_and_a_run_draw_their_stored_pictures_without_importing_matplotlib():
    """In a fresh process (other tests' imports cannot leak in): the %view panel with its stored view,
    then a run whose end redraws it, the pen inking the sheet on the way."""
    import json

    env = {**os.environ, "PYTHONPATH": str(REPO)}
    out = subprocess.run([sys.executable, "-c", A_VIEW_AND_A_RUN], cwd=REPO, env=env, capture_output=True,
                         text=True, check=True).stdout
    seen = json.loads(out[out.rindex("{"):])
    assert seen["inked"] > 5 and seen["stored"] >= 2 and seen["redrawn"] >= 1, seen
    assert seen["plotting"] == []
