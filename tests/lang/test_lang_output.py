"""printf (C conversions, flags, width, precision, checked counts and types), disp, display."""

import numpy as np
import pytest

from jointlang_kernel.errors import JointLangCompileError, JointLangRuntimeError
from jointlang_kernel.lang.display import format_value, html_value
from jointlang_kernel.lang.printf import sprintf
from jointlang_kernel.lang.types import Type


@pytest.mark.parametrize("fmt, args, text", [
    ("%d|%i", (42, -7), "42|-7"), ("%5d|%-5d|%05d", (42, 42, 42), "   42|42   |00042"),
    ("%+d", (3,), "+3"), ("%f", (3,), "3.000000"), ("%.2f", (3.14159,), "3.14"), ("%8.3f", (2.5,), "   2.500"),
    ("%e", (12345.678,), "1.234568e+04"), ("%g", (0.0001,), "0.0001"), ("%g", (1e20,), "1e+20"),
    ("%s!", ("hi",), "hi!"), ("%-4s|", ("ab",), "ab  |"), ("%c%c", (74, 76), "JL"), ("100%%", (), "100%"),
    ("%lf %ld", (1.5, 3), "1.500000 3"), ("%x %o", (255, 8), "ff 10"),
])
def test_printf_conversions_match_c(fmt, args, text):
    assert sprintf(fmt, *args) == text


def test_printf_prints_any_scalar_type(run):
    assert run('int i = 2; double d = 0.5; string s = "x"; printf("%d %f %s %g\\n", i, d, s, i);') == "2 0.500000 x 2\n"


@pytest.mark.parametrize("src, message", [
    ('printf("%d %d", 1);', "the format string has 2 conversions but 1 value to print"),
    ('printf("%d", 1, 2);', "the format string has 1 conversion but 2 values to print"),
    ('printf("%d", 1.5);', "'%d' prints an int, but argument 2 is a double; use '%f' or '%g' (or round it first)"),
    ('printf("%f", "a");', "'%f' prints a number, but argument 2 is a string; use '%s'"),
    ('printf("%s", 3);', "'%s' cannot print an int (argument 2)"),
    ('printf("%q", 3);', "'%q' is not a printf conversion; use %d %i %f %e %g %s %c or %%"),
    ('printf("50%");', "the format string ends with a lone '%'; write '%%' to print a percent sign"),
    ('printf(3);', "the first argument of printf must be a format string, not an int"),
])
def test_printf_literal_format_is_checked_before_running(run, src, message):
    err = run.error(src)
    assert isinstance(err, JointLangCompileError)
    assert err.message == message


def test_printf_with_a_format_variable_is_checked_when_it_runs(run):
    err = run.error('string f = "%d %d\\n"; printf(f, 1);')
    assert isinstance(err, JointLangRuntimeError)
    assert err.message == "the format string has 2 conversions but 1 value to print"
    assert (err.span.line, err.span.col) == (1, 23)


def test_disp_shows_values_matlab_style(run):
    out = run('disp(3); disp(2.5); disp("text"); disp([1 2; 3 4]); disp([1.5 -2]); disp(1e-7);')
    assert out == "3\n2.5000\ntext\n   1   2\n   3   4\n    1.5000   -2.0000\n1.0000e-07\n"


def test_format_value_and_html_value():
    assert format_value(np.array([[1.0, 0.0], [0.0, 0.25]]), Type.MATRIX) == "   1.0000        0\n        0   0.2500"
    assert format_value(np.zeros((0, 0)), Type.MATRIX) == "[](0x0)"
    assert format_value(7, Type.INT) == "7"
    assert format_value(float("inf"), Type.DOUBLE) == "Inf"
    assert "<td" in html_value(np.eye(2), Type.MATRIX)
    assert html_value(3, Type.INT) is None


def test_assert_failure_is_a_runtime_error_with_the_message(run):
    err = run.error('int x = 2;\nassert(x == 3, "x should be 3");')
    assert isinstance(err, JointLangRuntimeError)
    assert err.message == "x should be 3"
    assert err.span.line == 2


def test_assert_success_prints_nothing(run):
    assert run('assert(1 + 1 == 2, "math");') == ""
