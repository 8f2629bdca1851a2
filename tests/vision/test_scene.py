"""Scene files, %scene, %camera, %reset and `jointlang run --scene`."""

from pathlib import Path

import pytest
from commands import jointlang
from kernel_harness import execute

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.robot.workspace import Workspace

SCENE = """
[[objects]]
shape = "box"
x = 30.0
y = 10.0
w = 6.0
l = 4.0
h = 4.0
yaw = 30.0
color = "red"

[[objects]]
shape = "cylinder"
x = -20.0
y = 20.0
r = 3.0
h = 5.0
color = "green"

[[obstacles]]
x = 0.0
y = -30.0
w = 10.0
l = 5.0
h = 8.0

[camera]
position = [0.0, -60.0, 80.0]
target = [10.0, 0.0, 0.0]
fov = 50.0
width = 160
height = 120
"""


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "pick.toml"
    path.write_text(SCENE)
    return path


def test_a_scene_file_places_objects_then_obstacles_and_sets_the_camera(scene):
    ws = Workspace()
    ws.load_scene(scene, table_z=0.0)
    assert [(t.id, t.shape, t.movable) for t in ws.things] == [(1, "box", True), (2, "cylinder", True),
                                                              (3, "box", False)]
    assert ws.things[0].position == (30.0, 10.0, 0.0) and ws.things[0].yaw == 30.0
    assert ws.things[1].size == (3.0, 3.0, 5.0) and ws.things[1].color == (40, 170, 60)
    assert ws.camera.position == (0.0, -60.0, 80.0) and (ws.camera.width, ws.camera.height) == (160, 120)


@pytest.mark.parametrize("edit, message", [
    (("w = 6.0", "w = -6.0"), "objects[1]: the width of a box must be positive"),
    (("r = 3.0", "radius = 3.0"), "objects[2]: unknown field 'radius'"),
    (('color = "green"', 'color = "teal"'), "objects[2]: unknown colour 'teal'"),
    (("l = 5.0", ""), "obstacles[1]: missing field 'l'"),
    (("fov = 50.0", "fov = 500.0"), "camera: field 'fov' must be between 1 and 170 degrees"),
    (("width = 160", "width = 3.5"), "camera: field 'width' must be a whole number of pixels"),
    (("target = [10.0, 0.0, 0.0]", "target = [10.0, 0.0]"), "camera: field 'target' must be 3 numbers"),
    (('shape = "box"', 'shape = "cone"'), "objects[1]: field 'shape' must be \"box\" or \"cylinder\""),
    (("[camera]", "[lights]"), "unknown field 'lights'"),
])
def test_scene_errors_name_the_file_and_the_field(tmp_path, edit, message):
    path = tmp_path / "bad.toml"
    path.write_text(SCENE.replace(*edit, 1))
    ws = Workspace()
    ws.place("cylinder", 1.0, 2.0, (1.0, 1.0, 1.0), 0.0, (20, 20, 20), True, 0.0)
    with pytest.raises(JointLangError) as caught:
        ws.load_scene(path, 0.0)
    rendered = caught.value.render()
    assert rendered.startswith(f"{path}: error: ") and message in rendered
    assert [t.position for t in ws.things] == [(1.0, 2.0, 0.0)]   # a bad file leaves the table as it was


def test_scene_magic_loads_and_reset_clears(kernel, scene):
    result = execute(kernel, f"%arm scara_gripper\n%scene {scene}")
    assert result.reply["status"] == "ok", result.error_text
    assert "scene '" in result.stdout and "2 object(s), 1 obstacle(s)" in result.stdout
    result = execute(kernel, "matrix p = GetObjectPosition(2);\np")
    assert "-20" in result.of_type("execute_result")[0]["content"]["data"]["text/plain"]
    assert execute(kernel, "%reset").reply["status"] == "ok"
    assert kernel.jl_session.robot.workspace.things == []
    result = execute(kernel, "matrix q = GetObjectPosition(1);")
    assert "there is no object 1: nothing has been placed" in result.error_text


def test_scene_magic_errors_point_at_the_argument(kernel, tmp_path):
    result = execute(kernel, f"%scene {tmp_path / 'missing.toml'}")
    assert result.reply["status"] == "error" and "does not exist" in result.error_text
    assert "%scene takes one scene file path" in execute(kernel, "%scene").error_text


def test_camera_magic_and_imshow_show_pictures(kernel, scene):
    assert execute(kernel, f"%arm scara_gripper\n%scene {scene}").reply["status"] == "ok"
    result = execute(kernel, "%camera")
    assert result.reply["status"] == "ok", result.error_text
    pictures = [m for m in result.of_type("display_data") if "image/png" in m["content"]["data"]]
    assert len(pictures) == 1
    result = execute(kernel, "ImShow(Threshold(GetCameraImage(\"red\"), 150));")
    assert [m for m in result.of_type("display_data") if "image/png" in m["content"]["data"]]


def test_run_with_a_scene_from_the_command_line(tmp_path, scene):
    program = tmp_path / "look.jc"
    program.write_text('matrix g = GetCameraImage(); printf("%d %d\\n", rows(g), cols(g));\n'
                       "disp(GetObjectPosition(3)');\nImShow(g);\n")
    proc = jointlang("run", "look.jc", "--arm", "scara_gripper", "--scene", "pick.toml", "--plot", "look.png",
                     cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[0] == "120 160"
    assert proc.stdout.splitlines()[1].split() == ["0", "-30", "0"]
    assert (tmp_path / "look-image1.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / "bad.toml").write_text("[[objects]]\nx = 1.0\n")
    proc = jointlang("run", "look.jc", "--scene", "bad.toml", cwd=tmp_path)
    assert proc.returncode == 1
    assert proc.stderr.startswith("bad.toml: error: objects[1]: missing field 'y'")


def test_the_vision_page_example_finds_the_red_block():
    import re

    import numpy as np

    from jointlang_kernel.session import Session

    section = (Path(__file__).resolve().parents[2] / "docs" / "vision.md").read_text()
    program = re.search(r"```c\n(.*?)```", section, re.S).group(1)
    s = Session("scara_gripper")
    s.execute('int block = PlaceBox(30, 10, 10, 5, 2, 30, "red"); int other = PlaceCylinder(-20, 20, 3, 5, "green");'
              "SetJointAngle(1, -120);")
    s.execute(program, "vision.md")
    values = {v.name: v.value for v in s.interpreter.variables()}
    assert values["angle"] == pytest.approx(30.0, abs=2.0)
    camera_height = 1.1 * 45 / np.tan(np.radians(30))   # the default camera over this arm (reach 45)
    # the top centre (30, 10, 2) and the table point on its ray: scaled from the point below the camera
    expected = np.array([30.0, 10.0]) * camera_height / (camera_height - 2.0)
    assert values["p"][:2, 0] == pytest.approx(expected, abs=0.3)
