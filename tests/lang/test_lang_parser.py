"""Syntax: MATLAB's bracket whitespace rule, precedence, literals, comments, positions."""

import pytest

from jointlang_kernel.lang import nodes as N
from jointlang_kernel.lang.parser import parse, prepare


def disp(run, expr: str) -> str:
    return run(f"disp({expr});").strip()


@pytest.mark.parametrize("literal, shape", [
    ("[1 -2]", (1, 2)), ("[1 - 2]", (1, 1)), ("[1-2]", (1, 1)), ("[1 , -2]", (1, 2)),
    ("[1 2; 3 4]", (2, 2)), ("[1 2\n 3 4]", (2, 2)), ("[1; 2; 3]", (3, 1)), ("[]", (0, 0)),
    ("[1 +2]", (1, 2)), ("[1 + 2]", (1, 1)), ("[(1 -2)]", (1, 1)), ("[1 2;]", (1, 2)),
    ("[1 .5]", (1, 2)), ("[sin(0) 1]", (1, 2)),
])
def test_matrix_literal_whitespace_rule_decides_element_count(run, literal, shape):
    out = run(f"matrix A = {literal}; printf(\"%d %d\", rows(A), cols(A));")
    assert out == f"{shape[0]} {shape[1]}"


def test_transpose_inside_brackets_is_postfix_not_a_string(run):
    out = run("matrix a = [1; 2]; matrix b = [3; 4]; matrix M = [a' b']; printf(\"%d %d\", rows(M), cols(M));")
    assert out == "1 4"


def test_index_brackets_ignore_the_whitespace_rule(run):
    out = run("matrix A = [1 2 3; 4 5 6]; int i = 2; printf(\"%g\", A[i -1, i +1]);")
    assert out == "3"


def test_prepare_keeps_every_offset():
    src = "A = [1 -2 // c\n 3 4]; /* x\ny */ b = 1;"
    assert len(prepare(src).text) == len(src)


@pytest.mark.parametrize("expr, value", [
    ("-2^2", "-4"), ("2^3^2", "64"), ("2^-2", "0.2500"), ("2 + 3 * 4", "14"), ("(2 + 3) * 4", "20"),
    ("10 - 4 - 3", "3"), ("1 < 2 == 1", "1"), ("!0 + 1", "2"), ("-3 * -2", "6"),
    ("1 || 0 && 0", "1"), ("7 - -2^2", "11"),
])
def test_precedence_follows_c_with_matlab_power(run, expr, value):
    assert disp(run, expr) == value


def test_power_binds_looser_than_postfix_and_sign_after_caret_belongs_to_exponent(run):
    out = run("matrix A = [2 0; 0 4]; disp(A^-1); matrix B = [1 2; 3 4]; disp(B'^2);")
    assert out.split() == ["0.5000", "0", "0", "0.2500", "7", "15", "10", "22"]


@pytest.mark.parametrize("text, value", [("42", 42), ("3.5", 3.5), ("1e-3", 1e-3), (".5", 0.5), ("2.", 2.0)])
def test_number_literals(text, value):
    prog = parse(f"x = {text};")
    num = prog.items[0].expr.value
    assert isinstance(num, N.Num) and num.value == value and type(num.value) is type(value)


def test_string_escapes_are_c_escapes(run):
    assert run(r'printf("a\tb\\c\"d\n\x41\101");') == 'a\tb\\c"d\nAA'


def test_comments_are_ignored_everywhere(run):
    src = "// line\nint x = /* inline */ 2; /* multi\nline */ printf(\"%d\", x); // end"
    assert run(src) == "2"


def test_spans_are_one_based_and_point_at_the_construct():
    prog = parse("int x;\n  x = 3 + y;")
    stmt = prog.items[1]
    assign = stmt.expr
    assert (assign.span.line, assign.span.col) == (2, 3)
    y = assign.value.right
    assert (y.span.line, y.span.col, y.span.end_col) == (2, 11, 12)


def test_else_if_chains_parse(run):
    src = "int x = 5; if (x < 3) printf(\"a\"); else if (x < 6) printf(\"b\"); else printf(\"c\");"
    assert run(src) == "b"


def test_dangling_else_binds_to_nearest_if(run):
    assert run("if (1) if (0) printf(\"a\"); else printf(\"b\");") == "b"


def test_parser_table_cache_lives_in_the_user_cache_dir_or_is_skipped(tmp_path, monkeypatch):
    from jointlang_kernel.lang.parser import _cache_file

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert _cache_file().startswith(str(tmp_path / "jointlang"))
    blocked = tmp_path / "file"
    blocked.write_text("not a directory")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocked))
    assert _cache_file() is False
