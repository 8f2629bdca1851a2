"""The image built-ins against scikit-image's regionprops and GNU Octave's conv2."""

import subprocess

import numpy as np
import pytest
from skimage.measure import label as sk_label
from skimage.measure import regionprops
from tools import needed

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.robot import vision
from jointlang_kernel.session import Session


def _blobs(seed: int, shape=(60, 80), count=6) -> np.ndarray:
    """A binary image of random rotated rectangles and ellipses (some touching, some diagonal-only)."""
    rng = np.random.default_rng(seed)
    rows, cols = np.mgrid[0:shape[0], 0:shape[1]]
    img = np.zeros(shape)
    for _ in range(count):
        r0, c0 = rng.uniform(5, shape[0] - 5), rng.uniform(5, shape[1] - 5)
        a, b = rng.uniform(2, 12), rng.uniform(1, 6)
        th = rng.uniform(-np.pi, np.pi)
        x, y = cols - c0, rows - r0
        u, v = np.cos(th) * x + np.sin(th) * y, -np.sin(th) * x + np.cos(th) * y
        inside = (u / a) ** 2 + (v / b) ** 2 <= 1 if rng.random() < 0.5 else (np.abs(u) <= a) & (np.abs(v) <= b)
        img[inside] = 1
    img[rng.random(shape) < 0.01] = 1   # single pixels, touching only at corners now and then
    return img


def _wrap(angle: float) -> float:
    """Into (-90, 90]."""
    angle = (angle + 90.0) % 180.0 - 90.0
    return 90.0 if angle == -90.0 else angle


@pytest.mark.parametrize("seed", range(8))
def test_label_and_region_measures_agree_with_regionprops(seed):
    img = _blobs(seed)
    labels = vision.label(img)
    reference = sk_label(img > 0, connectivity=2)
    assert np.array_equal(labels, reference)          # the same regions, the same (scan order) numbers
    assert vision.num_regions(labels) == reference.max()
    for props in regionprops(reference):
        k = props.label
        assert vision.region_area(labels, k) == props.area
        row, col = props.centroid
        assert vision.region_centroid(labels, k) == pytest.approx(np.array([[col + 1], [row + 1]]), abs=1e-12)
        if props.area > 1:
            ours = vision.region_orientation(labels, k)
            theirs = _wrap(np.degrees(props.orientation) + 90.0)   # from the row axis -> from the u axis, y up
            assert -90.0 < ours <= 90.0
            difference = (ours - theirs + 90.0) % 180.0 - 90.0
            assert abs(difference) < 1e-9


def test_orientation_of_hand_made_shapes():
    img = np.zeros((20, 20))
    img[5:7, 2:15] = 1
    assert vision.region_orientation(vision.label(img), 1) == 0.0
    img = np.zeros((20, 20))
    img[2:15, 5] = 1
    assert vision.region_orientation(vision.label(img), 1) == 90.0
    img = np.zeros((20, 20))
    for i in range(10):
        img[15 - i, 3 + i] = 1          # rising to the right as shown: counterclockwise from u
    assert vision.region_orientation(vision.label(img), 1) == pytest.approx(45.0)


def test_threshold_is_strictly_greater():
    assert np.array_equal(vision.threshold(np.array([[1.0, 2.0, 3.0]]), 2.0), [[0.0, 0.0, 1.0]])


def test_region_errors_are_clear():
    labels = vision.label(np.array([[1.0, 0.0, 1.0]]))
    with pytest.raises(JointLangRuntimeError, match="there is no region 3: the regions are 1 to 2"):
        vision.region_area(labels, 3)
    with pytest.raises(JointLangRuntimeError, match="whole numbers"):
        vision.region_area(np.array([[0.5]]), 1)
    with pytest.raises(JointLangRuntimeError, match="no regions"):
        vision.region_centroid(np.zeros((2, 2)), 1)


def test_conv2_same_agrees_with_octave(tmp_path):
    needed("octave-cli")
    rng = np.random.default_rng(3)
    img = rng.integers(0, 256, (7, 9)).astype(float)
    kernels = [rng.integers(-3, 4, shape).astype(float) for shape in [(3, 3), (2, 2), (4, 3), (1, 5), (5, 1)]]
    lines = ["A = [" + ";".join(" ".join(repr(float(x)) for x in row) for row in img) + "];"]
    for i, k in enumerate(kernels):
        lines.append(f"K{i} = [" + ";".join(" ".join(repr(float(x)) for x in row) for row in k) + "];")
        lines.append(f"disp(mat2str(conv2(A, K{i}, 'same')));")
    out = subprocess.run(["octave-cli", "--no-gui", "--norc", "--eval", "\n".join(lines)], capture_output=True,
                         text=True, timeout=120, check=True).stdout.strip().splitlines()
    for k, text in zip(kernels, out):
        rows = text.strip("[]").split(";")
        expected = np.array([[float(x) for x in row.split()] for row in rows])
        assert np.array_equal(vision.conv2(img, k), expected)


def test_the_built_ins_from_a_program():
    out = []
    s = Session("scara_gripper", write=out.append)
    s.execute("""
matrix img = zeros(6, 8);
img[2, 2] = 200; img[2, 3] = 200; img[3, 3] = 200; img[5, 7] = 90;
matrix L = Label(Threshold(img, 100));
matrix c = RegionCentroid(L, 1);
printf("%d %g %g %g %g\\n", NumRegions(L), RegionArea(L, 1), c[1], c[2], RegionOrientation(L, 1));
matrix e = Conv2(img, [0 0 0; 0 0 1; 0 0 0]);
printf("%g %g\\n", e[2, 3], e[2, 2]);
""")
    text = "".join(out)
    area, u, v = 3, (2 + 3 + 3) / 3, (2 + 2 + 3) / 3
    first, second = text.splitlines()
    assert first.split()[:4] == ["1", str(area), f"{u:g}", f"{v:g}"]
    # the kernel [0 0 0; 0 0 1; 0 0 0] flipped takes each pixel's left neighbour: a true convolution
    assert second == "200 0"


def test_region_measures_follow_the_matrix_content_not_its_identity():
    labels = vision.label(np.array([[1.0, 1.0, 0.0, 1.0]]))
    assert vision.region_area(labels, 1) == 2.0
    labels[0, 2:] = 1.0                     # the same array, changed in place: one region of 4 pixels now
    assert vision.num_regions(labels) == 1
    assert vision.region_area(labels, 1) == 4.0
    assert vision.region_centroid(labels, 1).ravel().tolist() == [2.5, 1.0]
    other = np.array([[0.0, 2.0], [2.0, 0.0]])
    assert vision.region_area(other, 2) == 2.0
    assert vision.region_area(labels.copy(), 1) == 4.0   # a copy (as every built-in call gets) finds it again


def test_hand_made_label_matrices_with_gaps_and_large_labels():
    labels = np.array([[0.0, 3.0, 3.0], [1e12, 0.0, 0.0]])
    assert vision.num_regions(labels) == 10 ** 12
    assert vision.region_area(labels, 3) == 2.0
    assert vision.region_centroid(labels, 10 ** 12).ravel().tolist() == [1.0, 2.0]
    with pytest.raises(JointLangRuntimeError, match="region 2 has no pixels"):
        vision.region_area(labels, 2)
    with pytest.raises(JointLangRuntimeError, match="region 5 has no pixels"):
        vision.region_orientation(np.array([[5.0 - 4.0, 0.0, 7.0]]), 5)
