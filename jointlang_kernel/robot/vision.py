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
IMSHOW_LABEL = "ImShow"   # the label of an ImShow() figure: the command line writes those beside --plot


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


class _RegionMoments:
    """Area, centroid and second central moments of every region of one label matrix, from one pass.

    A program asks for them region by region (RegionArea(L, k) for k = 1..n), and each call gets
    its own copy of L, so they are kept per matrix content: the next call finds them again.
    """

    def __init__(self, labels: np.ndarray) -> None:
        self.labels = labels.copy()
        self.count = int(labels.max())
        flat = labels.ravel()
        inside = np.flatnonzero(flat)
        idx = flat[inside].astype(np.intp)
        rows = (inside // labels.shape[1]).astype(float) + 1
        cols = (inside % labels.shape[1]).astype(float) + 1
        self.present = None   # labels far above the pixel count (hand-made): numbered densely instead
        if self.count > 2 * flat.size:
            self.present, idx = np.unique(idx, return_inverse=True)
        size = int(idx.max(initial=0)) + 1
        self.area = np.bincount(idx, minlength=size).astype(float)
        present = np.maximum(self.area, 1.0)
        self.mean_u = np.bincount(idx, cols, minlength=size) / present
        self.mean_v = np.bincount(idx, rows, minlength=size) / present
        x = cols - self.mean_u[idx]
        y = -(rows - self.mean_v[idx])      # y grows upward, as the image is seen
        self.sxx = np.bincount(idx, x * x, minlength=size)
        self.syy = np.bincount(idx, y * y, minlength=size)
        self.sxy = np.bincount(idx, x * y, minlength=size)

    def slot(self, k: int) -> int:
        """Where region k's numbers are, or a clear error when it has none."""
        if not 1 <= k <= self.count:
            raise JointLangRuntimeError(
                f"there is no region {k}: " + (f"the regions are 1 to {self.count}" if self.count
                                               else "the image has no regions"),
                hint="NumRegions(labels) says how many there are")
        slot = k if self.present is None else int(np.searchsorted(self.present, k))
        if slot >= len(self.area) or self.area[slot] == 0 or (self.present is not None and self.present[slot] != k):
            raise JointLangRuntimeError(f"region {k} has no pixels")
        return slot


_MOMENTS_KEPT = 4
_moments_cache: list[_RegionMoments] = []   # the newest first


def _moments(labels: np.ndarray) -> _RegionMoments:
    """The region moments of ``labels``: kept for the last few matrices, found again by content."""
    labels = np.asarray(labels, dtype=float)
    for i, entry in enumerate(_moments_cache):
        if entry.labels.shape == labels.shape and np.array_equal(entry.labels, labels):
            _moments_cache.insert(0, _moments_cache.pop(i))
            return entry
    entry = _RegionMoments(_labels(labels))
    _moments_cache.insert(0, entry)
    del _moments_cache[_MOMENTS_KEPT:]
    return entry


def num_regions(labels: np.ndarray) -> int:
    """The largest label: how many regions Label() found."""
    return _moments(labels).count


def region_area(labels: np.ndarray, k: int) -> float:
    """The number of pixels of region k."""
    m = _moments(labels)
    k = m.slot(k)
    return float(m.area[k])


def region_centroid(labels: np.ndarray, k: int) -> np.ndarray:
    """[u; v]: the mean column and mean row of region k (1-based)."""
    m = _moments(labels)
    k = m.slot(k)
    return np.array([[m.mean_u[k]], [m.mean_v[k]]])


def region_orientation(labels: np.ndarray, k: int) -> float:
    """Degrees in (-90, 90]: the major axis of region k, counterclockwise from the u axis as shown."""
    m = _moments(labels)
    k = m.slot(k)
    n = float(m.area[k])
    uxx = float(m.sxx[k]) / n + 1 / 12
    uyy = float(m.syy[k]) / n + 1 / 12
    uxy = float(m.sxy[k]) / n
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


_CONV_CHUNK_WORK = 2_000_000   # multiply-adds of one scipy call at most (a few ms)


def conv2(img: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """MATLAB's conv2(img, kernel, 'same'): a true convolution (kernel flipped), zero outside the image."""
    img, kernel = _image(img), _image(kernel, "the kernel")
    from scipy import signal

    r0, c0 = kernel.shape[0] // 2, kernel.shape[1] // 2   # ceil((m-1)/2): where MATLAB cuts 'same' from 'full'
    if img.size * kernel.size <= _CONV_CHUNK_WORK:
        full = signal.convolve2d(img, kernel, mode="full")
        return full[r0:r0 + img.shape[0], c0:c0 + img.shape[1]]
    # a big one in bands of output rows, each element summed as in one call: between the bands an
    # interrupt (the user's, a grader's cell time limit) gets through, which one long call would block
    kr, kc = kernel.shape
    padded = np.pad(img, ((kr - 1, kr - 1), (kc - 1, kc - 1)))
    rows, cols = img.shape
    out = np.empty((rows, cols))
    band = max(1, _CONV_CHUNK_WORK // max(1, (cols + kc - 1) * kernel.size))
    for a in range(0, rows, band):
        b = min(rows, a + band)
        # output rows a..b of 'same' are rows a+r0..b+r0 of 'full', i.e. padded rows a+r0 .. b+r0+kr-1 ('valid')
        part = signal.convolve2d(padded[a + r0:b + r0 + kr - 1], kernel, mode="valid")
        out[a:b] = part[:, c0:c0 + cols]
    return out


def image_figure(img: np.ndarray, title: str | None = None):
    """ImShow's figure (Agg, no pyplot, labelled IMSHOW_LABEL): a matrix as a gray image, 0-255 or 0-1 for a binary one."""
    img = _image(img)
    top = 255.0 if img.max() > 1 else 1.0
    fig = _picture(img, title, cmap="gray", vmin=min(0.0, float(img.min())), vmax=top)
    fig.set_label(IMSHOW_LABEL)
    return fig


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
