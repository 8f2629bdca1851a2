"""The camera against its own projection matrix, and the picture's determinism."""

import hashlib

import numpy as np
import pytest

from jointlang_kernel.robot.camera import Camera, camera_for, gray, reach
from jointlang_kernel.robot.models import load_arm
from jointlang_kernel.robot.workspace import CameraSettings, Workspace, color_rgb
from jointlang_kernel.session import Session

ARM = load_arm("scara_gripper")
AWAY = np.array([-120.0, 0.0, 0.0, 0.0])      # the arm folded away from where the boxes stand
OBLIQUE = CameraSettings(position=(10.0, -70.0, 75.0), target=(15.0, 5.0, 0.0), fov=55.0)


def _box_scene(x, y, w, l, h, yaw, settings=CameraSettings()):
    ws = Workspace()
    ws.camera = settings
    ws.place("box", x, y, (w, l, h), yaw, color_rgb("red"), True, ARM.table_z)
    return ws


def _top_face_pixels(rgb):
    """Pixels of the red box's top face (side faces are drawn at 4/5 of the colour)."""
    r, g, b = color_rgb("red")
    return (rgb[..., 0] == r) & (rgb[..., 1] == g) & (rgb[..., 2] == b)


@pytest.mark.parametrize("settings", [CameraSettings(), OBLIQUE], ids=["top-down", "oblique"])
@pytest.mark.parametrize("x, y, w, l, h, yaw", [
    (30.0, 10.0, 6.0, 4.0, 4.0, 0.0),
    (25.0, -12.0, 5.0, 3.0, 6.0, 37.0),
    (10.0, 28.0, 4.0, 4.0, 3.0, -60.0),
    (35.0, 20.0, 7.0, 2.0, 2.0, 90.0),
])
def test_the_centroid_of_a_rendered_box_is_p_times_its_top_centre(settings, x, y, w, l, h, yaw):
    ws = _box_scene(x, y, w, l, h, yaw, settings)
    camera = camera_for(ws.camera, ARM)
    rgb = camera.render(ws, ARM, ARM.frames(AWAY))
    rows, cols = np.nonzero(_top_face_pixels(rgb))
    assert rows.size > 30
    centroid = np.array([cols.mean() + 1, rows.mean() + 1])
    projected = camera.matrix @ np.array([x, y, h, 1.0])
    assert np.abs(centroid - projected[:2] / projected[2]).max() <= 0.5


def test_p_maps_the_image_corners_and_pixel_to_table_inverts_it():
    camera = camera_for(OBLIQUE, ARM)
    for u, v in [(1, 1), (320, 1), (160.5, 120.5), (1, 240), (77.25, 199.75)]:
        point = camera.pixel_to_table(u, v)
        assert point[2] == ARM.table_z
        h = camera.matrix @ np.append(point, 1.0)
        assert h[:2] / h[2] == pytest.approx([u, v], abs=1e-9)


def test_the_default_camera_looks_straight_down_and_covers_the_reach():
    camera = camera_for(CameraSettings(), ARM)
    r = reach(ARM)
    # the base at the image centre, +x to the right, +y up the picture
    assert camera.project([[0.0, 0.0, 0.0]])[0] == pytest.approx([160.5, 120.5])
    right, up = camera.project([[r, 0.0, 0.0], [0.0, r, 0.0]])
    assert right[0] > 160.5 and right[1] == pytest.approx(120.5)
    assert up[1] < 1 + 120.5 and up[0] == pytest.approx(160.5)
    assert 0.5 < up[1] < 120.5 - 100   # the reach fits in the picture's height with a margin
    assert camera.pixel_to_table(160.5, 120.5) == pytest.approx([0.0, 0.0, 0.0])


def test_nearer_things_hide_what_is_behind_them():
    ws = _box_scene(40.0, 0.0, 20.0, 20.0, 2.0, 0.0)
    camera = camera_for(ws.camera, ARM)
    elbow = np.degrees(np.arccos((40.0 ** 2 - 25.0 ** 2 - 20.0 ** 2) / (2 * 25.0 * 20.0)))
    shoulder = -np.degrees(np.arctan2(20.0 * np.sin(np.radians(elbow)), 25.0 + 20.0 * np.cos(np.radians(elbow))))
    lowered = np.array([shoulder, elbow, 20.0, 0.0])          # the hand at (40, 0, 5), above the box
    assert ARM.hand(lowered) == pytest.approx([40.0, 0.0, 5.0])
    u, v = camera.project([ARM.hand(lowered)])[0]
    col, row = int(round(u)) - 1, int(round(v)) - 1
    clear = camera.render(ws, ARM, ARM.frames(AWAY))
    assert tuple(clear[row, col]) == color_rgb("red")
    over = camera.render(ws, ARM, ARM.frames(lowered))
    assert tuple(over[row, col]) == (150, 150, 160)       # the arm, nearer than the box top
    assert tuple(clear[0, 0]) == (200, 200, 200)          # the table


def test_two_renders_are_identical_and_match_the_recorded_picture():
    ws = _box_scene(25.0, -12.0, 5.0, 3.0, 6.0, 37.0, OBLIQUE)
    ws.place("cylinder", -15.0, 20.0, (3.0, 3.0, 5.0), 0.0, color_rgb("blue"), True, 0.0)
    ws.place("box", 0.0, -30.0, (10.0, 5.0, 8.0), 10.0, (90, 90, 90), False, 0.0)
    q = np.array([60.0, -30.0, 10.0, 0.0])
    first = Camera(ws.camera, reach(ARM), ARM.table_z).render(ws, ARM, ARM.frames(q))
    second = Camera(ws.camera, reach(ARM), ARM.table_z).render(ws, ARM, ARM.frames(q))
    assert np.array_equal(first, second)
    # the same numbers on every machine: the picture's digest is part of the test
    assert hashlib.sha256(gray(first).tobytes()).hexdigest()[:16] == GOLDEN_GRAY


GOLDEN_GRAY = "312245a16c950981"


def test_get_camera_image_is_a_gray_matrix_and_its_channels():
    s = Session("scara_gripper")
    s.execute('int id = PlaceBox(30, 10, 6, 4, 4, 0, "green"); SetJointAngle(1, -120);')
    s.execute("matrix g = GetCameraImage(); matrix r = GetCameraImage(\"red\"); "
              "matrix gr = GetCameraImage(\"green\"); matrix b = GetCameraImage(\"blue\");")
    values = {v.name: v.value for v in s.interpreter.variables()}
    g = values["g"]
    assert g.shape == (240, 320)
    assert set(np.unique(g)) <= set(range(256))
    expected = np.round(0.298936021293775 * values["r"] + 0.587043074451121 * values["gr"]
                        + 0.114020904255103 * values["b"])
    assert np.array_equal(g, expected)
    assert g[0, 0] == 200
    with pytest.raises(Exception, match="no channel 'alpha'"):
        s.execute('matrix a = GetCameraImage("alpha");')
