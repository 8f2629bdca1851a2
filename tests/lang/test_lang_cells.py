"""Notebook cells: a persistent environment, re-declaration, result values, completeness."""

import numpy as np
import pytest

from jointlang_kernel.errors import JointLangCompileError, JointLangRuntimeError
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
    assert {"int", "double", "string", "matrix", "void", "if", "else", "while", "do", "for", "break", "continue",
            "return", "const"} == set(KEYWORDS)


class Notebook:
    """Cells run one after another in one interpreter, as a kernel runs them."""

    def __init__(self):
        self.out: list[str] = []
        self.warnings: list[str] = []
        self.interp = Interpreter(write=self.out.append, warn=self.warnings.append)
        self.count = 0

    def run(self, source: str) -> str:
        self.count += 1
        self.out.clear()
        self.interp.execute(source, f"cell{self.count}", cell=True)
        return "".join(self.out)


def test_a_caller_that_still_fits_a_redefined_function_follows_its_new_signature():
    nb = Notebook()
    nb.run("double f(double x) { return x / 2; }")
    nb.run("double g() { return f(3); }")
    assert nb.run('printf("%g\\n", g());') == "1.5\n"
    nb.run("double f(int n) { return n / 2; }")          # int division now: g's 3 is passed as an int
    assert nb.run('printf("%g\\n", g());') == "1\n"
    assert nb.warnings == []


def test_a_caller_that_no_longer_fits_fails_when_called_naming_itself_its_cell_and_the_new_signature():
    nb = Notebook()
    nb.run("double f(double x) { return x + 1; }")
    nb.run("double g() { return f(1); }")
    nb.run("double other() { return 5; }")
    nb.run("matrix f(int a, int b) { return zeros(a, b); }")
    assert len(nb.warnings) == 1 and nb.warnings[0].startswith("warning: 'g' (defined in cell2) no longer fits")
    assert nb.run('printf("%g\\n", other());') == "5\n"
    with pytest.raises(JointLangRuntimeError) as info:
        nb.run("double y = g();")
    err = info.value
    assert err.headline() == ("cell6:1:12: error: 'g' (defined in cell2) no longer fits what it uses: "
                              "'f' is now matrix f(int a, int b)")
    assert err.hint == ("at cell2:1:21: 'f' takes 2 arguments, but 1 were given; "
                        "change 'g' to fit, and run its cell again")
    nb.run("double f(double x) { return x * 3; }")          # the old shape back: g fits again
    assert nb.run('printf("%g\\n", g());') == "3\n"


def test_a_caller_fixed_in_its_own_cell_works_again():
    nb = Notebook()
    nb.run("double f(double x) { return x + 1; }")
    nb.run("double g() { return f(1); }")
    nb.run("double f(double x, double y) { return x + y; }")
    nb.run("double g() { return f(1, 2); }")
    assert nb.run('printf("%g\\n", g());') == "3\n"


def test_a_global_redeclared_with_a_new_type_rechecks_the_functions_that_use_it():
    nb = Notebook()
    nb.run("double scale = 2;")
    nb.run("double twice(double x) { return scale * x; }")
    nb.run("int scale = 3;")
    assert nb.run('printf("%g\\n", twice(1.5));') == "4.5\n"
    nb.run('string scale = "big";')
    with pytest.raises(JointLangRuntimeError) as info:
        nb.run("twice(1);")
    assert info.value.message == ("'twice' (defined in cell2) no longer fits what it uses: "
                                  "'scale' is now a string variable")
    assert "'*' cannot be used with a string" in info.value.hint


def test_an_undeclared_name_in_a_cell_says_another_cell_may_have_to_run_first():
    from jointlang_kernel.errors import JointLangError
    from jointlang_kernel.lang.interpreter import Interpreter
    with pytest.raises(JointLangError) as info:
        Interpreter(write=lambda s: None).execute("A[1] = 2;", "In[3]", cell=True)
    assert info.value.notes == ("in a notebook, a variable another cell declares exists only once that cell has "
                                "run: if a cell declares 'A', run it first",)
    with pytest.raises(JointLangError) as info:
        Interpreter(write=lambda s: None).execute("A[1] = 2;", "prog.jc")
    assert info.value.notes == ()
