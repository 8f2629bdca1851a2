"""Differential test: a generated scalar program prints exactly what its Python translation prints.

The translation (tests/robustness/fuzzgen.py) is written by the test with C's rules spelled out
independently of the interpreter: truncating int division, the remainder with the dividend's sign,
C's pow, truncation when a double is stored in an int, short-circuit && and ||, for loops that
re-test their condition every time round.  A run-time error must happen in both, after the same
output.
"""

from __future__ import annotations

from collections import Counter

import pytest
from robust_support import CI, CaseTimeout, cpu_time_limit
from fuzzgen import Program, programs
from hypothesis import given, settings
from reliability import record

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.lang.interpreter import Interpreter

pytestmark = [pytest.mark.slow, pytest.mark.differential]


INT_RANGE = ("int overflow", "does not fit in an int", "outside C's 32-bit int")


def run_jointlang(program: Program) -> tuple[str, bool]:
    out, stopped, _ = run_jointlang_why(program)
    return out, stopped


def run_jointlang_why(program: Program) -> tuple[str, bool, str]:
    """Output, whether a run-time error stopped it, and that error's message."""
    out: list[str] = []
    it = Interpreter(write=out.append)
    try:
        with cpu_time_limit(2.0):
            it.execute(program.source, "prog.jc")
    except JointLangError as err:
        assert "problem in JointLang itself" not in (err.hint or ""), err.render()
        return "".join(out), True, err.message
    except CaseTimeout:
        raise AssertionError("a generated program did not finish in time:\n" + program.source) from None
    return "".join(out), False, ""


def test_scalar_programs_print_what_their_python_translation_prints():
    cases, features, stopped = 0, Counter(), 0

    @settings(CI, max_examples=500)
    @given(programs())
    def case(program):
        nonlocal cases, stopped
        cases += 1
        features.update(program.features)
        *got, why = run_jointlang_why(program)
        got = tuple(got)
        want = program.reference_output()
        stopped += got[1]
        if any(words in why for words in INT_RANGE):
            # C's int is 32 bits and its overflow undefined; JointLang stops there, the unbounded
            # translation goes on: what JointLang printed before must be what the translation printed
            assert want[0].startswith(got[0]), (f"before the int overflow JointLang and the translation differ\n"
                                                 f"--- program ---\n{program.source}")
            return
        assert got == want, (f"JointLang and the Python translation differ\n--- program ---\n{program.source}"
                             f"--- python ---\n{program.python}")

    try:
        case()
    finally:
        record("differential (C semantics vs Python translation)", "programs compared", cases)
        record("differential (C semantics vs Python translation)", "of them stopped by a run-time error", stopped)
    # the generator must exercise what the test claims to compare
    for f in ("intdiv", "mod", "logic", "for", "while", "break", "continue", "function", "call", "compound"):
        assert features[f] > 0, (f, features)


def test_the_translation_catches_a_wrong_c_rule():
    """The comparison has teeth: a program whose translation disagrees with C is detected."""
    src = 'void main() { printf("%d\\n", (-7) / 2); printf("%d\\n", (-7) % 2); }\n'
    good = Program(src, 'def jl_main():\n    out.append("%d\\n" % (cdiv(-7, 2),))\n'
                        '    out.append("%d\\n" % (cmod(-7, 2),))\n')
    floor_rule = Program(src, 'def jl_main():\n    out.append("%d\\n" % ((-7) // 2,))\n'
                              '    out.append("%d\\n" % ((-7) % 2,))\n')
    assert run_jointlang(good) == good.reference_output() == ("-3\n-1\n", False)
    assert run_jointlang(floor_rule) != floor_rule.reference_output()
