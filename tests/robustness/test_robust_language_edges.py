"""Edge values the fuzzers reach: non-finite numbers in the math built-ins, ints with thousands of
digits, printf conversions that ask for a gigabyte, overflowing matrix arithmetic.  Each gives a
clear JointLang error (or a result) -- never the interpreter's "problem in JointLang itself"
fallback, and never a Python warning on stderr."""

from __future__ import annotations

import warnings

import pytest

from jointlang_kernel.errors import JointLangError, JointLangRuntimeError
from jointlang_kernel.lang.display import format_value
from jointlang_kernel.lang.interpreter import Interpreter
from jointlang_kernel.lang.types import Type

INF = "(1.0e300 * 1.0e300)"
NAN = f"({INF} - {INF})"
BIG = "int big = 1; int i; for (i = 0; i < 5000; i++) { big = big * 10; }"


def outcome(source: str) -> tuple[str, str]:
    """("ok", printed) or (error class, message) of a program run in a fresh interpreter."""
    out: list[str] = []
    try:
        Interpreter(write=out.append).execute(source, "prog.jc", cell=True)
    except JointLangError as err:
        assert "problem in JointLang itself" not in (err.hint or ""), err.render()
        assert err.span is not None, err.render()
        return type(err).__name__, err.message
    return "ok", "".join(out)


@pytest.mark.parametrize("call", [f"floor({NAN})", f"ceil({NAN})", f"round({NAN})", f"sin({INF})",
                                  f"cos({INF})", f"tan({INF})", f"fmod({INF}, 2.0)", f"ceil({INF})",
                                  f"round({INF})", f"floor(-{INF})", f"sind({INF})", f"cosd(-{INF})",
                                  f"tand({NAN})", f"norm([{NAN} 1; 1 1])", f"norm([{INF} 1; 1 1])",
                                  f"det([{NAN} 1; 1 1])", f"inv([{INF} 1; 1 1])"])
def test_math_builtins_on_non_finite_values_answer_clearly(call):
    kind, text = outcome(f"{'matrix' if call.startswith('inv') else 'double'} r = {call};")
    if kind != "ok":
        assert kind == "JointLangRuntimeError"
        assert call.split("(")[0] in text or "number" in text or "singular" in text, text


@pytest.mark.parametrize("use", [' printf("%d\\n", big);', " disp(big);"])
def test_an_int_growing_past_cs_32_bits_stops_at_the_overflowing_line(use):
    """C's int is 32 bits: 10^10 in an int is an error at the product, never a wider int."""
    kind, text = outcome(BIG + use)
    assert kind == "JointLangRuntimeError" and "10000000000 does not fit in C's 32-bit int" in text, text


def test_a_cell_result_past_cs_32_bits_is_a_located_error():
    with pytest.raises(JointLangRuntimeError) as caught:
        Interpreter(write=lambda s: None).execute(BIG + " big", cell=True)
    assert "32-bit int" in caught.value.message and caught.value.span is not None


@pytest.mark.parametrize("fmt", ["%1000000000d", "%.1000000000f", "%999999999s", "%-100000000e"])
def test_printf_refuses_a_gigantic_width_or_precision(fmt):
    arg = {"d": "1", "f": "1.5", "s": '"x"', "e": "2.5"}[fmt[-1]]
    kind, text = outcome(f'printf("{fmt}", {arg});')
    assert kind in ("JointLangCompileError", "JointLangRuntimeError"), (kind, len(text))
    assert "width" in text or "precision" in text
    # a format in a variable is only known when the program runs
    kind, text = outcome(f'string f = "{fmt}"; printf(f, {arg});')
    assert kind == "JointLangRuntimeError", (kind, len(text))
    assert "width" in text or "precision" in text


def test_printf_keeps_ordinary_widths():
    assert outcome('printf("[%8.3f|%-5d|%05d]", 3.14159, 42, 7);') == ("ok", "[   3.142|42   |00007]")


def test_an_outer_product_past_the_element_limit_is_refused_before_allocating():
    kind, text = outcome("matrix a = ones(3000, 1); matrix b = a * a';")   # 9 million elements: allowed
    assert kind == "ok"
    it = Interpreter(write=lambda s: None)
    from jointlang_kernel.lang.limits import Limits

    it.limits = Limits(max_elements=1_000_000)
    with pytest.raises(JointLangRuntimeError, match="more than the limit of 1000000"):
        it.execute("matrix a = ones(5000, 1); matrix b = a * a';")


def test_int_arithmetic_near_cs_limits_is_exact_and_past_them_an_error():
    assert outcome('int x = 2147483647; x = x % 1000007 * 2; printf("%d", x);') == ("ok", str(2147483647 % 1000007 * 2))
    kind, text = outcome('int x = 2147483647; x = x * x; printf("%d", x);')
    assert kind == "JointLangRuntimeError" and "32-bit int" in text, text


@pytest.mark.parametrize("program", [
    "matrix A = [1 2; 3 4]; A = A^1000000000;",
    "matrix A = [1.0e308 1.0e308] * 10;",
    "matrix A = [1.0e308 1] + [1.0e308 1];",
    "matrix A = [1.0e308; 1] * [1.0e308 1];",
    f"matrix A = [{INF} 1]; A = A - A;",
    "matrix A = [1.0e308 0; 0 1.0e308]; double d = det(A);",
    "matrix A = [1 2; 3 4] / 1.0e-320;",
])
def test_overflowing_matrix_arithmetic_shows_no_python_warning(program):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        outcome(program)
    assert not caught, [str(w.message) for w in caught]


def test_an_int_value_shown_by_format_value_is_its_digits():
    assert format_value(12345678901234567890, Type.INT) == "12345678901234567890"
    assert format_value(-(10 ** 4400) * 123456, Type.INT) in ("-123456" + "0" * 4400, "-1.2345e+4405")


def _caret_char(err: JointLangError) -> str:
    """The character of the shown source line that the caret points at."""
    text, caret = err.render().splitlines()[1:3]
    at = caret.index("^")
    return text[at] if at < len(text) else ""


@pytest.mark.parametrize("source", ["int x = 1;\n\tint y = ;\n", "void main() {\n\t\tdouble d = 1 +* 2;\n}\n",
                                    "int x = 1;\x0cint y = ;\n"])
def test_the_caret_points_at_the_error_on_lines_with_tabs_and_form_feeds(source):
    with pytest.raises(JointLangError) as info:
        Interpreter(write=lambda s: None).execute(source, "prog.jc", cell=True)
    err = info.value
    line = source.split("\n")[err.span.line - 1]
    assert _caret_char(err) == line[err.span.col - 1]


def test_the_caret_points_at_the_error_on_lines_with_spaces():
    with pytest.raises(JointLangError) as info:
        Interpreter(write=lambda s: None).execute("int x = 1;\n    int y = ;\n", "prog.jc", cell=True)
    assert _caret_char(info.value) == ";"
