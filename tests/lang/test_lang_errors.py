"""Errors are a feature: every error names LINE:COL, shows the line with a caret, says what is
wrong in one sentence, and hints where it can."""

import pytest

from jointlang_kernel.errors import JointLangCompileError, JointLangRuntimeError, JointLangSyntaxError
from jointlang_kernel.lang.builtins import Builtin, Param
from jointlang_kernel.lang.interpreter import Interpreter
from jointlang_kernel.lang.types import Type


def test_missing_semicolon_is_reported_at_the_end_of_the_previous_line(run):
    err = run.error("int x = 3\nint y = 4;")
    assert isinstance(err, JointLangSyntaxError)
    assert err.render().splitlines() == [
        "prog.jc:1:10: error: missing ';' at the end of the statement",
        "    1 | int x = 3",
        "      |          ^",
    ]


def test_missing_semicolon_before_closing_brace(run):
    err = run.error("void main() {\n    printf(\"hi\")\n}")
    assert err.headline() == "prog.jc:2:17: error: missing ';' at the end of the statement"


def test_unclosed_brace_points_at_the_opening_brace(run):
    err = run.error("void main() {\n    if (1) {\n        printf(\"x\");\n}\n")
    assert err.headline() == "prog.jc:1:13: error: this '{' is never closed"
    assert err.hint == "add '}' to close the block"


def test_mismatched_bracket_names_the_opener(run):
    err = run.error("int x = (1 + 2];")
    assert err.headline() == "prog.jc:1:15: error: ']' does not match the '(' opened at line 1, column 9"


def test_expected_tokens_are_listed_in_words(run):
    err = run.error("int x = ;")
    assert err.message == "unexpected ';'; expected an expression"
    err = run.error("int = 3;")
    assert err.message == "unexpected '='; expected a name"
    assert "NAME" not in err.render() and "SEMICOLON" not in err.render()


def test_unclosed_string_and_comment(run):
    assert run.error('printf("hi);').message == "string is not closed on this line"
    assert run.error("int x; /* never closed").message == "comment '/*' is never closed"


def test_c_words_that_are_not_jointlang_get_a_replacement_hint(run):
    err = run.error("float x = 1;")
    assert err.message == "'float' is not part of JointLang" and err.hint == "use 'double' for real numbers"
    assert run.error("#include <stdio.h>").hint.startswith("JointLang has no preprocessor")


def test_undeclared_name_hint_suggests_a_declaration(run):
    err = run.error("x = 2.5;")
    assert isinstance(err, JointLangCompileError)
    assert err.message == "'x' is not declared"
    assert err.hint == "declare it first, e.g. 'double x;'"
    assert run.error("A = [1 2];").hint == "declare it first, e.g. 'matrix A;'"


def test_misspelled_names_get_did_you_mean(run):
    assert run.error("double total = 1; printf(\"%g\", totl);").hint == "did you mean 'total'?"
    assert run.error("double x = sqrtt(2);").hint == "did you mean 'sqrt'?"


def test_a_matrix_indexed_with_parentheses_gets_the_bracket_form_as_hint(run):
    err = run.error("matrix v = [1; 2; 3];\ndouble x = v(k + 1, 1);")
    assert err.message == "'v' is a variable (a matrix), not a function"
    assert err.hint == "index a matrix with square brackets, as in v[k + 1, 1] (indices start at 1)"


def test_misspelled_robot_builtin_gets_did_you_mean():
    push = Builtin("PushJointPoly", (Param("joint", Type.INT), Param("c", Type.MATRIX), Param("duration", Type.DOUBLE)),
                   Type.VOID, "Queues a velocity polynomial for a joint.", lambda j, c, d: None)
    it = Interpreter({"PushJointPoly": push})
    with pytest.raises(JointLangCompileError) as info:
        it.execute("PushJointPolly(1, [0; 1], 2.0);")
    assert info.value.hint == "did you mean 'PushJointPoly'?"


@pytest.mark.parametrize("src, message", [
    ("int f(int n) { if (n > 0) return 1; }", "function 'f' can reach its end without returning an int"),
    ("double g() { }", "function 'g' can reach its end without returning a double"),
    ("int f() { return; }", "function 'f' must return an int"),
    ("void f() { return 1; }", "void function 'f' cannot return a value"),
    ("matrix f() { return 1; }", "function 'f' must return a matrix, but this is an int"),
    ("int main2() { return 0; } undefined_fn(2);", "'undefined_fn' is not a function or built-in"),
    ("int f(int a) { return a; } int y = f();", "'f' takes 1 argument, but 0 were given"),
    ("int f(int a) { return a; } int y = f(\"s\");", "argument 1 of 'f' (a) must be an int, but this is a string"),
    ("void f() {} int y = f();", "'f' returns nothing (void), so its result cannot be used"),
    ("int x; int x;", "'x' is already declared at line 2"),
    ("void f() {} void f() {}", "function 'f' is already defined at line 2"),
    ("int sin = 2;", "'sin' is a built-in function and cannot be used as a variable name"),
    ("break;", "'break' can only be used inside a loop"),
    ("return 1;", "'return' can only be used inside a function"),
    ("void x;", "a variable cannot be void"),
    ("int x = sin;", "'sin' is a function; call it with parentheses, e.g. sin(...)"),
    ("pi = 3;", "'pi' is a constant and cannot be changed"),
    ("double d = 1.5 % 2;", "'%' needs two ints"),
    ("string s = \"a\" + \"b\";", "'+' cannot be used with a string"),
    ("void main(int argc) {}", "main() must not take parameters"),
])
def test_programs_with_these_mistakes_are_rejected_before_they_run(src, message):
    out: list[str] = []
    with pytest.raises(JointLangCompileError) as info:
        Interpreter(write=out.append).execute('printf("ran");\n' + src)
    assert info.value.message == message
    assert info.value.span.line == 2
    assert out == []


def test_runtime_error_inside_a_function_points_at_the_failing_construct(run):
    src = "double at(matrix v, int k) {\n    return v[k];\n}\nmatrix v = [1 2 3];\nprintf(\"%g\", at(v, 7));"
    err = run.error(src)
    assert isinstance(err, JointLangRuntimeError)
    assert err.render().splitlines() == [
        "prog.jc:2:12: error: index 7 is out of range for a 1x3 matrix (valid: 1 to 3)",
        "    2 |     return v[k];",
        "      |            ^^^^",
        "note: in at(a 1x3 matrix, 7), called from prog.jc:5:14",
    ]


def test_effects_before_a_runtime_error_are_kept():
    out: list[str] = []
    it = Interpreter(write=out.append)
    with pytest.raises(JointLangRuntimeError):
        it.execute('int done = 1; printf("before\\n"); int bad = 1 / 0; done = 2;')
    assert out == ["before\n"]
    assert {v.name: v.value for v in it.variables()}["done"] == 1


def test_builtin_errors_are_located_at_the_call(run):
    err = run.error("double a = 1;\ndouble b = acos(2) + a;")
    assert err.message == "acos(2) is undefined: the arc cosine needs a value between -1 and 1"
    assert (err.span.line, err.span.col) == (2, 12)


def test_division_by_zero_is_a_clear_error(run):
    assert run.error("double z = 0; double q = 1 / z;").message == "division by zero"
    assert run.error("int z = 0; int q = 5 % z;").message == "integer remainder by zero ('%' with 0 on the right)"


def test_no_error_text_mentions_python(run):
    for src in ["int x = 1 / 0;", "matrix A = [1 2]; double d = A[9];", "int f(int n) { return f(n); } f(1);",
                "int x = ;", "y = 1;", "double d = log(0);"]:
        text = run.error(src).render()
        assert "Traceback" not in text and "Python" not in text and "jv_" not in text and "_rt_" not in text


@pytest.mark.parametrize("source, line, col", [
    ("int x = 1; % set x\n", 1, 12),
    ("% a MATLAB comment\nint x = 1;\n", 1, 1),
    ("void main() {\n    % nothing yet\n}\n", 2, 5),
])
def test_a_matlab_comment_is_named_and_the_jointlang_way_given(source, line, col):
    with pytest.raises(JointLangSyntaxError) as info:
        Interpreter().check(source, "t.jc")
    err = info.value
    assert err.message == "'%' does not start a comment in JointLang"
    assert (err.span.line, err.span.col) == (line, col)
    assert err.hint.startswith("JointLang comments start with '//'")


def test_a_percent_comment_after_code_gets_the_comment_hint():
    with pytest.raises(JointLangSyntaxError) as info:
        Interpreter().check("int x = 1 % set x\n;\n", "t.jc")
    assert "comments start with '//'" in info.value.hint


def test_the_remainder_operator_gets_no_comment_hint():
    with pytest.raises(JointLangSyntaxError) as info:
        Interpreter().check('int n = 5 % 3;\nprintf("%d", n n);\n', "t.jc")
    assert info.value.hint is None or "comment" not in info.value.hint
    assert Interpreter().check("int n = 5 % 3;\n", "t.jc") is None
