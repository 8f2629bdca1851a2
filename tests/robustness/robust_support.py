"""Shared by the robustness suites: the bounded hypothesis profile and a per-case CPU-time limit.

The "ci" profile is registered here and applied by each test through
``settings(CI, ...)``, so importing it never changes the hypothesis defaults of other test folders.
"""

from __future__ import annotations

import contextlib
import signal

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    max_examples=100,
    deadline=2000,                   # ms per generated case
    derandomize=True,                # the same cases on every CI run: a failure reproduces
    database=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)
CI = settings.get_profile("ci")


class CaseTimeout(BaseException):
    """A generated case used more CPU time than its bound (a BaseException: no handler catches it)."""


@contextlib.contextmanager
def cpu_time_limit(seconds: float):
    """Interrupt the enclosed code after ``seconds`` of CPU time with :class:`CaseTimeout`.

    ITIMER_VIRTUAL/SIGVTALRM is used so that pytest-timeout's SIGALRM stays untouched.
    """
    def expire(signum, frame):
        raise CaseTimeout(f"more than {seconds} s of CPU time")

    old = signal.signal(signal.SIGVTALRM, expire)
    signal.setitimer(signal.ITIMER_VIRTUAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_VIRTUAL, 0)
        signal.signal(signal.SIGVTALRM, old)
