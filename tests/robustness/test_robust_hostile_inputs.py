"""Hostile inputs against one real kernel: each probe gets a clear JointLang error or its right
answer, nothing it held stays behind, and after all of them the kernel still prints "alive".

The probes run in order against one kernel (module fixture), as a student's mistakes follow one
another in one notebook; the kernel's memory budget is set to 1,500 MB (JOINTLANG_MEMORY_MB) so
that the recursion that fills it stays small on a shared machine.  The figures (RSS around the
recursion, seconds of Conv2 and norm, the interrupt latency) go to the reliability table.
"""

from __future__ import annotations

import time

import kernels
import pytest
from course_config import is_warning
from kernel_client import kernel_process, run, run_interrupted
from reliability import record

pytestmark = [pytest.mark.slow, pytest.mark.faults]

SUITE = "hostile inputs (one kernel)"
BUDGET_MB = 1500
RSS_MARGIN_MB = 60.0
HOG = ("double hog(int n) { matrix m = ones(3000, 3000); if (n == 0) return 0; return hog(n - 1) + m[1, 1]; } "
       "hog(100);")


@pytest.fixture(scope="module")
def kernel(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("hostile")
    km, kc = kernels.start("jointlang", workdir, workdir / ".ipython", OPENBLAS_NUM_THREADS="1",
                           JOINTLANG_MEMORY_MB=str(BUDGET_MB))
    yield km, kc
    kc.stop_channels()
    km.shutdown_kernel(now=True)


def _rss_mb(km) -> float:
    return kernel_process(km).memory_info().rss / 2**20


def _first_line(reply) -> str:
    return reply.traceback.strip().splitlines()[0]


def test_a_recursion_that_fills_the_memory_budget_is_refused_and_leaves_nothing_held(kernel):
    km, kc = kernel
    assert run(kc, 'matrix warm = ones(1000, 1000); printf("%g\\n", warm[1, 1]);').stdout == "1\n"
    before = _rss_mb(km)
    reply = run(kc, HOG, timeout=300)
    after = _rss_mb(km)
    record(SUITE, "RSS before the 100-deep recursion of 3000x3000 matrices", before, "MB")
    record(SUITE, "RSS after it failed", after, "MB")
    assert reply.status == "error"
    assert "a 3000x3000 matrix needs 69 MB" in reply.traceback
    assert f"of its memory budget of {BUDGET_MB:,} MB" in reply.traceback
    assert after - before < RSS_MARGIN_MB, (before, after)
    again = run(kc, 'matrix big = ones(1000, 1000); printf("%g\\n", big[1000, 1000] + rows(big));')
    assert again.status == "ok" and again.stdout == "1001\n"


def test_conv2_of_two_300x300_matrices_gives_octaves_numbers(kernel):
    _, kc = kernel
    assert run(kc, "Conv2(ones(40, 40), ones(30, 30));", timeout=120).status == "ok"   # scipy imported
    started = time.perf_counter()
    reply = run(kc, 'matrix e = Conv2(ones(300, 300), ones(300, 300)); printf("%g %g\\n", e[150, 150], e[1, 1]);',
                timeout=120)
    record(SUITE, "Conv2(ones(300, 300), ones(300, 300))", time.perf_counter() - started, "s")
    # 'same' keeps full[150 + i - 1, 150 + j - 1]: at (150, 150) all 300x300 products overlap, at (1, 1)
    # 151 rows and 151 columns of them
    assert reply.status == "ok" and reply.stdout == f"{300 * 300} {151 * 151}\n", reply


def test_norm_of_a_2500x2500_matrix_is_its_largest_singular_value(kernel):
    _, kc = kernel
    started = time.perf_counter()
    reply = run(kc, 'printf("%.12g\\n", norm(ones(2500, 2500)));', timeout=300)
    record(SUITE, "norm(ones(2500, 2500))", time.perf_counter() - started, "s")
    assert reply.status == "ok" and reply.stdout == "2500\n", reply      # ones(n, n) = n * u u', |u| = 1


def test_an_interrupt_stops_a_long_norm(kernel):
    km, kc = kernel
    loop, baseline = run_interrupted(km, kc, "int n = 0; while (1) { n = n + 1; }", after=1.5)
    assert loop.ename == "Interrupted"
    record(SUITE, "interrupt latency during a loop (the peer)", baseline, "s")
    # norms of 3100x3100 matrices one after the other (one takes about a second on an idle machine):
    # the interrupt comes while one is being computed
    reply, latency = run_interrupted(km, kc, 'double s = 0; for (int k = 1; k < 1000; k++) { s += norm(ones(3100, 3100) + k * eye(3100)); }\nprintf("%g\\n", s);',
                                     after=1.5, timeout=300)
    record(SUITE, "interrupt latency during norm(3100x3100)", latency, "s")
    assert reply.status == "error" and reply.ename == "Interrupted", reply
    assert run(kc, 'printf("after\\n");').stdout == "after\n"


def test_an_absurd_speed_is_refused_and_the_next_run_works(kernel):
    _, kc = kernel
    reply = run(kc, "%speed 1e-300")
    assert reply.status == "error"
    assert "%speed takes a number from 0.01 to 1000 or 'max', not '1e-300'" in reply.traceback
    for text in ("nan", "inf", "-1", "0"):
        assert run(kc, f"%speed {text}").status == "error", text
    done = run(kc, 'PushJointPoly(1, [10], 1); StartTimer(); printf("%.1f\\n", GetJointAngle(1));')
    assert done.status == "ok" and "StartTimer() was already called" not in done.traceback


def test_a_million_pushes_stop_at_the_queue_bound(kernel):
    _, kc = kernel
    reply = run(kc, "int k; for (k = 0; k < 1000000; k++) { PushJointPoly(1, [0.0], 1); }", timeout=120)
    assert reply.status == "error"
    assert "joint 1 already has 10000 polynomials queued" in reply.traceback
    assert "discarded" in reply.traceback           # the partial queue is not left for the next StartTimer()
    assert "no polynomials are queued" in run(kc, "%queues").stdout


def test_a_literal_of_a_hundred_million_characters_is_refused_at_parse(kernel):
    _, kc = kernel
    reply = run(kc, 'string s = "' + "x" * 10**8 + '";', timeout=120)
    assert reply.status == "error" and reply.ename == "JointLangSyntaxError", reply.ename
    assert "more than the limit of 10,000,000" in reply.traceback
    long_string = run(kc, 'string t = "' + "y" * 2_000_001 + '";', timeout=120)
    assert "this string literal is longer than the limit of 2,000,000 characters" in long_string.traceback
    digits = run(kc, "int z = " + "7" * 5000 + ";")
    assert "this number literal is longer than the limit of 4,300 characters" in digits.traceback


def test_a_tripped_run_shows_its_error_first_and_the_notes_after_it(kernel):
    _, kc = kernel
    run(kc, "%reset")
    reply = run(kc, "PushJointPoly(1, [300], 2); StartTimer();")
    assert reply.status == "error"
    assert "tripped its upper limit switch" in _first_line(reply)
    assert "note: joint 1 (shoulder) was held back" in reply.traceback
    assert "held back" not in reply.stderr
    run(kc, "%reset")


def test_the_output_throttle_notice_is_a_warning_naming_the_limit_that_fired(kernel):
    _, kc = kernel
    lines = run(kc, 'int i; for (i = 0; i < 2500; i++) { printf("%d\\n", i); }')
    assert lines.status == "ok"
    assert lines.stderr.startswith("warning: output throttled: the cell printed more than 2000 lines")
    chars = run(kc, 'int j; for (j = 0; j < 1000; j++) { printf("%300d\\n", j); }')
    assert chars.stderr.startswith("warning: output throttled: the cell printed more than 200,000 characters")


def test_overflowing_numbers_never_reach_stderr_as_numpy_warnings(kernel):
    _, kc = kernel
    probes = [
        'matrix a = ones(300, 300) * 1e308; matrix b = a * a; printf("%g %g\\n", b[1, 1], norm(a * 10));',
        'matrix c = Conv2(ones(40, 40) * 1e308, ones(30, 30) * 1e308); printf("%g\\n", c[1, 1]);',
        'printf("%g\\n", det(ones(3, 3) * 1e308 * 10));',
        'PushJointPoly(1, [1e308; 1e308; 1e308], 5); StartTimer();',
    ]
    for code in probes:
        reply = run(kc, code, timeout=120)
        assert "RuntimeWarning" not in reply.stderr and "RuntimeWarning" not in reply.traceback, (code, reply)
        for line in reply.stderr.splitlines():
            assert is_warning(line) or line.startswith(" ") or not line.strip(), (code, line)
    run(kc, "%reset")


def test_after_every_probe_the_kernel_is_alive(kernel):
    km, kc = kernel
    reply = run(kc, 'printf("alive");')
    assert reply.status == "ok" and reply.stdout == "alive"
    record(SUITE, "kernel alive after every probe", 1, "")
    record(SUITE, "RSS at the end", _rss_mb(km), "MB")
