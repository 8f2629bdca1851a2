"""The 3D view draws the table, the things, the camera's field of view, and the held object moving."""

import numpy as np
import pytest

from jointlang_kernel.session import Session
from jointlang_kernel.viewer import HeadlessView
from jointlang_kernel.viewer.scene import path_of


def _transforms(view, path):
    """Every transform sent to ``path``, as 4x4 matrices, in order."""
    return [np.asarray(c["matrix"], dtype=float).reshape(4, 4).T for c in view.commands
            if c["type"] == "set_transform" and c["path"] == path]


@pytest.fixture
def viewed():
    s = Session("scara_gripper", warn=lambda text: None)
    view = HeadlessView(s.robot)
    s.robot.observers.append(view)
    return s, view


def test_the_view_draws_each_thing_where_it_stands(viewed):
    s, view = viewed
    s.execute('int b = PlaceBox(45, 0, 4, 6, 4, 30, "red"); int c = PlaceCylinder(-20, 20, 3, 5, "green");'
              "int o = PlaceObstacle(0, -30, 10, 5, 8, 0);")
    objects = {c["path"]: c for c in view.replayed() if c["type"] == "set_object"}
    for k in (1, 2, 3):
        assert path_of("workspace", f"thing{k}", "solid") in objects
    assert path_of("workspace", "table") in objects and path_of("workspace", "camera") in objects
    box = objects[path_of("workspace", "thing1", "solid")]["object"]
    assert box["geometries"][0]["width"] == 4 and box["geometries"][0]["height"] == 6
    assert box["materials"][0]["color"] == (220 << 16) | (40 << 8) | 40
    m = _transforms(view, path_of("workspace", "thing1"))[-1]
    assert m[:3, 3] == pytest.approx([45.0, 0.0, 2.0])        # the solid's centre: half its height up
    assert np.degrees(np.arctan2(m[1, 0], m[0, 0])) == pytest.approx(30.0, abs=1e-4)


def test_the_held_object_moves_with_the_hand_in_the_view(viewed):
    s, view = viewed
    s.execute('int b = PlaceBox(45, 0, 4, 4, 4, 0, "red"); SetJointAngle(3, 21); Grip(1); SetJointAngle(3, 11);')
    lifted = _transforms(view, path_of("workspace", "thing1"))[-1]
    assert lifted[:3, 3] == pytest.approx([45.0, 0.0, 12.0], abs=1e-5)
    s.execute("SetJointAngle(1, 90);")                      # a slider move carries it too
    assert _transforms(view, path_of("workspace", "thing1"))[-1][:3, 3] == pytest.approx([0.0, 45.0, 12.0], abs=1e-5)
    s.execute("PushJointPoly(1, [0; 67.5; -33.75], 2); StartTimer();")   # 45 degrees back in 2 s
    final = s.robot.workspace.things[0].position
    shown = _transforms(view, path_of("workspace", "thing1"))[-1]
    assert shown[:3, 3] == pytest.approx([final[0], final[1], final[2] + 2.0], abs=1e-5)
    s.execute("Grip(0);")
    assert _transforms(view, path_of("workspace", "thing1"))[-1][2, 3] == pytest.approx(2.0)


def test_an_empty_table_adds_nothing_to_the_view(viewed):
    s, view = viewed
    assert not [c for c in view.replayed() if "workspace" in c.get("path", "")]
    s.execute('int b = PlaceBox(45, 0, 4, 4, 4, 0, "red");')
    assert [c for c in view.replayed() if "workspace" in c.get("path", "")]
