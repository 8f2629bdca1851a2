"""What the benchmark scripts share: the best of a few timed calls (the least disturbed by the machine)."""

from __future__ import annotations

import time


def best(func, repeat: int = 3) -> float:
    """The shortest wall time of ``repeat`` calls of ``func``, in seconds."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times)
