"""Where JointLang deliberately differs from gcc or Octave it says so (a clear error, or a warning
with LINE:COL); and the run-time fixes the differential cases cannot show by output alone."""

from __future__ import annotations

import io
import math
import subprocess
from contextlib import redirect_stdout
from pathlib import Path

import numpy as np
import pytest
from commands import jointlang
from tools import needed

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.lang import runtime as rt
from jointlang_kernel.lang.degrees import cosd, sind, tand
from jointlang_kernel.lang.interpreter import Interpreter, Limits


def run(source: str, **kwargs) -> tuple[str, list[str]]:
    out: list[str] = []
    warnings: list[str] = []
    Interpreter(write=out.append, warn=warnings.append, **kwargs).execute(source, "prog.jc")
    return "".join(out), warnings


def error_of(source: str, **kwargs) -> JointLangError:
    with pytest.raises(JointLangError) as info:
        run(source, **kwargs)
    assert "problem in JointLang itself" not in (info.value.hint or ""), info.value.render()
    return info.value


# ---- printf: no C output exists, so a clear error -------------------------------------------

@pytest.mark.parametrize("source, words", [
    ('printf("%u\\n", 3000000000);', ["3000000000 does not fit in an int", "3000000000.0"]),
    ('printf("%x\\n", -2147483649);', ["2147483649 does not fit in an int"]),
    ('printf("%o\\n", 2147483648);', ["2147483648 does not fit in an int"]),
    ('printf("%hhd\\n", 2147483648);', ["2147483648 does not fit in an int"]),
    ('int big = 1; for (int i = 0; i < 64; i++) big = big * 2; printf("%lx\\n", big);', ["int overflow", "2147483648"]),
])
def test_a_value_outside_cs_int_never_reaches_printf(source, words):
    err = error_of(source)
    text = err.render()
    assert err.span is not None and all(w in text for w in words), text


@pytest.mark.parametrize("fmt, words", [
    ("%Lf", ["'%Lf'", "write '%f'"]), ("%lc", ["'%lc'", "write '%c'"]), ("%hs", ["'%hs'", "write '%s'"]),
    ("%zd", ["'%zd'", "hh (char), h (short), l (long) or ll (long long)"]), ("%hf", ["'%hf'"]),
    ("%lld%", ["lone '%'"]),
])
def test_length_modifiers_c_does_not_have_for_the_value_are_clear_errors_before_running(fmt, words):
    err = error_of(f'printf("never printed\\n"); printf("{fmt}", 1);')
    assert type(err).__name__ == "JointLangCompileError", err.render()
    assert all(w in err.render() for w in words), err.render()


def test_c_of_a_code_beyond_ascii_is_an_error():
    err = error_of('printf("%c", 233);')
    assert "'%c' prints an ASCII character code between 0 and 127, not 233" in err.message, err.render()


# ---- int is C's 32-bit int: a result C leaves undefined is an error at its line ------------------

@pytest.mark.parametrize("source, line, col, words", [
    ("int f = 1;\nfor (int i = 1; i <= 13; i++)\n    f = f * i;", 3, 9, ["int overflow", "6227020800"]),
    ("int b = 3000000000;", 1, 9, ["3000000000 does not fit in an int", "3000000000.0"]),
    ("int m = INT_MIN;\nint k = -m;", 2, 9, ["int overflow", "2147483648"]),
    ("int m = INT_MIN;\nprintf(\"%d\\n\", m / -1);", 2, 16, ["int overflow", "2147483648"]),
    ("int i = 1e10;", 1, 9, ["cannot store 10000000000.0 in an int", "32-bit"]),
    ("int seed = 42;\nseed = seed * 1103515245 + 12345;", 2, 8, ["int overflow"]),
    ("int x = INT_MAX;\nx++;", 2, 1, ["int overflow", "2147483648"]),
    ("int x = INT_MAX;\nx += 1;", 2, 1, ["int overflow"]),
    ("int x = 2000000000;\nif (x + x > 0) printf(\"big\");", 2, 5, ["int overflow", "4000000000"]),
    ("int x = 2000000000;\ndouble d = x + x;", 2, 12, ["int overflow"]),
    ("int twice(int a) { return a + a; }\nprintf(\"%d\", twice(2000000000));", 2, 14, ["int overflow"]),
    ("int fact(int n) { if (n <= 1) return 1; return n * fact(n - 1); }\nint f = fact(13);", 1, 48, ["int overflow"]),
])
def test_an_int_result_outside_cs_32_bits_is_an_error_at_its_line(source, line, col, words):
    err = error_of(source)
    assert (err.span.line, err.span.col) == (line, col), err.render()
    for w in words:
        assert w in err.render(), err.render()


def test_an_int_range_check_adds_no_helper_call_to_a_counting_loop():
    out, _ = run("int n = 0; int i = 0; while (i < 100000) { n += i % 7; i++; } printf(\"%d\\n\", n);")
    assert out == f"{sum(i % 7 for i in range(100000))}\n"


# ---- degree trigonometry ------------------------------------------------------------------------

def test_degree_trigonometry_is_exact_at_multiples_of_90():
    for k in range(-8, 9):
        assert sind(90.0 * k) == [0.0, 1.0, 0.0, -1.0][k % 4]
        assert cosd(90.0 * k) == [1.0, 0.0, -1.0, 0.0][k % 4]
        assert tand(90.0 * k) == (0.0 if k % 2 == 0 else math.inf)
    assert abs(sind(30) - 0.5) < 1e-15 and abs(cosd(60) - 0.5) < 1e-15 and abs(tand(45) - 1) < 1e-15


def test_degree_trigonometry_of_a_non_finite_angle_is_an_error():
    err = error_of("double x = 1e308 * 10; double y = cosd(x);")
    assert "cosd(Inf) is undefined" in err.message, err.render()


# ---- nearly singular matrices: MATLAB's warning with RCOND ----------------------------------

NEARLY_SINGULAR = "matrix C = [1 1; 1 1 + 2^-52];\n"   # Octave: rcond(C) = 5.551115e-17


@pytest.mark.parametrize("line, col", [("matrix x = C^-1 * [1; 2];", 12), ("matrix x = inv(C);", 12),
                                        ("matrix x = C^-1;", 12), ("matrix x = C^-3;", 12)])
def test_a_nearly_singular_inverse_or_solve_warns_with_rcond_at_the_call(line, col):
    out, warnings = run(NEARLY_SINGULAR + line + '\nprintf("still running %d\\n", rows(x));')
    assert out == "still running 2\n"
    assert len(warnings) == 1, warnings
    first, source_line, caret = warnings[0].splitlines()
    assert first == (f"warning: prog.jc:2:{col}: the 2x2 matrix is close to singular or badly scaled, "
                     "so the result may be inaccurate (RCOND = 5.551115e-17)")
    assert line in source_line and caret.index("^") == source_line.index(line[col - 1:]), warnings[0]


def test_a_well_conditioned_or_merely_large_matrix_does_not_warn():
    out, warnings = run("matrix A = [4 -2 1; 3 6 -4; 2 1 8] * 1e10;\nmatrix x = A^-1 * [1; 2; 3];\n"
                        "matrix y = inv(eye(5) * 1e-8);\nprintf(\"%g\\n\", det(A));")
    assert warnings == [] and out


def test_a_warning_in_a_loop_is_shown_once_per_place():
    _, warnings = run(NEARLY_SINGULAR + "for (int k = 0; k < 50; k++) {\n    matrix x = inv(C);\n"
                      "    matrix y = C^-1 * [1; k];\n}")
    assert [w.split(": the")[0] for w in warnings] == ["warning: prog.jc:3:16", "warning: prog.jc:4:16"], warnings


def test_an_exactly_singular_matrix_is_still_an_error():
    err = error_of("matrix x = inv([1 2; 2 4]);")
    assert "singular" in err.message and err.span is not None


def test_the_cli_prints_the_warning_on_stderr_and_the_output_on_stdout(tmp_path):
    prog = tmp_path / "near.jc"
    prog.write_text(NEARLY_SINGULAR + 'matrix x = C^-1 * [1; 2];\nprintf("x has %d rows\\n", rows(x));\n')
    proc = jointlang("run", str(prog), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "x has 2 rows\n"
    assert proc.stderr.startswith(f"warning: {prog}:2:12: the 2x2 matrix is close to singular"), proc.stderr
    assert "RCOND = 5.551115e-17" in proc.stderr


def test_octave_reports_the_same_rcond():
    needed("octave-cli")
    proc = subprocess.run(["octave-cli", "--no-gui", "--norc", "--eval",
                           'printf("%e\\n", rcond([1 1; 1 1 + 2^-52]))'], capture_output=True, text=True, timeout=120)
    assert proc.stdout == "5.551115e-17\n", proc.stdout + proc.stderr


# ---- growth by element assignment -----------------------------------------------------------

def test_appending_reallocates_only_logarithmically_often():
    """Amortised growth: 10^4 appends allocate a new buffer about log2(10^4) times, not 10^4."""
    v = np.zeros((0, 0))
    buffers = set()
    for k in range(1, 10_001):
        v = rt.set1(v, k, float(k))
        buffers.add(id(v.base))
    assert v.shape == (1, 10_000) and v[0, -1] == 10_000.0 and v[0, 0] == 1.0
    assert len(buffers) <= 16, len(buffers)


def test_a_grown_vector_is_never_shared_with_its_copies():
    src = ("matrix grow(matrix m) {\n    m[cols(m) + 1] = 99;\n    return m;\n}\n"
           "matrix v;\nfor (int k = 1; k <= 5; k++) v[k] = k;\nmatrix w = v;\nw[6] = 60;\nv[6] = -6;\n"
           "v[8] = 8;\nmatrix g = grow(v);\nv[9] = 9;\n"
           'printf("%g %g %d %d %g %g %d %d\\n", w[6], v[6], cols(w), cols(v), v[7], g[9], cols(g), cols(v));')
    out, _ = run(src)
    assert out == "60 -6 6 9 0 99 9 9\n"


def test_growth_stays_within_the_element_limit():
    out, _ = run("matrix v;\nfor (int k = 1; k <= 100; k++) v[k] = k;\nprintf(\"%d\\n\", cols(v));",
                 limits=Limits(max_elements=100))
    assert out == "100\n"
    err = error_of("matrix v;\nfor (int k = 1; k <= 101; k++) v[k] = k;", limits=Limits(max_elements=100))
    assert "more than the limit of 100" in err.message


def test_a_row_grown_by_two_indices_and_a_column_by_one_agree_with_matlab_shapes():
    out, _ = run("matrix r, c, e;\nfor (int k = 1; k <= 4; k++) {\n    r[1,k] = k;\n    c[k,1] = k;\n}\n"
                 "e = zeros(0, 3);\ne[1,2] = 5;\n"
                 'printf("%dx%d %dx%d %dx%d %g\\n", rows(r), cols(r), rows(c), cols(c), rows(e), cols(e), e[1,2]);')
    assert out == "1x4 4x1 1x3 5\n"


# ---- fixes other parts of the language wait for (strict: they turn red when the fix lands) ----

def test_a_leading_zero_literal_is_octal_or_a_clear_error():
    try:
        out, _ = run('printf("%d\\n", 010);')
    except JointLangError as err:
        assert "8" in err.render() and "10" in err.render(), err.render()
    else:
        assert out == "8\n"


def test_a_caller_of_a_function_redefined_with_a_new_signature_gets_a_clear_error():
    interp = Interpreter(write=lambda text: None)
    cells = ["double f(double x) { return x + 1; }", "double g() { return f(1); }",
             "matrix f(int a, int b) { return zeros(a, b); }", "g();"]
    with pytest.raises(JointLangError) as info:
        for k, cell in enumerate(cells, 1):
            interp.execute(cell, f"cell{k}", cell=True)
    text = info.value.render()
    assert "problem in JointLang itself" not in text
    assert "'g'" in text and "matrix f(int a, int b)" in text, text


def test_an_error_before_start_timer_is_the_first_line_of_stderr(tmp_path):
    prog = tmp_path / "stopped.jc"
    prog.write_text("PushJointPoly(1, [0 1], 1.0);\nint zero = 0;\nint z = 1 / zero;\nStartTimer();\n")
    proc = jointlang("run", str(prog), cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.startswith(f"{prog}:3:"), proc.stderr
    assert "integer division by zero" in proc.stderr.splitlines()[0]


def test_the_vector_growth_benchmark_agrees_with_its_python_twin():
    bench = Path(__file__).resolve().parents[2] / "benchmarks" / "language"
    out, _ = run((bench / "vector_growth.jc").read_text())
    buf = io.StringIO()
    with redirect_stdout(buf):
        exec(compile((bench / "vector_growth.py").read_text(), "vector_growth.py", "exec"), {"__name__": "__main__"})
    assert out == buf.getvalue() == "50000.000000\n"


# ---- strings: C's char arrays of UTF-8 bytes -------------------------------------------------

@pytest.mark.parametrize("literal, col, words", [
    (r'"a\x"', 10, ["\\x used with no following hex digits"]),
    (r'"\x41BC"', 9, ["out of range", "\\x41\\x42\\x43"]),
    (r'"\400"', 9, ["octal escape", "out of range"]),
    (r'"\xff"', 9, ["not UTF-8 text", "0xff"]),
])
def test_an_escape_c_refuses_or_bytes_that_are_not_text_are_located_errors(literal, col, words):
    err = error_of(f"printf({literal});")
    assert err.span.line == 1 and err.span.col == col, err.render()
    for w in words:
        assert w in err.render()


def test_a_precision_that_cuts_a_character_is_an_error():
    err = error_of('printf("%.1s", "°C");')
    assert "inside a character" in err.render()


# ---- int / int in MATLAB-style code: C's rule, with a warning at the '/' -------------------------

def test_int_division_in_a_matrix_literal_keeps_cs_rule_and_warns_at_each_slash():
    out, warnings = run("matrix H = [1 1/2; 1/2 1/3];\ndisp(H);")
    assert out == "   1   0\n   0   0\n"
    heads = [w.lstrip("\n").split("\n", 1)[0] for w in warnings]
    assert [h.split(": ")[0] for h in heads] == ["warning"] * 3
    assert ["prog.jc:1:16", "prog.jc:1:21", "prog.jc:1:25"] == [h.split(": ")[1] for h in heads], heads


def test_int_division_kept_an_int_does_not_warn():
    _, warnings = run("int n = 7; int q = n / 2; int r = (n / 2) * 3; printf(\"%d %d\\n\", q, r);")
    assert warnings == []


def test_printf_of_a_matrix_with_a_fraction_for_d_is_an_error_not_octaves_silent_switch():
    err = error_of('printf("%d\\n", [1 2.5]);')
    assert "value 2 to print is 2.5" in err.render() and "'%g'" in err.render()


# ---- a run-time error inside a function names the calls that led there -------------------------

def test_a_run_time_error_in_a_function_names_each_call_with_its_arguments():
    err = error_of("double step(double x, double y) {\n    return sqrt(x - y);\n}\n"
                   "void move_to(double x, double y, int n) {\n    double s = 0;\n"
                   "    for (int i = 0; i < n; i++) s += step(x, y + i);\n}\nmove_to(30, 29, 5);\n")
    assert (err.span.line, err.span.col) == (2, 12)
    assert err.notes == ("in step(30, 31), called from prog.jc:6:38", "in move_to(30, 29, 5), called from prog.jc:8:1")
    assert err.render().endswith("note: in move_to(30, 29, 5), called from prog.jc:8:1")


def test_a_deep_recursion_error_shortens_its_chain():
    err = error_of("int down(int n) { return n == 0 ? 1 / n : down(n - 1); }\ndown(50);")
    assert len(err.notes) == 6 and "more calls" in err.notes[4]
    assert err.notes[0] == "in down(0), called from prog.jc:1:43" and err.notes[-1].endswith("prog.jc:2:1")
