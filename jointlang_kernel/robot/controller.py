"""The controller: one queue of velocity polynomials per joint.

A polynomial pushed before ``StartTimer`` starts where the previous one of its
joint ended (the first at t = 0); one pushed during a run starts at
``max(end of the previous, now)``.  A polynomial starting at ``s`` with
duration ``d`` is active for ``s < t <= s + d`` (1e-9 tolerance); with no
active polynomial the desired velocity is 0.  Desired velocities are evaluated
for a whole block of tick times at once, together with the exact integral of the
polynomials between ticks: where the polynomials lead each joint, which the arm
reaches only when its acceleration limit never cuts in.
"""

from __future__ import annotations

from dataclasses import dataclass

from jointlang_kernel.deferred import numpy as np

EPS = 1e-9
MAX_QUEUED = 10_000   # polynomials waiting on one joint: far more than a course program pushes, and
                      # few enough that a push loop stops at once instead of filling the memory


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

    def distance(self, tau: np.ndarray) -> np.ndarray:
        """The integral of the polynomial from its start to ``tau`` (clipped to [0, duration])."""
        tau = np.minimum(np.maximum(tau, 0.0), self.duration)
        out = np.zeros(tau.shape)
        for power in range(len(self.coeffs), 0, -1):
            out = (out + self.coeffs[power - 1] / power) * tau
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

    def count(self) -> int:
        """How many polynomials are queued on all joints."""
        return sum(len(q) for q in self.queues)

    def snapshot(self) -> tuple:
        """The queues as they are now, for :meth:`restore`."""
        return tuple(tuple(q) for q in self.queues), tuple(self._ends)

    def restore(self, state: tuple) -> None:
        """Put the queues back as they were at :meth:`snapshot` (polynomials pushed since are dropped)."""
        queues, ends = state
        self.queues = [list(q) for q in queues]
        self._ends = list(ends)

    def last_end(self) -> float:
        """The time at which every queue is used up (0 when all are empty)."""
        return max((q[-1].end for q in self.queues if q), default=0.0)

    def commanded(self, t: np.ndarray, t_before: float) -> tuple[np.ndarray, np.ndarray]:
        """What the polynomials ask at increasing tick times ``t``: ``(velocity, travel)``, both (len(t), n).

        ``velocity[i]`` is the desired velocity at ``t[i]``; ``travel[i]`` the exact integral of the
        polynomials over ``(t[i-1], t[i]]`` (``t[-1]`` being ``t_before``, the previous tick).
        Polynomials used up by ``t_before`` are dropped from the queues.
        """
        t = np.asarray(t, dtype=float)
        vel = np.zeros((t.shape[0], self.n))
        travel = np.zeros((t.shape[0], self.n))
        if t.shape[0] == 0:
            return vel, travel
        last = t[-1]
        for j, queue in enumerate(self.queues):
            while queue and t_before >= queue[0].end:
                queue.pop(0)
            for seg in queue:
                if last <= seg.start:
                    break
                i0, i1, k0 = np.searchsorted(t, (seg.start + EPS, seg.end + EPS, seg.start), side="right").tolist()
                if i1 > i0:
                    vel[i0:i1, j] = seg.velocity(t[i0:i1] - seg.start)
                # the ticks whose interval (previous tick, tick] overlaps the polynomial's (start, end]
                k1 = min(t.shape[0], int(np.searchsorted(t, seg.end, side="left")) + 1)
                if k1 > k0:
                    edges = np.empty(k1 - k0 + 1)
                    edges[0] = t_before if k0 == 0 else t[k0 - 1]
                    edges[1:] = t[k0:k1]
                    area = seg.distance(edges - seg.start)
                    travel[k0:k1, j] += area[1:] - area[:-1]
        return vel, travel
