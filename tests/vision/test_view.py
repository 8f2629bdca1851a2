"""The 3D view draws the table, the things, the camera's field of view, and the held object moving."""

import numpy as np
import pytest

from jointlang_kernel.session import Session
from jointlang_kernel.viewer import HeadlessView
from jointlang_kernel.viewer.scene import path_of
from jointlang_kernel.viewer.window import decode
from stored_views import stored_svg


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


# -- %camera: the picture beside the live view, and under the cell ---------------------------------

def _png_pixels(png: bytes) -> np.ndarray:
    import io

    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def _rendered(robot) -> np.ndarray:
    from jointlang_kernel.robot.camera import camera_for

    return camera_for(robot.workspace.camera, robot.arm).render(robot.workspace, robot.arm, robot.arm.frames(robot.q))


def _camera_outputs(result) -> list[dict]:
    return [m["content"]["data"] for m in result.of_type("display_data")
            if "jointlang-stored-camera" in m["content"]["data"].get("text/html", "")]


def test_camera_without_a_view_shows_the_picture_under_the_cell(kernel):
    from kernel_harness import execute

    assert execute(kernel, '%arm scara_gripper\nint b = PlaceBox(30, 10, 6, 4, 4, 30, "red");').reply["status"] == "ok"
    result = execute(kernel, "%camera")
    assert result.reply["status"] == "ok", result.error_text
    (data,) = _camera_outputs(result)
    assert set(data) == {"image/png", "text/html", "text/plain"}
    assert data["text/plain"] == "camera at t = 0 s (320 \u00d7 240 px)"
    assert f'<img src="data:image/png;base64,{data["image/png"]}"' in data["text/html"]
    assert "jointlang-camera-beside-view" not in data["text/html"]  # nothing to hide it: it is the picture


def test_camera_fills_the_pane_beside_every_live_view_with_png_bytes(kernel):
    from kernel_harness import execute

    from jointlang_kernel.viewer.panel import live_panels

    code = '%arm scara_gripper\nint b = PlaceBox(30, 10, 6, 4, 4, 30, "red");\n%view'
    assert execute(kernel, code).reply["status"] == "ok"
    robot = kernel.jl_session.robot
    (panel,) = live_panels(robot)
    assert panel.widget.camera_png == b""                      # no pane until %camera
    result = execute(kernel, "%camera")
    assert result.reply["status"] == "ok", result.error_text
    png = panel.widget.camera_png
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    np.testing.assert_array_equal(_png_pixels(png), _rendered(robot))   # one PNG pixel per camera pixel
    assert panel.widget.camera_caption == "camera at t = 0 s (320 \u00d7 240 px)"
    # the picture travels as a binary buffer of the widget's update, never as text
    updates = [m["content"]["data"] for m in result.of_type("comm_msg")
               if m["content"]["data"].get("method") == "update" and "camera_png" in str(m["content"]["data"])]
    assert updates and all(["camera_png"] in u["buffer_paths"] for u in updates)
    assert all("camera_png" not in u["state"] or u["state"]["camera_png"] is None for u in updates)
    # the stored picture under the cell, which the live view's style hides while it shows the pane
    (data,) = _camera_outputs(result)
    assert "jointlang-camera-beside-view" in data["text/html"] and data["image/png"]


def test_a_fresh_picture_when_the_pane_asks_and_none_of_another_arm(kernel):
    from kernel_harness import execute

    from jointlang_kernel.viewer.panel import live_panels

    assert execute(kernel, '%arm scara_gripper\nint b = PlaceBox(30, 10, 6, 4, 4, 30, "red");\n%view\n%camera'
                   ).reply["status"] == "ok"
    robot = kernel.jl_session.robot
    panel = live_panels(robot)[-1]
    before = panel.widget.camera_png
    assert execute(kernel, "SetJointAngle(1, 90);").reply["status"] == "ok"
    assert panel.widget.camera_png == before                   # a picture is taken when asked for
    panel.widget._on_front_end_message(panel.widget, {"type": "camera"}, [])   # the pane's refresh button
    kernel.iopub_socket.take()                                 # (its update, sent outside a request)
    assert panel.widget.camera_png != before and panel.controls.status == ""
    np.testing.assert_array_equal(_png_pixels(panel.widget.camera_png), _rendered(robot))
    assert execute(kernel, "%arm scara").reply["status"] == "ok"
    assert panel.widget.camera_png == b"" and panel.widget.camera_caption == ""


def test_the_pane_retakes_its_picture_when_a_run_ends_or_the_table_changes(kernel):
    from kernel_harness import execute

    from jointlang_kernel.viewer.panel import live_panels

    assert execute(kernel, '%arm scara_gripper\n%view').reply["status"] == "ok"
    robot = kernel.jl_session.robot
    panel = live_panels(robot)[-1]
    move = "matrix c = [30];\nPushJointPoly(1, c, 1.0);\nStartTimer();"
    assert execute(kernel, move).reply["status"] == "ok"
    assert panel.widget.camera_png == b""                      # a pane %camera never filled stays empty
    assert execute(kernel, "%camera").reply["status"] == "ok"
    assert execute(kernel, move).reply["status"] == "ok"
    assert panel.widget.camera_caption == f"camera at t = {robot.time:g} s (320 \u00d7 240 px)" != \
        "camera at t = 0 s (320 \u00d7 240 px)"
    np.testing.assert_array_equal(_png_pixels(panel.widget.camera_png), _rendered(robot))
    before = panel.widget.camera_png
    assert execute(kernel, 'int b = PlaceBox(0, 30, 6, 4, 4, 0, "red");').reply["status"] == "ok"
    assert panel.widget.camera_png != before
    np.testing.assert_array_equal(_png_pixels(panel.widget.camera_png), _rendered(robot))


def test_the_camera_picture_png_is_the_same_bytes_every_time():
    from jointlang_kernel.viewer.camera_view import take_picture

    s = Session("scara_gripper", warn=lambda text: None)
    s.execute('int b = PlaceBox(30, 10, 6, 4, 4, 30, "red"); int o = PlaceObstacle(0, -30, 10, 5, 8, 0);')
    first, second = take_picture(s.robot), take_picture(s.robot)
    assert first.png() == second.png() and first.figure_png() == second.figure_png()


def test_a_frame_of_a_carrying_run_moves_the_held_object_alone(viewed):
    s, view = viewed
    s.execute('int b = PlaceBox(45, 0, 4, 4, 4, 0, "red"); int c = PlaceCylinder(-20, 20, 3, 5, "green");'
              "int o = PlaceObstacle(0, -30, 10, 5, 8, 0); SetJointAngle(3, 21); Grip(1);")
    sent = len(view.messages)
    s.execute("PushJointPoly(1, [0; 67.5; -33.75], 2); StartTimer();")
    frames = view.messages[sent:-1]                          # the live frames, before the run's end
    assert len(frames) >= 1                                  # (at full speed: one a simulated second)
    for message in frames:
        paths = [c["path"] for c in map(decode, message) if "workspace" in c["path"]]
        assert paths == [path_of("workspace", "thing1")]     # one transform per frame: the box's


def _things_drawn(svg: str) -> dict[str, tuple[str, np.ndarray]]:
    """Each thing drawn from above in a stored picture: its class -> (fill, centre in arm units)."""
    import xml.etree.ElementTree as ET

    ns = "{http://www.w3.org/2000/svg}"
    above = next(g for g in ET.fromstring(svg).iter(f"{ns}g") if g.get("data-view") == "above")
    x0, x1, y0, y1 = (float(v) for v in above.get("data-frame").split())
    box = above.find(f"{ns}rect[@class='axes']")
    left, top, width, height = (float(box.get(k)) for k in ("x", "y", "width", "height"))
    drawn = {}
    for polygon in above.iter(f"{ns}polygon"):
        if (polygon.get("class") or "").startswith("thing"):
            px = np.array([[float(v) for v in p.split(",")] for p in polygon.get("points").split()])
            xy = np.column_stack([x0 + (px[:, 0] - left) / width * (x1 - x0),
                                  y1 - (px[:, 1] - top) / height * (y1 - y0)])
            drawn[polygon.get("class")] = (polygon.get("fill"), xy.mean(axis=0))
    return drawn


def test_the_stored_view_of_a_saved_notebook_shows_the_things_and_replays_their_motion():
    """What %view writes for saved notebooks and lecture pages: the picture has the objects drawn
    where they are (the yellow box carried off the table, over the hand), the replay data carries the box."""
    import base64

    from jointlang_kernel.viewer.publish import REPLAY_MIME, stored_view_bundle

    s = Session("scara_gripper", warn=lambda text: None)
    assert _things_drawn(stored_svg(stored_view_bundle(s.robot))) == {}
    s.execute('int b = PlaceBox(45, 0, 16, 16, 4, 30, "yellow"); int o = PlaceObstacle(0, -30, 10, 5, 8, 0);'
              "SetJointAngle(3, 21); Grip(1);"
              "PushJointPoly(3, [0; -15; 7.5], 2); PushJointPoly(1, [0; 67.5; -33.75], 2); StartTimer();")
    bundle = stored_view_bundle(s.robot)
    drawn = _things_drawn(stored_svg(bundle))
    assert set(drawn) == {"thing1 held", "thing2"}
    fill, centre = drawn["thing1 held"]
    assert fill == "#e6c828"                                       # the box's (230, 200, 40)
    hand = s.robot.arm.hand(s.robot.q)
    np.testing.assert_allclose(centre, hand[:2], atol=0.05)         # carried: at the hand, not at (45, 0)
    assert np.hypot(*(hand[:2] - [45, 0])) > 10
    fill, centre = drawn["thing2"]
    assert fill == "#5a5a5a"                                       # the obstacle's (90, 90, 90)
    np.testing.assert_allclose(centre, [0, -30], atol=0.05)
    paths = {decode(base64.b64decode(c)).get("path") for c in bundle[REPLAY_MIME]["commands"]}
    assert path_of("workspace", "thing1", "solid") in paths and path_of("workspace", "thing2", "solid") in paths


def test_a_view_a_newer_one_took_over_keeps_its_last_camera_picture(kernel):
    from kernel_harness import execute

    from jointlang_kernel.viewer.panel import live_panels

    assert execute(kernel, '%arm scara_gripper\nint b = PlaceBox(30, 10, 6, 4, 4, 30, "red");\n%view\n%camera'
                   ).reply["status"] == "ok"
    first = live_panels(kernel.jl_session.robot)[-1]
    kept = first.widget.camera_png
    assert execute(kernel, "%view\n%view\n%view\nSetJointAngle(1, 90);\n%camera").reply["status"] == "ok"
    assert first not in live_panels(kernel.jl_session.robot) and first.widget.camera_requested is None
    assert first.widget.camera_png == kept
    assert all(p.widget.camera_png not in (b"", kept) for p in live_panels(kernel.jl_session.robot))
