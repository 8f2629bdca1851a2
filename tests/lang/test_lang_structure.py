"""One source for each fact: walkers cover every node type, built-ins and constants are declared
once and every reader (checker, compiler, help) takes them from there.
(The floors and import circles of the whole package: tests/test_floors.py.)"""

import pytest

from jointlang_kernel.errors import JointLangCompileError
from jointlang_kernel.lang import builtins as B
from jointlang_kernel.lang import nodes as N
from jointlang_kernel.lang.checker import Checker
from jointlang_kernel.lang.compiler import Compiler
from jointlang_kernel.lang.interpreter import Interpreter
from jointlang_kernel.lang.types import Type


def run(source: str) -> str:
    out: list[str] = []
    Interpreter(write=out.append).execute(source, "t.jc")
    return "".join(out)


def test_a_walker_without_a_method_for_some_node_type_cannot_be_made():
    with pytest.raises(TypeError, match="has no visit_ method for .*While"):
        class Partial(N.NodeVisitor, covers=(N.Stmt,)):
            visit_Block = visit_Break = visit_Continue = visit_Empty = visit_ExprStmt = Checker.visit_Block
            visit_For = visit_If = visit_Return = visit_VarDecl = Checker.visit_Block


def test_a_visit_method_must_name_a_node_type():
    with pytest.raises(TypeError, match="visit_Whille name no node type"):
        class Misspelt(N.NodeVisitor):
            def visit_Whille(self, node):
                return node


def test_checker_and_compiler_cover_every_statement_and_expression():
    statements_and_expressions = set(N._leaves(N.Stmt)) | set(N._leaves(N.Expr))
    assert statements_and_expressions <= set(Checker._visitors)
    assert statements_and_expressions <= set(Compiler._visitors)


def test_constants_come_from_the_one_table(monkeypatch):
    monkeypatch.setitem(B.CONSTANTS, "tau", B.Constant("tau", Type.DOUBLE, 6.25, "A test constant."))
    assert run('printf("%.2f %.4f\\n", tau, pi);') == "6.25 3.1416\n"


def test_the_special_forms_have_their_signature_in_the_table():
    table = B.STANDARD_BUILTINS
    assert table["printf"].signature == "void printf(string format, ...)"
    assert table["disp"].signature == "void disp(value)"
    assert table["assert"].signature == "void assert(int condition, [string message])"


def test_a_wrong_call_shows_the_signature_from_the_table():
    with pytest.raises(JointLangCompileError) as info:
        run("double x = atan2(1);")
    assert info.value.hint == "'atan2' is double atan2(double y, double x)"
    with pytest.raises(JointLangCompileError) as info:
        run("double f(double x, int n) { return x * n; }\ndouble y = f(1);")
    assert info.value.hint == "'f' is double f(double x, int n)"


@pytest.mark.parametrize("source, message", [
    ("matrix A = zeros(2, 2);\ndouble x = (A[1,1] = 3);", "an element assignment cannot be used inside an expression"),
    ("matrix A = zeros(2, 2);\ndouble x = A[1,1]++;", "'++' on a matrix element cannot be used inside an expression"),
    ("matrix A = zeros(2, 2);\nprintf(\"%f\\n\", A[2,2] += 1);", "an element assignment cannot be used inside an expression"),
])
def test_an_element_assignment_inside_an_expression_is_the_checkers_error(source, message):
    with pytest.raises(JointLangCompileError) as info:
        Interpreter().check(source, "t.jc")
    assert info.value.message == message


def test_element_assignments_as_statements_and_for_steps_still_work():
    source = ("matrix A = zeros(1, 3);\nint k = 0;\nfor (A[1,1] = 1; k < 2; A[1,2]++) { k++; }\n"
              "A[1,3] = 30; A[1,3] += 5; A[1,1]--;\nprintf(\"%g %g %g\\n\", A[1,1], A[1,2], A[1,3]);")
    assert run(source) == "0 2 35\n"
