"""Student code cannot reach Python; memory bombs and runaway recursion are clear errors."""

import pytest

from jointlang_kernel.errors import JointLangCompileError, JointLangRuntimeError
from jointlang_kernel.lang.interpreter import Interpreter, Limits


@pytest.mark.parametrize("src", [
    '__import__("os");', 'eval("1");', 'open("/etc/passwd");', "os = 1;", "double x = __builtins__;",
    "exec(1);", "int y = globals();", "int z = jg_x;", "int w = _rt_idiv(1, 1);", "int q = jb_sin(1);",
])
def test_python_names_are_just_undeclared_jointlang_names(src):
    with pytest.raises(JointLangCompileError) as info:
        Interpreter().execute(src)
    assert "not declared" in info.value.message or "not a function" in info.value.message


def test_compiled_code_has_no_python_builtins():
    it = Interpreter()
    it.execute("int x = 1;")
    assert it._globals["__builtins__"] == {}


def test_a_variable_named_like_a_python_builtin_is_an_ordinary_variable(run):
    assert run('int len = 3; int print = 4; double open = 0.5; printf("%d %d %g", len, print, open);') == "3 4 0.5"


def test_memory_bomb_is_refused_before_allocating(run):
    err = run.error("matrix A = zeros(100000, 100000);")
    assert isinstance(err, JointLangRuntimeError)
    assert err.message.startswith("a 100000x100000 matrix has 10000000000 elements, more than the limit of")


def test_growth_and_concatenation_respect_the_element_limit():
    it = Interpreter(limits=Limits(max_elements=100))
    with pytest.raises(JointLangRuntimeError, match="more than the limit of 100"):
        it.execute("matrix v; v[101] = 1;")
    with pytest.raises(JointLangRuntimeError, match="more than the limit of 100"):
        it.execute("matrix A = ones(10, 10); matrix B = [A A];")
    with pytest.raises(JointLangRuntimeError, match="more than the limit of 100"):
        it.execute("matrix E = eye(11);")


def test_infinite_recursion_is_a_clear_error_and_the_interpreter_survives():
    it = Interpreter(write=lambda s: None, limits=Limits(max_depth=200))
    with pytest.raises(JointLangRuntimeError) as info:
        it.execute("int down(int n) { return down(n + 1) + 1; }\ndown(0);")
    assert info.value.message == "too many nested function calls (the limit is 200)"
    assert info.value.span.line == 1
    it.execute("int ok(int n) { if (n == 0) return 0; return ok(n - 1); } ok(150);")


def test_recursion_within_the_documented_depth_works():
    out: list[str] = []
    Interpreter(write=out.append).execute('int d(int n) { if (n == 0) return 0; return 1 + d(n - 1); } printf("%d", d(790));')
    assert out == ["790"]


def test_absurdly_deep_nesting_is_a_clear_error_not_a_crash():
    src = "int x = " + "(1 + " * 3000 + "1" + ")" * 3000 + ";"
    with pytest.raises(JointLangCompileError) as info:
        Interpreter().execute(src)
    assert info.value.message == "the program is nested too deeply to compile"


def test_unexpected_python_failure_in_a_builtin_is_still_a_jointlang_error():
    from jointlang_kernel.lang.builtins import Builtin
    from jointlang_kernel.lang.types import Type

    def broken():
        raise RuntimeError("internal detail")
    it = Interpreter({"Broken": Builtin("Broken", (), Type.VOID, "Fails.", broken)})
    with pytest.raises(JointLangRuntimeError) as info:
        it.execute("\nBroken();")
    assert "internal detail" not in info.value.render()
    assert info.value.span.line == 2
