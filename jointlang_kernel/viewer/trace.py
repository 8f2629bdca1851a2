"""Trace dots: a dot at the hand at every tick while the trace is on (the paper's Figure 13).

Dots travel in chunks -- one meshcat ``Points`` object per flush holding every
dot since the previous flush -- so a long run costs one small object per frame
instead of one object per tick.  Dot spacing shows the hand's speed.  With a
sheet of paper (the pen arm) only ink is drawn: dots where the pen touches it.
"""

from __future__ import annotations

import numpy as np
from meshcat import geometry as g

from .scene import ArmScene, Delete, SetObject, path_of

TRACE_COLOR = (0.10, 0.42, 0.95)
INK_COLOR = (0.04, 0.04, 0.12)
DOT_SIZE = 0.02  # meshcat units (the arm spans about one)


def dot_mask(recording, start: int, stop: int) -> np.ndarray:
    """Which samples in [start, stop) leave a dot: traced ones, and on paper only the recording's ink."""
    if recording.paper is None:
        return np.asarray(recording.traced[start:stop], dtype=bool)
    return recording.ink_between(start, stop)


class TraceLayer:
    """The trace dots of a view, sent in chunks under ``ROOT/trace``."""

    PATH = path_of("trace")

    def __init__(self, scene: ArmScene) -> None:
        self.scene = scene
        self.chunks = 0
        self.dots = 0

    def clear_commands(self) -> list:
        self.chunks = 0
        self.dots = 0
        return [Delete(self.PATH)]

    def chunk_commands(self, points: np.ndarray) -> list:
        """One ``Points`` object holding these hand positions (arm units, base frame)."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        if points.shape[0] == 0:
            return []
        paper = self.scene.arm.paper
        color = TRACE_COLOR
        if paper is not None:
            # ink sits a hair above the sheet so it is not hidden in its surface
            points = points + 0.003 * self.scene.size * np.asarray(paper.normal, dtype=float)
            color = INK_COLOR
        colors = np.tile(np.asarray(color, dtype=np.float32), (points.shape[0], 1))
        obj = g.Points(
            g.PointsGeometry(points.T.astype(np.float32), color=colors.T),
            g.PointsMaterial(size=DOT_SIZE, color=0xFFFFFF),
        )
        path = f"{self.PATH}/c{self.chunks}"
        self.chunks += 1
        self.dots += points.shape[0]
        return [SetObject(path, obj)]
