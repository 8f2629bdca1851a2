"""The benchmark programs stay valid: each .jc compiles, and the generated 2,000-line program too."""

import importlib.util
import io
from contextlib import redirect_stdout
from pathlib import Path

import pytest

from jointlang_kernel.lang.interpreter import Interpreter

pytestmark = [pytest.mark.slow, pytest.mark.benchmark]

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "language"


def _runner():
    spec = importlib.util.spec_from_file_location("language_bench_run", BENCH / "run.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("name", ["scalar_loop", "fib", "matrix3x3"])
def test_benchmark_program_compiles(name):
    Interpreter().check((BENCH / f"{name}.jc").read_text(), f"{name}.jc")


@pytest.mark.parametrize("name", ["scalar_loop", "fib"])
def test_benchmark_program_agrees_with_its_python_twin(name):
    out: list[str] = []
    Interpreter(write=out.append).execute((BENCH / f"{name}.jc").read_text(), f"{name}.jc")
    buf = io.StringIO()
    with redirect_stdout(buf):
        exec(compile((BENCH / f"{name}.py").read_text(), f"{name}.py", "exec"), {"__name__": "__main__"})
    assert "".join(out) == buf.getvalue()


def test_generated_program_has_2000_lines_and_compiles():
    jc, py, m = _runner().generated()
    assert len(jc.splitlines()) >= 2000
    Interpreter().check(jc, "generated.jc")
    compile(py, "generated.py", "exec")


def test_the_benchmark_cell_has_15_lines_and_compiles():
    cell = _runner().CELL_15
    assert len(cell.splitlines()) == 15
    Interpreter().check(cell, "cell.jc")


def test_the_startup_benchmark_programs_agree_with_their_python_twins():
    spec = importlib.util.spec_from_file_location("startup_bench", BENCH / "startup.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out: list[str] = []
    Interpreter(write=out.append).execute(mod.FIB_JC.replace("fib(32)", "fib(12)"), "fib.jc")
    buf = io.StringIO()
    with redirect_stdout(buf):
        exec(compile(mod.FIB_PY.replace("fib(32)", "fib(12)"), "fib.py", "exec"), {"__name__": "__main__"})
    assert "".join(out) == buf.getvalue() == "144\n"
    Interpreter().check(mod.TRIVIAL, "trivial.jc")
    Interpreter().check(mod.LOOP_JC, "loop.jc")
