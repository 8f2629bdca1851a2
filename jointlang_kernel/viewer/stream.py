"""Live streaming of a run: which ticks become frames, so a long run never floods the notebook.

A frame is one comm message: the arm's transforms at that tick plus a chunk of
the trace dots since the previous frame.  Frames are chosen in *simulated*
time (so the messages of a run are the same on every machine):

* paced at ``pace`` wall seconds per simulated second, a frame every
  ``max(dt, 1 / (MAX_WALL_FPS * pace))`` simulated seconds -- at most one per
  tick and at most ``MAX_WALL_FPS`` per wall second;
* at full speed (``pace`` None) a frame every ``FULL_SPEED_INTERVAL`` simulated
  seconds: the run is over before the eye could follow it, so these frames only
  show progress;
* and always a last frame at the end of the run with the final pose and every
  remaining dot.
"""

from __future__ import annotations

from dataclasses import dataclass

MAX_WALL_FPS = 25.0
FULL_SPEED_INTERVAL = 1.0


def frame_interval(dt: float, pace: float | None) -> float:
    """Simulated seconds between two frames of a live run."""
    if pace is None or pace <= 0:
        return max(dt, FULL_SPEED_INTERVAL)
    return max(dt, 1.0 / (MAX_WALL_FPS * pace))


@dataclass
class StreamStats:
    """What a run cost the notebook: messages and bytes, per simulated second too."""

    messages: int = 0
    bytes: int = 0
    simulated: float = 0.0

    @property
    def messages_per_second(self) -> float:
        return self.messages / self.simulated if self.simulated > 0 else float(self.messages)

    @property
    def bytes_per_second(self) -> float:
        return self.bytes / self.simulated if self.simulated > 0 else float(self.bytes)


class FrameClock:
    """Decides, tick by tick, whether the tick at simulated time ``t`` becomes a frame."""

    def __init__(self, dt: float, pace: float | None) -> None:
        self.interval = frame_interval(dt, pace)
        self._eps = 1e-9 * max(1.0, self.interval) + 1e-6 * dt
        self._last: float | None = None

    def start(self, t: float) -> None:
        self._last = t

    def due_ticks(self, times, start: int, stop: int) -> list[int]:
        """Of samples ``start`` to ``stop - 1`` (simulated times ``times``), those that become frames."""
        return [k for k, t in enumerate(times[start:stop].tolist(), start) if self.due(t)]

    def due(self, t: float) -> bool:
        if self._last is None or t - self._last >= self.interval - self._eps:
            self._last = t
            return True
        return False
