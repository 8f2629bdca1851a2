"""Generated and mutated programs: every outcome is a result or a located JointLang error.

tests/lang/test_lang_fuzz.py feeds random token soup to the interpreter.  This suite goes
further: well-typed programs built from the grammar (which must never be rejected before
running, and may only stop with a run-time error), and the paper's example programs and the
assignment programs broken by token deletions, swaps, insertions and truncations, run with the
robot built-ins through a Session.  Every error must carry a LINE:COL inside the source and a
message; an "internal" error (a Python exception, or the interpreter's own "problem in JointLang
itself" fallback) is a failure, and so is a case that runs past its CPU-time bound when it was
generated to terminate.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from robust_support import CI, CaseTimeout, cpu_time_limit
from fuzzgen import programs
from hypothesis import given, settings, strategies as st
from reliability import record

from jointlang_kernel.errors import JointLangCompileError, JointLangError, JointLangSyntaxError
from jointlang_kernel.lang.interpreter import Interpreter, Limits
from jointlang_kernel.session import Session

pytestmark = [pytest.mark.slow, pytest.mark.fuzz]

REPO = Path(__file__).resolve().parents[2]
SMALL = Limits(max_elements=100_000, max_depth=100)
CASE_SECONDS = 2.0


def _seed_programs() -> dict[str, str]:
    """The paper's examples, the assignment programs, and the code cells of the repo's notebooks."""
    seeds = {p.name: p.read_text(encoding="utf-8") for p in sorted((REPO / "examples").glob("*.jc"))}
    for nb in sorted((REPO / "notebooks").rglob("*.ipynb")):
        try:
            cells = json.loads(nb.read_text(encoding="utf-8"))["cells"]
        except (ValueError, KeyError):
            continue
        for k, cell in enumerate(cells):
            text = "".join(cell.get("source", "")) if cell.get("cell_type") == "code" else ""
            code = "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("%"))
            if code.strip():
                seeds[f"{nb.name}#{k}"] = code
    return seeds


SEEDS = _seed_programs()
_TOKEN = re.compile(r'\s+|//[^\n]*|/\*.*?\*/|"(?:[^"\\\n]|\\.)*"|\d+\.\d*(?:[eE][+-]?\d+)?|\.\d+|\d+|\w+'
                    r"|\+\+|--|[-+*/%=!<>]=|&&|\|\||.", re.S)
EXTRA_TOKENS = ["while", "for", "(", ")", "{", "}", "[", "]", ";", ",", "'", "^", "-", "=", "==", "1", "0", "1e999",
                "return", "break", "int", "matrix", "void", '"%d"', '"', "/*", "*/", "\n", "++", "A^-1", "main",
                "StartTimer();", "PushJointPoly(1, [1], 0);", "Wait(-1);", "SetJointAngle(1, 1e9);", "inv(zeros(2,2))"]


def _tokens(source: str) -> list[str]:
    return _TOKEN.findall(source)


class Tally:
    """Counts of one suite's generated cases, written to the results file at the end."""

    def __init__(self, suite: str) -> None:
        self.suite = suite
        self.cases = self.internal = self.timeouts = self.errors = 0

    def write(self) -> None:
        record(self.suite, "cases tried", self.cases)
        record(self.suite, "internal errors", self.internal)
        record(self.suite, "JointLang errors (expected kinds)", self.errors)
        if self.timeouts:
            record(self.suite, "cases stopped at the CPU-time bound", self.timeouts)

    def run(self, case) -> None:
        """Run the generated cases; the figures are written even when one fails."""
        try:
            case()
        finally:
            self.write()

    def judge(self, err: JointLangError, source: str, wrong: bool, failure: str) -> None:
        """Count a JointLang error of a case: an internal one, or one ``wrong`` for the case, fails it
        (with ``failure`` and the program); any other must be located in the program."""
        self.errors += 1
        if is_internal(err) or wrong:
            self.internal += 1
            raise AssertionError(f"{failure}:\n{err.render()}\n--- program ---\n{source}") from None
        assert_located(err, source)


def is_internal(err: JointLangError) -> bool:
    """The interpreter's fallback for a Python failure it did not foresee."""
    return "problem in JointLang itself" in (err.hint or "")


def assert_located(err: JointLangError, source: str) -> None:
    """A message, and a span whose LINE:COL points into ``source`` (the end of the text included)."""
    assert err.message and err.message.strip(), err
    assert err.span is not None, f"no position: {err.render()}"
    lines = source.split("\n")
    line, col = err.span.line, err.span.col
    assert 1 <= line <= len(lines), f"line {line} outside 1..{len(lines)}: {err.render()}"
    assert 1 <= col <= len(lines[line - 1]) + 1, f"column {col} outside line {line}: {err.render()}"
    headline = err.render().splitlines()[0]
    assert f":{line}:{col}: " in headline, headline


# ------------------------------------------------------------------ well-typed programs


def test_well_typed_programs_run_or_stop_with_a_located_runtime_error():
    tally = Tally("language fuzzing: well-typed programs")

    @settings(CI, max_examples=600)
    @given(programs(matrices=True))
    def case(program):
        tally.cases += 1
        it = Interpreter(write=lambda s: None, limits=SMALL)
        try:
            with cpu_time_limit(CASE_SECONDS):
                it.execute(program.source, "prog.jc")
        except CaseTimeout:
            tally.internal += 1
            raise AssertionError("a program generated to terminate did not finish in time") from None
        except JointLangError as err:
            tally.judge(err, program.source, isinstance(err, (JointLangSyntaxError, JointLangCompileError)),
                        "a well-typed program was rejected or hit an internal error")
        except Exception:
            tally.internal += 1
            raise

    tally.run(case)


# ------------------------------------------------------------------ broken programs


@st.composite
def mutants(draw):
    """One seed program with 1-4 token deletions, swaps, insertions, duplications or a truncation."""
    name = draw(st.sampled_from(sorted(SEEDS)))
    toks = _tokens(SEEDS[name])
    pool = sorted(set(toks) | set(EXTRA_TOKENS))
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["delete", "swap", "insert", "duplicate", "truncate", "replace"]))
        if not toks:
            break
        i = draw(st.integers(0, len(toks) - 1))
        if op == "delete":
            del toks[i]
        elif op == "swap":
            j = draw(st.integers(0, len(toks) - 1))
            toks[i], toks[j] = toks[j], toks[i]
        elif op == "insert":
            toks.insert(i, draw(st.sampled_from(pool)))
        elif op == "duplicate":
            toks.insert(i, toks[i])
        elif op == "replace":
            toks[i] = draw(st.sampled_from(pool))
        else:
            text = "".join(toks)
            cut = draw(st.integers(0, len(text)))
            toks = _tokens(text[:cut])
    return name, "".join(toks)


def test_broken_examples_give_a_located_error_or_run(tmp_path):
    tally = Tally("language fuzzing: broken examples")
    kinds: dict[str, int] = {}

    @settings(CI, max_examples=800, deadline=None)
    @given(mutants())
    def case(mutant):
        name, source = mutant
        tally.cases += 1
        session = Session(write=lambda s: None, display=lambda fig: None, workdir=tmp_path, warn=lambda s: None)
        session.interpreter.limits = SMALL
        try:
            with cpu_time_limit(CASE_SECONDS):
                session.execute(source, "prog.jc")
        except CaseTimeout:
            tally.timeouts += 1          # an inserted 'while' can make a loop that never ends
        except JointLangError as err:
            kinds[type(err).__name__] = kinds.get(type(err).__name__, 0) + 1
            tally.judge(err, source, False, f"internal error for a broken {name}")
        except Exception:
            tally.internal += 1
            raise

    tally.run(case)
    # the mutations must reach every stage: syntax, checking and running
    assert {"JointLangSyntaxError", "JointLangCompileError"} <= set(kinds), kinds


@pytest.mark.parametrize("name", sorted(SEEDS))
def test_every_truncation_of_a_seed_program_is_answered(name, tmp_path):
    """Cut the program after every token: the parse and check always answer with a located error or pass."""
    source = SEEDS[name]
    toks = _tokens(source)
    it = Interpreter(write=lambda s: None)
    for n in range(len(toks) + 1):
        prefix = "".join(toks[:n])
        try:
            it.check(prefix, "prog.jc")
        except JointLangError as err:
            assert not is_internal(err), err.render()
            assert_located(err, prefix)
