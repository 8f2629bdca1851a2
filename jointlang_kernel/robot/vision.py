"""The image built-ins: the textbook's basics on matrices of gray levels (row 1 at the top).

Pixel coordinates are MATLAB's: u the column and v the row, both 1-based.  Labelling is
scipy.ndimage's (8-connected with a full 3x3 structure: regions numbered in row-major scan
order); convolution is scipy.signal's FFT for large kernels and the direct sum for small ones, in
interruptible steps, cut to MATLAB's conv2(A, K, 'same') window.
Orientation follows MATLAB's regionprops: the second central moments with 1/12 added for the
pixel's own extent, the angle counterclockwise from the u axis as the image is shown.
"""

from __future__ import annotations

import math

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.lang.limits import check_elements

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

    labels, _ = ndimage.label(_image(binary, "the binary image") != 0, structure=np.ones((3, 3), dtype=int))   # 8-connected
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


CONV_DIRECT_WORK = 2e10      # multiply-adds of a direct convolution that is still done (about a minute)
_TILE_FFT = 1024             # image and kernel tiles of an FFT convolution: pieces of at most 2047x2047


def conv2(img: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """MATLAB's conv2(img, kernel, 'same'): a true convolution (kernel flipped), zero outside the image.

    Worked in steps of a fraction of a second each, so that an interrupt stops it between two:
    scipy's FFT convolution over tiles of the image and the kernel (overlap-add) where it is the
    faster (large kernels), else the direct sum as Octave does it, one pass over the image per
    kernel element.  Integer images and kernels give exact integers either way: an FFT result is
    rounded when its error is provably below 0.5, and where it might not be the direct sum is used."""
    img, kernel = _image(img), _image(kernel, "the kernel")
    (m, n), (p, q) = img.shape, kernel.shape
    full_shape = (m + p - 1, n + q - 1)
    check_elements(*full_shape)
    size, work = full_shape[0] * full_shape[1], m * n * p * q
    # measured: a direct pass costs about 5 ns per multiply-add, scipy's FFT about 7 ns per N log2 N
    use_fft = work > 1.5 * size * math.log2(max(size, 2))
    integers = bool((img == np.round(img)).all() and (kernel == np.round(kernel)).all())
    if use_fft and integers and not _fft_rounds_exactly(img, kernel, size):
        use_fft = False
    if not use_fft and work > CONV_DIRECT_WORK:
        raise JointLangRuntimeError(
            f"Conv2 of a {m}x{n} image with a {p}x{q} kernel would take {work:.2g} multiply-adds, "
            f"more than the limit of {CONV_DIRECT_WORK:.0e}",
            hint="use a smaller image or kernel (whole numbers this large need the exact direct sum)")
    full = np.zeros(full_shape)
    if use_fft:
        from scipy import signal   # imported on first use: scipy costs seconds at session start-up

        for (r0, r1), (c0, c1) in _tiles(kernel.shape, _TILE_FFT):
            k = kernel[r0:r1, c0:c1]
            for (i0, i1), (j0, j1) in _tiles(img.shape, _TILE_FFT):
                part = signal.fftconvolve(img[i0:i1, j0:j1], k, mode="full")
                full[i0 + r0:i0 + r0 + part.shape[0], j0 + c0:j0 + c0 + part.shape[1]] += part
        if integers:
            np.round(full, out=full)
    else:
        term = np.empty_like(img)
        for (i, j), weight in np.ndenumerate(kernel):
            if weight != 0:
                np.multiply(img, weight, out=term)
                full[i:i + m, j:j + n] += term
    r0, c0 = p // 2, q // 2   # ceil((p-1)/2): where MATLAB cuts 'same' from 'full'
    return full[r0:r0 + m, c0:c0 + n].copy()


def _tiles(shape: tuple[int, int], side: int) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """((row0, row1), (col0, col1)) of the tiles of at most side x side covering a matrix of ``shape``."""
    rows = [(a, min(a + side, shape[0])) for a in range(0, shape[0], side)]
    cols = [(a, min(a + side, shape[1])) for a in range(0, shape[1], side)]
    return [(r, c) for r in rows for c in cols]


def _fft_rounds_exactly(img: np.ndarray, kernel: np.ndarray, size: int) -> bool:
    """Whether rounding an FFT convolution of these integer matrices gives the exact sums: its error
    is below c * eps * log2(N) * |img|_2 * |kernel|_2 (c = 8 here, a margin over the published
    bounds), which must stay under 0.5; and every sum must be an exact double."""
    bound = 8 * np.finfo(float).eps * math.log2(max(size, 2)) * np.linalg.norm(img) * np.linalg.norm(kernel)
    largest = float(np.abs(img).max()) * float(np.abs(kernel).sum())
    return bound < 0.5 and largest < 2.0 ** 53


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
