"""Notebook cells: a persistent environment, re-declaration, result values, completeness."""

import numpy as np
import pytest

from jointlang_kernel.errors import JointLangCompileError
from jointlang_kernel.lang.interpreter import Interpreter
from jointlang_kernel.lang.keywords import KEYWORDS
from jointlang_kernel.lang.parser import completeness
from jointlang_kernel.lang.types import Type


def test_variables_and_functions_persist_between_cells():
    out: list[str] = []
    it = Interpreter(write=out.append)
    it.execute("int n = 4;", cell=True)
    it.execute("int sq(int x) { return x * x; }", cell=True)
    it.execute('printf("%d", sq(n));', cell=True)
    assert out == ["16"]


def test_redeclaration_in_a_later_cell_replaces_the_earlier_one():
    it = Interpreter(write=lambda s: None)
    it.execute("int x = 1; int f() { return 1; }", cell=True)
    it.execute("matrix x = [1 2]; int f() { return 2; }", cell=True)
    r = it.execute("f()", cell=True)
    assert r.value == 2 and r.type is Type.INT
    assert [v.type for v in it.variables() if v.name == "x"] == [Type.MATRIX]


def test_redeclaration_within_one_source_follows_c():
    it = Interpreter()
    with pytest.raises(JointLangCompileError):
        it.execute("int x = 1; int x = 2;", cell=True)


def test_outside_cells_a_second_program_cannot_redeclare():
    it = Interpreter()
    it.execute("int x = 1;")
    with pytest.raises(JointLangCompileError, match="already declared"):
        it.execute("int x = 2;")


def test_last_bare_expression_is_the_cell_value():
    it = Interpreter()
    it.execute("matrix A = [1 2; 3 4];", cell=True)
    r = it.execute("A'", cell=True)
    assert r.type is Type.MATRIX
    np.testing.assert_array_equal(r.value, [[1, 3], [2, 4]])
    assert it.execute("1 < 2", cell=True).value == 1
    assert it.execute("A[1,1] = 5;", cell=True).value is None


def test_bare_expression_without_semicolon_is_an_error_outside_cells():
    with pytest.raises(Exception, match="missing ';'"):
        Interpreter().execute("1 + 2")


def test_variables_and_functions_listing():
    it = Interpreter()
    it.execute("double speed = 2.5; matrix c = [1; 2]; double area(double r) { return pi * r * r; }")
    assert [(v.name, v.type, v.value) for v in it.variables() if v.name == "speed"] == [("speed", Type.DOUBLE, 2.5)]
    (f,) = it.functions()
    assert (f.name, f.returns, f.signature) == ("area", Type.DOUBLE, "double area(double r)")
    assert [(p.name, p.type) for p in f.params] == [("r", Type.DOUBLE)]


def test_reset_forgets_everything():
    it = Interpreter()
    it.execute("int x = 1;")
    it.reset()
    assert it.variables() == [] and it.functions() == []


def test_check_compiles_without_running_or_changing_state():
    out: list[str] = []
    it = Interpreter(write=out.append)
    it.check('int x = 1; printf("no");')
    assert out == [] and it.variables() == []


@pytest.mark.parametrize("src, status", [
    ("int x = 1;", "complete"), ("void f() {", "incomplete"), ("matrix A = [1 2", "incomplete"),
    ("/* comment", "incomplete"), ("if (x > 1)", "incomplete"), ("int x = 1 +", "incomplete"),
    ("int x = 1 )", "invalid"), ('printf("x);', "incomplete"), ("int x = (1];", "invalid"), ("int int;", "invalid"), ("1 + 2", "complete"),
    ("x = A \\", "incomplete"), ("x = A .*", "incomplete"), ("x = A .^", "incomplete"), ("x = (int)", "incomplete"),
    ("int x = 010;", "invalid"), ("A \\ b", "complete"),
])
def test_completeness_for_console_input(src, status):
    assert completeness(src)[0] == status


def test_completeness_indents_inside_open_blocks():
    assert completeness("void f() {\n  if (1) {") == ("incomplete", "        ")


def test_keywords_are_the_reserved_words():
    assert {"int", "double", "string", "matrix", "void", "if", "else", "while", "for", "break", "continue",
            "return"} == set(KEYWORDS)
