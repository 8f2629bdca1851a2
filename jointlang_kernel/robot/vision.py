"""The image built-ins: the textbook's basics on matrices of gray levels (row 1 at the top).

Pixel coordinates are MATLAB's: u the column and v the row, both 1-based.  Labelling is
scipy.ndimage's (8-connected with a full 3x3 structure: regions numbered in row-major scan
order); convolution is scipy.signal's, cut to MATLAB's conv2(A, K, 'same') window.
Orientation follows MATLAB's regionprops: the second central moments with 1/12 added for the
pixel's own extent, the angle counterclockwise from the u axis as the image is shown.
"""

from __future__ import annotations

import math

import numpy as np

from jointlang_kernel.errors import JointLangRuntimeError

EIGHT_CONNECTED = np.ones((3, 3), dtype=int)


def _image(img: np.ndarray, what: str = "the image") -> np.ndarray:
    img = np.asarray(img, dtype=float)
    if img.ndim != 2 or img.size == 0:
        raise JointLangRuntimeError(f"{what} must be a non-empty matrix")
    if not np.isfinite(img).all():
        raise JointLangRuntimeError(f"{what} has an element that is not a finite number")
    return img


def threshold(img: np.ndarray, t: float) -> np.ndarray:
    """1 where img > t, else 0."""
    return (_image(img) > t).astype(float)


def label(binary: np.ndarray) -> np.ndarray:
    """8-connected regions of the non-zero pixels, numbered 1, 2, ... in scan order; 0 is background."""
    from scipy import ndimage  # imported on first use: scipy costs seconds at session start-up

    labels, _ = ndimage.label(_image(binary, "the binary image") != 0, structure=EIGHT_CONNECTED)
    return labels.astype(float)


def _labels(labels: np.ndarray) -> np.ndarray:
    labels = _image(labels, "the label matrix")
    if (labels < 0).any() or (labels != np.floor(labels)).any():
        raise JointLangRuntimeError("a label matrix holds whole numbers 0, 1, 2, ...",
                                    hint="make one with Label(binary)")
    return labels


def num_regions(labels: np.ndarray) -> int:
    """The largest label: how many regions Label() found."""
    return int(_labels(labels).max())


def _region(labels: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    labels = _labels(labels)
    count = int(labels.max())
    if not 1 <= k <= count:
        raise JointLangRuntimeError(
            f"there is no region {k}: " + (f"the regions are 1 to {count}" if count else "the image has no regions"),
            hint="NumRegions(labels) says how many there are")
    rows, cols = np.nonzero(labels == k)
    if rows.size == 0:
        raise JointLangRuntimeError(f"region {k} has no pixels")
    return rows.astype(float) + 1, cols.astype(float) + 1


def region_area(labels: np.ndarray, k: int) -> float:
    """The number of pixels of region k."""
    rows, _ = _region(labels, k)
    return float(rows.size)


def region_centroid(labels: np.ndarray, k: int) -> np.ndarray:
    """[u; v]: the mean column and mean row of region k (1-based)."""
    rows, cols = _region(labels, k)
    return np.array([[cols.mean()], [rows.mean()]])


def region_orientation(labels: np.ndarray, k: int) -> float:
    """Degrees in (-90, 90]: the major axis of region k, counterclockwise from the u axis as shown."""
    rows, cols = _region(labels, k)
    x = cols - cols.mean()
    y = -(rows - rows.mean())            # y grows upward, as the image is seen
    n = rows.size
    uxx = float((x * x).sum()) / n + 1 / 12
    uyy = float((y * y).sum()) / n + 1 / 12
    uxy = float((x * y).sum()) / n
    if uyy > uxx:
        num = uyy - uxx + math.sqrt((uyy - uxx) ** 2 + 4 * uxy ** 2)
        den = 2 * uxy
    else:
        num = 2 * uxy
        den = uxx - uyy + math.sqrt((uxx - uyy) ** 2 + 4 * uxy ** 2)
    if num == 0 and den == 0:
        return 0.0
    angle = math.degrees(math.atan(num / den)) if den != 0 else 90.0
    return 90.0 if angle <= -90.0 else angle + 0.0


def conv2(img: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """MATLAB's conv2(img, kernel, 'same'): a true convolution (kernel flipped), zero outside the image."""
    img, kernel = _image(img), _image(kernel, "the kernel")
    from scipy import signal

    full = signal.convolve2d(img, kernel, mode="full")
    r0, c0 = kernel.shape[0] // 2, kernel.shape[1] // 2   # ceil((m-1)/2): where MATLAB cuts 'same' from 'full'
    return full[r0:r0 + img.shape[0], c0:c0 + img.shape[1]]


def image_figure(img: np.ndarray, title: str | None = None):
    """A matplotlib figure (Agg, no pyplot) showing a matrix as a gray image: 0-255, or 0-1 for a binary one."""
    img = _image(img)
    top = 255.0 if img.max() > 1 else 1.0
    return _picture(img, title, cmap="gray", vmin=min(0.0, float(img.min())), vmax=top)


def rgb_figure(rgb: np.ndarray, title: str | None = None):
    """A matplotlib figure of a camera picture (uint8 RGB), pixel centres at whole u, v."""
    return _picture(rgb, title)


def _picture(pixels: np.ndarray, title: str | None, **shading):
    """One image on u/v axes, pixel centres at whole 1-based coordinates, as MATLAB's imshow shows it."""
    from matplotlib.figure import Figure

    height, width = pixels.shape[:2]
    fig = Figure(figsize=(min(8.0, max(2.0, width / 60)), min(6.0, max(1.5, height / 60))))
    ax = fig.add_subplot(1, 1, 1)
    ax.imshow(pixels, interpolation="nearest", extent=(0.5, width + 0.5, height + 0.5, 0.5), **shading)
    ax.set_xlabel("u (column)")
    ax.set_ylabel("v (row)")
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return fig
