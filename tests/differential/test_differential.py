"""JointLang against its peers: each case's JointLang half must print what gcc's C half prints
(byte for byte) or what octave-cli's half prints (numbers within 1e-12 relative).

A case waiting for a fix elsewhere carries ``// xfail: <reason>`` and runs as a strict xfail, so
the suite turns red the moment the fix lands and the mark is still there.
"""

from __future__ import annotations

import pytest

from peers import build_c, load_cases, octave_difference, run_c, run_jointlang, run_octave
from tools import needed

pytestmark = [pytest.mark.slow, pytest.mark.differential]

C_CASES = load_cases("c")
OCTAVE_CASES = load_cases("octave")


def _params(cases):
    return [pytest.param(c, id=c.name, marks=[pytest.mark.xfail(strict=True, reason=c.xfail)] if c.xfail else [])
            for c in cases]


@pytest.fixture(scope="module")
def c_executable(tmp_path_factory):
    needed("gcc")
    needed("objcopy")
    return build_c(C_CASES, tmp_path_factory.mktemp("c"))


@pytest.fixture(scope="module")
def octave_outputs(tmp_path_factory):
    needed("octave-cli")
    return run_octave(OCTAVE_CASES, tmp_path_factory.mktemp("octave"))


@pytest.mark.parametrize("case", _params(C_CASES))
def test_jointlang_prints_what_gcc_prints(case, c_executable):
    want = run_c(c_executable, case)
    got = run_jointlang(case)
    assert got == want, f"{case.name}: JointLang and gcc differ\n--- jointlang ---\n{got}--- gcc ---\n{want}"


@pytest.mark.parametrize("case", _params(OCTAVE_CASES))
def test_jointlang_prints_what_octave_prints(case, octave_outputs):
    want = octave_outputs[case.name]
    assert not want.startswith("OCTAVE ERROR"), f"{case.name}: the Octave half failed: {want}"
    got = run_jointlang(case)
    why = octave_difference(got, want)
    assert why is None, f"{case.name}: {why}\n--- jointlang ---\n{got}--- octave ---\n{want}"


def test_there_are_enough_cases_for_each_peer():
    assert len(C_CASES) >= 100 and len(OCTAVE_CASES) >= 50, (len(C_CASES), len(OCTAVE_CASES))


def test_the_octave_comparison_tolerates_rounding_and_nothing_more():
    assert octave_difference("x = 0.5\n", "x = 0.49999999999999994\n") is None
    assert octave_difference("x = 1.2246e-16\n", "x = 0\n") is not None
    assert octave_difference("x = 1 2\n", "x = 1\n") is not None
    assert octave_difference("a 1\n", "b 1\n") is not None
