"""How a run's trace looks, declared once: ``Plot()``'s trace figure and the stored picture of a view read it.

Plain colours (``#rrggbb``, which matplotlib, SVG and HTML all take) and no plotting library, so the
stored picture, written as SVG while the kernel serves a ``%view``, imports nothing heavy.
"""

from __future__ import annotations

import numpy as np

PATH_COLOR = "#b3b3b3"      # where the hand (or pen) travelled (grey "0.7": the same pixels in Plot())
TRACE_COLOR = "#1f77b4"     # a dot per traced tick (matplotlib's "tab:blue")
INK_COLOR = "#000000"       # what the pen left on the sheet
TRACE_LABEL = "trace (one dot per traced tick)"
PAPER_FACE, PAPER_EDGE = "#f7f3e8", "#666666"   # the sheet and its edge (grey "0.4")


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index ranges where ``mask`` is True (the pen's strokes of ink)."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))
