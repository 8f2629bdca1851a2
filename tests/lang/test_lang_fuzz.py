"""Whatever a student types, the answer is a JointLang error or a result, never a Python exception."""

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.lang.interpreter import Interpreter, Limits
from jointlang_kernel.lang.parser import completeness

pytestmark = [pytest.mark.slow, pytest.mark.fuzz]

TOKENS = ["int", "double", "matrix", "string", "void", "x", "y", "A", "f", "(", ")", "[", "]", "{", "}", ";", ",",
          "=", "+", "-", "*", "/", "%", "^", "'", "!", "<", "==", "&&", "||", "++", "+=", "1", "0", "2.5", ".5",
          '"s"', "if", "else", "return", "break", "printf", "disp", "zeros", "inv", "\n", " ", "//c\n", "/*", "*/",
          '"%d"', "A[1,2]", "x = 1;", "int x = 2;", "matrix A = [1 2; 3 4];", "f(x)", "int f(int n) { return n; }"]
# no loops: every generated program terminates
RUNNABLE = [t for t in TOKENS if t not in ("while", "for")]

source = st.lists(st.sampled_from(TOKENS), max_size=25).map(" ".join)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(source)
def test_any_input_compiles_or_gives_a_jointlang_error(src):
    try:
        Interpreter().check(src)
    except JointLangError as err:
        assert err.render().startswith("<cell>")


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(RUNNABLE), max_size=25).map(" ".join))
def test_any_program_runs_or_gives_a_jointlang_error(src):
    it = Interpreter(write=lambda s: None, limits=Limits(max_elements=10_000, max_depth=50))
    try:
        it.execute(src, cell=True)
    except JointLangError as err:
        assert err.message


@settings(max_examples=300, deadline=None)
@given(source)
def test_completeness_always_answers(src):
    status, indent = completeness(src)
    assert status in ("complete", "incomplete", "invalid") and set(indent) <= {" "}
