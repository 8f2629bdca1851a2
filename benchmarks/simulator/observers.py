"""What watching a run costs: one hour of simulated time (36,000 ticks, ur5) at full speed, with no
observer, with an observer that only counts the ticks it is told of, and with a live 3D view (the
headless view: every frame packed as the notebook's would be, nothing sent).

The robot tells its observers of each simulated block once (``RobotObserver.ticks``), so the counting
observer should cost next to nothing and the view only its frames.  CPU seconds of this process, best
of three, side by side; the ratios are to the run without observers.

    python benchmarks/simulator/observers.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from jointlang_kernel.robot.events import RobotObserver  # noqa: E402
from jointlang_kernel.robot.models import load_arm  # noqa: E402
from jointlang_kernel.viewer.view import HeadlessView  # noqa: E402
from run import swinging_robot, timed_run  # noqa: E402  (this folder's simulator benchmark)

SECONDS = 3600.0


class TickCounter(RobotObserver):
    def __init__(self) -> None:
        self.ticks_seen = 0

    def ticks(self, robot, start: int, stop: int) -> None:
        self.ticks_seen += stop - start


def run(arm, watcher) -> tuple[float, object]:
    """CPU seconds of one full-speed run watched by ``watcher(robot)`` (None: nobody), best of three."""
    best, last = float("inf"), None
    for _ in range(3):
        robot = swinging_robot(arm, SECONDS)
        if watcher is not None:
            last = watcher(robot)
            robot.observers.append(last)
        robot.set_trace(True)
        best = min(best, timed_run(robot, clock=time.process_time))
    return best, last


def main() -> int:
    arm = load_arm("ur5")
    run(arm, None)  # warm up imports and caches
    bare, _ = run(arm, None)
    counted, counter = run(arm, lambda robot: TickCounter())
    viewed, view = run(arm, HeadlessView)
    ticks = round(SECONDS / arm.dt)
    assert counter.ticks_seen == ticks, counter.ticks_seen
    print(f"| ur5, {ticks:,} ticks at full speed, watched by | CPU seconds (best of 3) | ratio |")
    print("|---|---:|---:|")
    print(f"| nobody | {bare:.3f} | 1.00 |")
    print(f"| an observer counting the ticks | {counted:.3f} | {counted / bare:.2f} |")
    print(f"| a live view (headless: {view.window.messages_sent} messages, {view.window.bytes_sent:,} bytes) "
          f"| {viewed:.3f} | {viewed / bare:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
