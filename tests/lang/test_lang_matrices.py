"""Matrix semantics (the paper's Table 2): element-wise +/-, products, powers, inverse,
transpose, 1-based indexing, concatenation, growth, and the errors for what is not allowed."""

import numpy as np
import pytest

from jointlang_kernel.lang.interpreter import Interpreter
from jointlang_kernel.errors import JointLangRuntimeError


def value(expr: str, setup: str = "") -> np.ndarray:
    it = Interpreter(write=lambda s: None)
    if setup:
        it.execute(setup, cell=True)
    return it.execute(expr, cell=True).value


SETUP = "matrix A = [1 2; 3 4]; matrix B = [5 6; 7 8]; matrix v = [1; 2];"


@pytest.mark.parametrize("expr, expected", [
    ("A + B", [[6, 8], [10, 12]]), ("A - B", [[-4, -4], [-4, -4]]), ("A + 1", [[2, 3], [4, 5]]),
    ("10 - A", [[9, 8], [7, 6]]), ("A * B", [[19, 22], [43, 50]]), ("2 * A", [[2, 4], [6, 8]]),
    ("A * 0.5", [[0.5, 1], [1.5, 2]]), ("A / 2", [[0.5, 1], [1.5, 2]]), ("A ^ 2", [[7, 10], [15, 22]]),
    ("A ^ 0", [[1, 0], [0, 1]]), ("-A", [[-1, -2], [-3, -4]]), ("A'", [[1, 3], [2, 4]]),
    ("A * v", [[5], [11]]), ("[A v]", [[1, 2, 1], [3, 4, 2]]), ("[A; v']", [[1, 2], [3, 4], [1, 2]]),
    ("A^-1 * A", [[1, 0], [0, 1]]), ("inv(A) * v", [[0], [0.5]]), ("A^-2 * A^2", [[1, 0], [0, 1]]),
])
def test_matrix_operators(expr, expected):
    np.testing.assert_allclose(value(expr, SETUP), np.array(expected, dtype=float), atol=1e-12)


def test_inverse_solves_the_paper_system():
    x = value("[3 -4 1; 2 0 3; 0 5 -3]^-1 * [7; 4; -7]")
    np.testing.assert_allclose(np.array([[3, -4, 1], [2, 0, 3], [0, 5, -3]]) @ x, [[7], [4], [-7]], atol=1e-12)


def test_indexing_is_one_based_and_linear_index_is_column_major(run):
    assert run('matrix A = [1 2; 3 4]; printf("%g %g %g %g", A[1,2], A[2,1], A[2], A[3]);') == "2 3 3 2"


def test_element_assignment_and_compound_element_update(run):
    src = 'matrix A = zeros(2, 2); A[1,2] = 5; A[2,1] += 3; A[4]++; printf("%g %g %g", A[1,2], A[2,1], A[2,2]);'
    assert run(src) == "5 3 1"


def test_vectors_grow_on_assignment_past_the_end_like_matlab(run):
    src = 'matrix v; v[3] = 1; matrix c = [1; 2]; c[4] = 4; matrix M = [1]; M[2,3] = 6;' \
          'printf("%d %d %d %d %d %d", rows(v), cols(v), rows(c), cols(c), rows(M), cols(M));'
    assert run(src) == "1 3 4 1 2 3"


@pytest.mark.parametrize("src, message", [
    ("matrix A = [1 2; 3 4]; double x = A[3,1];", "index [3,1] is out of range for a 2x2 matrix"),
    ("matrix A = [1 2; 3 4]; double x = A[5];", "index 5 is out of range for a 2x2 matrix (valid: 1 to 4)"),
    ("matrix A = [1 2; 3 4]; double x = A[0];", "index 0 is out of range for a 2x2 matrix (valid: 1 to 4)"),
    ("matrix A = [1 2; 3 4]; double x = A[1.5];", "an index must be a whole number, not 1.5"),
    ("matrix A = [1 2 3]; matrix B = A * A;", "matrix sizes do not match for '*': 1x3 times 1x3"),
    ("matrix A = [1 2 3]; matrix B = A + [1 2];", "matrix sizes do not match for '+': 1x3 and 1x2"),
    ("matrix A = [1 2; 2 4]; matrix B = A^-1;", "the 2x2 matrix is singular, so it has no inverse"),
    ("matrix A = [1 2; 2 4]; matrix B = A^-1 * [1; 1];", "the 2x2 matrix is singular, so it has no inverse"),
    ("matrix A = [1 2 3]; matrix B = A^2;", "'^' needs a square matrix; this one is 1x3"),
    ("matrix A = [1 2; 3 4]; matrix B = A^0.5;", "a matrix can only be raised to a whole-number power, not 0.5"),
    ("matrix A = [1 2; 3 4; 5 6]; matrix B = inv(A);", "only a square matrix has an inverse; this one is 3x2"),
    ("matrix A = [[1 2] [3; 4]];", "cannot put a 2x1 matrix beside a 1x2 one in row 1 of the matrix literal"),
    ("matrix A = [[1 2]; [3 4 5]];", "cannot stack a 1x3 row below a 1x2 row in the matrix literal"),
    ("matrix A = [1 2; 3];", "row 2 of the matrix literal has 1 elements, row 1 has 2"),
    ("matrix A = [1 2] / 0;", "division of a matrix by zero"),
])
def test_matrix_runtime_errors_say_what_is_wrong(run, src, message):
    err = run.error(src)
    assert err.message == message
    assert err.span is not None and err.span.line == 1


@pytest.mark.parametrize("src, message, hint_part", [
    ("matrix A = [1 2]; matrix B = A % 2;", "'%' cannot be used with matrices", None),
    ("matrix A; A = 3;", "cannot store an int in 'A', which is a matrix", "[x]"),
    ("double d = 2; double e = d[1];", "only a matrix can be indexed; this is a double", None),
    ("matrix A = [1 2]; double e = A[1, 1, 1];", "a matrix takes one index v[k] or two A[i,j], not 3", None),
    ("matrix A = [1 \"a\"];", "a matrix holds numbers; a string cannot be an element", None),
])
def test_statically_certain_matrix_misuse_is_rejected_before_running(run, src, message, hint_part):
    out: list[str] = []
    it = Interpreter(write=out.append)
    from jointlang_kernel.errors import JointLangCompileError
    with pytest.raises(JointLangCompileError) as info:
        it.check(src)
    assert info.value.message == message
    if hint_part:
        assert hint_part in info.value.hint


@pytest.mark.parametrize("src, message, col", [
    ("matrix A = [1 2]; double b = 2 / A;", "the divisor of '/' needs one number, but this is a 1x2 matrix", 34),
    ("matrix A = [1 2]; int t = A < A;", "'t' (an int) needs one number, but this is a 1x2 matrix", 27),
    ("matrix A = [1 2]; if (A == A) {}", "the condition of 'if' needs one number, but this is a 1x2 matrix", 23),
    ("matrix A = [1 2]; if (A) {}", "the condition of 'if' needs one number, but this is a 1x2 matrix", 23),
    ("matrix A = [1 2]; int t = A && 1;", "the left side of '&&' needs one number, but this is a 1x2 matrix", 27),
    ("matrix A = [1 2]; double b = 2 ^ A;", "the exponent of '^' needs one number, but this is a 1x2 matrix", 34),
    ("matrix A = [1 2]; double x = A;", "'x' (a double) needs one number, but this is a 1x2 matrix", 30),
    ("matrix A = [1 2]; A[1] = [3 4];", "the matrix element (a double) needs one number, but this is a 1x2 matrix", 26),
    ("matrix v = [1; 2]; matrix z = zeros(v' * v, 1) + zeros(v * v', 1);",
     "argument 1 of 'zeros' (rows) needs one number, but this is a 2x2 matrix", 56),
    ("matrix A = [1 2]; double e = A[A];", "'e' (a double) needs one number, but this is a 1x2 matrix", 30),
])
def test_a_matrix_that_is_not_1x1_where_a_number_is_needed_fails_naming_its_size(run, src, message, col):
    err = run.error(src)
    assert isinstance(err, JointLangRuntimeError)
    assert err.message == message
    assert (err.span.line, err.span.col) == (1, col)
    assert "1x1" in err.hint
    if "side of" in message or "condition" in message:
        assert "norm(A - B)" in err.hint


@pytest.mark.parametrize("src, out", [
    ("matrix v = [1; 2; 3]; double len2 = v' * v; printf(\"%g\\n\", len2);", "14\n"),
    ("matrix v = [1; 2; 3]; int n = v' * v / 4; printf(\"%d\\n\", n);", "3\n"),
    ("matrix v = [1; 2]; if (v' * v > 4) printf(\"long\\n\");", "long\n"),
    ("matrix s = [2]; disp(s * [1 2; 3 4]);", "   2   4\n   6   8\n"),
    ("matrix s = [2]; disp([1 2; 3 4] * s - s);", "   0   2\n   4   6\n"),
    ("matrix v = [3; 4]; printf(\"%g %g\\n\", sqrt(v' * v), v' * v);", "5 25\n"),
    ("matrix v = [3; 4]; double x = 1; x += v' * v; while (v' * v > x) x++; printf(\"%g\\n\", x);", "26\n"),
    ("double f(matrix v) { return v' * v; } printf(\"%g %d\\n\", f([1; 1]), (int) ([1 1] * [1; 1]));", "2 2\n"),
])
def test_a_1x1_matrix_is_a_number_wherever_matlab_takes_one(run, src, out):
    assert run(src) == out


def test_matrix_builtins(run):
    src = 'matrix A = [3 0; 4 5]; printf("%g %g %d %d %g ", det(A), norm([3; 4]), rows(eye(3)), cols(ones(2, 5)), transpose(A)[1,2]);'
    assert run(src) == "15 5 3 5 4 "
