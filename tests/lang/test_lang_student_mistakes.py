"""The mistakes C and MATLAB students bring: each either works as they expect, warns while the
program goes on, or fails with a message that names the construct and the JointLang way."""

import pytest
from commands import jointlang

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.lang.interpreter import Interpreter


def first_error(source: str) -> JointLangError:
    with pytest.raises(JointLangError) as info:
        Interpreter(write=lambda s: None).execute(source, "prog.jc")
    return info.value


@pytest.mark.parametrize("source, headline, caret, hint_part", [
    ("const int N = 3;\nN = 4;\n", "prog.jc:2:1: error: assignment of read-only variable 'N' (it is const)", "^",
     "remove 'const'"),
    ("double f(int);\ndouble f(double x) { return x; }\n",
     "prog.jc:1:8: error: conflicting types for 'f': declared double f(int), defined double f(double x)", "^",
     "agree with the definition"),
    ("double g(double);\n", "prog.jc:1:8: error: 'g' is declared here but never defined", "^", "no prototypes"),
    ("double f(double) { return 1; }\n", "prog.jc:1:10: error: parameter 1 of 'f' needs a name (only a prototype "
     "may leave it out)", "^^^^^^", "double x"),
    ("int i;\nfor i = 1:3\n    printf(\"x\");\nend\n",
     "prog.jc:2:1: error: 'for' needs its condition in parentheses (MATLAB's 'for x ... end' is not JointLang)",
     "^^^", "for (int i = 1; i <= 3; i++)"),
    ("double x = 1;\nif x > 0\n    x = 2;\nend\n",
     "prog.jc:2:1: error: 'if' needs its condition in parentheses (MATLAB's 'if x ... end' is not JointLang)",
     "^^", "if (x > 0) {"),
    ("int a = 1;\nint b = a << 2;\n", "prog.jc:2:11: error: JointLang has no bit shift '<<'", "^^", "2^k"),
    ("int a = 1;\nif (a ~= 2) a = 3;\n", "prog.jc:2:7: error: unexpected character '~'", "^", "'!='"),
    ("int a = 1;\nint b = ~a;\n", "prog.jc:2:9: error: unexpected character '~'", "^", "'!x'"),
    ("matrix A = eye(2);\ndouble x = A(1,2);\n", "prog.jc:2:12: error: 'A' is a variable (a matrix), not a function",
     "^", "A[1,2]"),
    ("int x = 1;\nif (x > 1) {\n    x = 2;\n} elseif (x > 0) {\n    x = 3;\n}\n",
     "prog.jc:4:3: error: 'elseif' is MATLAB's, not JointLang's", "^^^^^^", "else if"),
    ("int x = 1;\nif (x > 1) {\n    x = 2;\nend\n",
     "prog.jc:4:1: error: 'end' does not close a block in JointLang (it is MATLAB's)", "^^^", "'}'"),
    ("void f() {\n    printf(\"x\");\nend\n",
     "prog.jc:3:1: error: 'end' does not close a block in JointLang (it is MATLAB's)", "^^^", "'}'"),
    ("Matrix A = [1 2];\n", "prog.jc:1:1: error: 'Matrix' is not a type; JointLang's types are written in lower case",
     "^^^^^^", "matrix A"),
    ("Double x = 2;\n", "prog.jc:1:1: error: 'Double' is not a type; JointLang's types are written in lower case",
     "^^^^^^", "double x"),
    ("string s = 'hello';\n", "prog.jc:1:12: error: strings are written in double quotes in JointLang, not single quotes",
     "^^^^^^^", '"hello"'),
    ("int c = 'A';\n", "prog.jc:1:9: error: JointLang has no character literals like 'A'", "^^^", "65"),
    ("int x = 3;\nint y = x > 2 ? 1;\n", "prog.jc:2:15: error: '?' needs its ':' (C's cond ? a : b)",
     "^", "cond ? a : b"),
    ("for (int i = 0, i < 3, i++) {\n}\n",
     "prog.jc:1:15: error: the three parts of a 'for' are separated by ';', not ','", "^", "i = 0; i < 3; i++"),
    ("int i;\nfor (i = 0, i < 3, i++) {\n}\n",
     "prog.jc:2:11: error: the three parts of a 'for' are separated by ';', not ','", "^", "i = 0; i < 3; i++"),
])
def test_a_mistake_that_stays_unsupported_names_the_construct_and_the_jointlang_way(source, headline, caret, hint_part):
    err = first_error(source)
    lines = err.render().splitlines()
    assert lines[0] == headline
    assert lines[2].split("| ", 1)[1].strip() == caret
    assert hint_part in err.hint


def test_a_comma_inside_a_for_part_is_not_taken_for_the_mistake():
    out: list[str] = []
    Interpreter(write=out.append).execute("for (int i = max(0, 1); i < 3; i++) printf(\"%d\", i);\n", "prog.jc")
    assert "".join(out) == "12"


def test_end_may_still_name_a_variable():
    out: list[str] = []
    Interpreter(write=out.append).execute("int end = 3;\nprintf(\"%d\\n\", end);\n", "prog.jc")
    assert out == ["3\n"]


def test_c_main_with_void_parameters_runs():
    out: list[str] = []
    Interpreter(write=out.append).execute('int main(void) {\n    printf("hi\\n");\n    return 0;\n}\n', "prog.jc")
    assert out == ["hi\n"]


def test_hexadecimal_literals_are_c_ints():
    out: list[str] = []
    Interpreter(write=out.append).execute('matrix v = [0x10 0Xff];\nprintf("%d %d %g\\n", 0x1F, 0x1E / 4, v[2]);\n',
                                          "prog.jc")
    assert out == ["31 7 255\n"]


def run_warned(source: str) -> tuple[str, list[str]]:
    out: list[str] = []
    warnings: list[str] = []
    Interpreter(write=out.append, warn=warnings.append).execute(source, "prog.jc")
    return "".join(out), warnings


def test_an_assignment_used_as_a_condition_warns_and_runs():
    out, warnings = run_warned('int x = 1;\nif (x = 5) printf("x is %d\\n", x);\n')
    assert out == "x is 5\n"
    assert len(warnings) == 1
    first, line, caret, hint = warnings[0].splitlines()
    assert first == "warning: prog.jc:2:7: the condition of 'if' assigns to 'x' ('=') instead of comparing"
    assert caret.index("^") == line.index("= 5") and caret.count("^") == 1
    assert hint == "hint: to compare, write '=='"


@pytest.mark.parametrize("source, col, word", [
    ('int x = 9;\nif (x > 5);\n{ printf("always\\n"); }\n', 11, "if"),
    ('int x = 9;\nwhile (x > 50);\nprintf("always\\n");\n', 15, "while"),
    ('int x = 9;\nif (x > 5) ;\nprintf("always\\n");\n', 12, "if"),
    ('for (int i = 0; i < 3; i++);\nprintf("always\\n");\n', 28, "for"),
])
def test_a_lone_semicolon_body_warns_and_runs(source, col, word):
    out, warnings = run_warned(source)
    assert out == "always\n"
    line = 2 if word != "for" else 1
    assert [w.splitlines()[0] for w in warnings] == [
        f"warning: prog.jc:{line}:{col}: the ';' right after '{word} (...)' is its whole body, so it does nothing"]
    assert warnings[0].splitlines()[2].endswith("^")


@pytest.mark.parametrize("source", [
    "int x = 1;\nif (x == 5) x = 2;\n",
    "int x = 3;\nwhile ((x = x - 1) > 0) { }\n",
    "int x = 3;\nwhile (x > 5)\n    ;\n",
    "int i;\nfor (i = 0; i < 10; i += 3) ;\n",
    "int x = 3;\nif (x > 5) { }\n",
])
def test_intended_forms_do_not_warn(source):
    assert run_warned(source)[1] == []


def test_the_cli_prints_compile_time_warnings_on_stderr_and_runs_the_program(tmp_path):
    prog = tmp_path / "warned.jc"
    prog.write_text('int x = 1;\nif (x = 5) printf("x is %d\\n", x);\n')
    proc = jointlang("run", str(prog), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "x is 5\n"
    assert proc.stderr.startswith(f"warning: {prog}:2:7: the condition of 'if' assigns to 'x'"), proc.stderr


def test_check_shows_the_compile_time_warnings_without_running():
    out: list[str] = []
    warnings: list[str] = []
    Interpreter(write=out.append, warn=warnings.append).check('int x = 1;\nwhile (x = 0) printf("never");\n', "p.jc")
    assert out == [] and [w.splitlines()[0] for w in warnings] == [
        "warning: p.jc:2:10: the condition of 'while' assigns to 'x' ('=') instead of comparing"]
