"""The controller: one queue of velocity polynomials per joint.

A polynomial pushed before ``StartTimer`` starts where the previous one of its
joint ended (the first at t = 0); one pushed during a run starts at
``max(end of the previous, now)``.  A polynomial starting at ``s`` with
duration ``d`` is active for ``s < t <= s + d`` (1e-9 tolerance); with no
active polynomial the desired velocity is 0.  Desired velocities are evaluated
for a whole block of tick times at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EPS = 1e-9


@dataclass(frozen=True)
class Segment:
    """One velocity polynomial v(tau) = c0 + c1 tau + ... valid for start < t <= start + duration."""

    start: float
    duration: float
    coeffs: tuple[float, ...]

    @property
    def end(self) -> float:
        return self.start + self.duration

    def velocity(self, tau: np.ndarray) -> np.ndarray:
        """Horner evaluation of the polynomial at offsets ``tau`` from its start."""
        tau = np.asarray(tau, dtype=float)
        out = np.zeros_like(tau)
        for c in reversed(self.coeffs):
            out = out * tau + c
        return out


class Controller:
    """Per-joint polynomial queues and the desired velocity at any tick time."""

    def __init__(self, n_joints: int) -> None:
        self.n = n_joints
        self.queues: list[list[Segment]] = [[] for _ in range(n_joints)]
        self._ends = [0.0] * n_joints  # end of the last polynomial ever pushed since clear()

    def push(self, index: int, coeffs, duration: float, now: float = 0.0) -> Segment:
        """Append a polynomial to joint ``index`` (0-based); ``now`` is the run time (0 before a run)."""
        start = max(self._ends[index], now)
        flat = np.asarray(coeffs, dtype=float).ravel()
        seg = Segment(float(start), float(duration), tuple(float(c) for c in flat))
        self.queues[index].append(seg)
        self._ends[index] = seg.end
        return seg

    def clear(self) -> None:
        """Empty every queue (a run ended, or a reset)."""
        self.queues = [[] for _ in range(self.n)]
        self._ends = [0.0] * self.n

    @property
    def pending(self) -> bool:
        """Whether any polynomial is queued."""
        return any(self.queues)

    def last_end(self) -> float:
        """The time at which every queue is used up (0 when all are empty)."""
        return max((q[-1].end for q in self.queues if q), default=0.0)

    def desired(self, t: np.ndarray) -> np.ndarray:
        """(len(t), n) desired velocities at increasing tick times ``t``; drops polynomials used up before t[0]."""
        t = np.asarray(t, dtype=float)
        out = np.zeros((t.shape[0], self.n))
        if t.shape[0] == 0:
            return out
        first, last = t[0], t[-1]
        for j, queue in enumerate(self.queues):
            while queue and first > queue[0].end + EPS:
                queue.pop(0)
            for seg in queue:
                if last <= seg.start + EPS:
                    break
                i0 = int(np.searchsorted(t, seg.start + EPS, side="right"))
                i1 = int(np.searchsorted(t, seg.end + EPS, side="right"))
                if i1 > i0:
                    out[i0:i1, j] = seg.velocity(t[i0:i1] - seg.start)
        return out
