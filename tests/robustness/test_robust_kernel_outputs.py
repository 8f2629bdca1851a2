"""What the kernel shows for values at the edges the fuzzers found: a cell result too long for
Python's int-to-text conversion, overflowing matrix arithmetic, a math built-in given NaN.
The student sees a result or a JointLang error -- never "InternalError", never a Python warning
with a file path on stderr.  (The in-process kernel of tests/support/kernel_harness.py.)"""

from __future__ import annotations

import warnings

import pytest
from kernel_harness import execute

BIG = "int big = 1; int i; for (i = 0; i < 5000; i++) { big = big * 10; }"


def test_a_five_thousand_digit_int_result_is_not_an_internal_error(kernel):
    r = execute(kernel, BIG + "\nbig")
    assert r.reply.get("ename") != "InternalError", r.error_text
    if r.reply["status"] == "ok":
        text = r.of_type("execute_result")[0]["content"]["data"]["text/plain"]
        assert text.startswith("1") and text.endswith("0")


@pytest.mark.parametrize("code", ["matrix A = [1.0e308 1.0e308] * 10;", "matrix B = [1 2; 3 4]^1000000000;",
                                  "matrix C = [1.0e308 1] + [1.0e308 1];"])
def test_matrix_overflow_shows_no_python_warning(kernel, code):
    with warnings.catch_warnings(record=True) as caught:   # what a kernel would print on stderr
        warnings.simplefilter("always")
        r = execute(kernel, code)
    assert r.reply["status"] == "ok"
    assert not caught, [f"{w.filename}:{w.lineno}: {w.message}" for w in caught]
    streamed = "".join(m["content"].get("text", "") for m in r.of_type("stream"))
    assert "Warning" not in r.stderr + streamed and ".py:" not in r.stderr + streamed, r.stderr + streamed


def test_floor_of_nan_is_a_clear_error_or_a_result(kernel):
    r = execute(kernel, "floor((1.0e300 * 1.0e300) - (1.0e300 * 1.0e300))")
    assert "problem in JointLang itself" not in r.error_text and r.reply.get("ename") != "InternalError", r.error_text
