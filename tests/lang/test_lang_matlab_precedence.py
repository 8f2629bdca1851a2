"""MATLAB's precedence for ' and ^ (one level, left to right), checked against GNU Octave itself
(octave-cli, installed by .ci/run)."""

import subprocess

import numpy as np
import pytest
from jointlang_kernel.errors import JointLangError
from jointlang_kernel.lang.interpreter import Interpreter

EXPRESSIONS = ["A^2'", "(A^2)'", "A'^2", "A^-1'", "-A^2'", "A^2'^2", "A'*A^2'", "B^2'", "2^B(1,2)'"]


def jointlang_values(setup: str, expressions: list[str]) -> list[np.ndarray]:
    it = Interpreter(write=lambda s: None)
    it.execute(setup, "setup.jc", cell=True)
    out = []
    for e in expressions:
        result = it.execute(e.replace("(1,2)", "[1,2]"), "cell.jc", cell=True)
        out.append(np.atleast_2d(np.asarray(result.value, dtype=float)))
    return out


def octave_values(setup: str, expressions: list[str]) -> list[np.ndarray]:
    """Each value as Octave computes it: its size, then its elements in column order, one line each."""
    show = "X = {}; fprintf('%d ', size(X)); fprintf('| '); fprintf('%.17g ', X(:)); fprintf('\\n');"
    script = setup.replace("matrix ", "") + "".join(show.format(e) for e in expressions)
    done = subprocess.run(["octave-cli", "--quiet", "--norc", "--eval", script], capture_output=True, text=True,
                          timeout=120, check=True)
    out = []
    for line in done.stdout.strip().splitlines():
        size, values = line.split("|")
        rows, cols = (int(n) for n in size.split())
        out.append(np.array([float(v) for v in values.split()]).reshape((rows, cols), order="F"))
    return out


SETUP = "matrix A = [1 2; 3 4]; matrix B = [2 -1; 0.5 3];"


def test_transpose_after_a_power_transposes_the_power():
    got = jointlang_values(SETUP, ["A^2'", "A'^2", "A^-1'"])
    a = np.array([[1.0, 2.0], [3.0, 4.0]])
    np.testing.assert_allclose(got[0], (a @ a).T)
    np.testing.assert_allclose(got[1], a.T @ a.T)
    np.testing.assert_allclose(got[2], np.linalg.inv(a).T)


def test_power_and_transpose_agree_with_octave():
    ours = jointlang_values(SETUP, EXPRESSIONS)
    theirs = octave_values(SETUP, EXPRESSIONS)
    assert len(theirs) == len(EXPRESSIONS)
    for expression, a, b in zip(EXPRESSIONS, ours, theirs):
        np.testing.assert_allclose(a, b, rtol=1e-12, err_msg=expression)


DIVISION_SETUP = "matrix A = [4 -2; 1 3]; matrix b = [2; 5]; matrix B = [1 2; 3 4];"
DIVISIONS = ["A \\ b", "A \\ B", "B \\ A \\ b", "2 \\ B", "4 \\ 2 * 3", "A \\ b'' + b"]


def test_left_division_agrees_with_octave():
    ours = jointlang_values(DIVISION_SETUP, DIVISIONS)
    theirs = octave_values(DIVISION_SETUP, DIVISIONS)
    for expression, a, b in zip(DIVISIONS, ours, theirs):
        np.testing.assert_allclose(a, b, rtol=1e-12, err_msg=expression)


def test_left_division_is_a_solve_with_the_inverse_s_checks():
    for source, message in [("matrix A = [1 2; 2 4]; matrix x = A \\ [1; 2];", "the 2x2 matrix is singular, so it has no inverse"),
                            ("matrix A = [1 2 3]; matrix x = A \\ [1; 2];", "matrix sizes do not match for '\\': 1x3 and 2x1")]:
        with pytest.raises(JointLangError) as info:
            Interpreter().execute(source, "t.jc")
        assert info.value.message == message
    with pytest.raises(JointLangError) as info:
        Interpreter().execute('double x = "a" \\ 2;', "t.jc")
    assert info.value.message == "'\\' cannot be used with a string"


ELEMENTWISE_SETUP = "matrix A = [1 2; 3 4]; matrix B = [2 0.5; -1 4]; matrix v = [1 -2 3];"
ELEMENTWISE = ["A .* B", "A ./ B", "A .^ 2", "2 .^ A", "2.*A", "A.^-1", "v .^ 2 .* v", "A .* B + A ./ 2",
               "-A .^ 2", "A' .^ 2'", "[1 .5 2] ./ v", "7 ./ 2", "3 .* 4", "2 .^ 3", "A .^ B .^ 0.5"]


def test_element_wise_operators_agree_with_octave():
    ours = jointlang_values(ELEMENTWISE_SETUP, ELEMENTWISE)
    theirs = octave_values(ELEMENTWISE_SETUP, ELEMENTWISE)
    assert len(theirs) == len(ELEMENTWISE)
    for expression, a, b in zip(ELEMENTWISE, ours, theirs):
        np.testing.assert_allclose(a, b, rtol=1e-12, err_msg=expression)


@pytest.mark.parametrize("source, message", [
    ("disp([1 2 3] .* [1 2]);", "matrix sizes do not match for '.*': 1x3 and 1x2"),
    ("disp([1 1] ./ [1 0]);", "division by zero in './': the divisor has an element 0"),
    ("disp([0 1] .^ -1);", "0 raised to a negative power is undefined (in '.^')"),
    ("disp([-8 8] .^ 0.5);", "a negative number raised to a fractional power has no real result (in '.^')"),
    ('disp("a" .* 2);', "'.*' cannot be used with a string"),
])
def test_element_wise_errors_are_clear(source, message):
    with pytest.raises(JointLangError) as info:
        Interpreter(write=lambda s: None).execute(source, "t.jc")
    assert info.value.message == message
