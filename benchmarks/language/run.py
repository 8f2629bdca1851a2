"""Run the language benchmarks in JointLang, CPython and GNU Octave side by side.

Each row is the same program written three ways (NAME.jc, NAME.py, NAME.m next to this file);
the last row times parse+compile of a generated 2,000-line program, and a second table the
front end on a 15-line cell and that program against its budgets.  Times are in-process
(interpreter start-up excluded): JointLang via Interpreter.execute, CPython via exec of the
file, Octave via tic/toc around the script inside octave-cli.  Every program prints its
result and the runner checks the three results agree.  Prints a markdown table.

    python benchmarks/language/run.py [--repeat N] [--no-octave]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))

from jointlang_kernel.lang.interpreter import Interpreter  # noqa: E402

PROGRAMS = [
    ("scalar loop, 10^6 iterations", "scalar_loop"),
    ("recursive fib(25)", "fib"),
    ("10^5 3x3 matrix products + solves", "matrix3x3"),
    ("10^5 appends to a growing vector", "vector_growth"),
]


def time_jointlang(source: str, repeat: int) -> tuple[float, str]:
    best, out = float("inf"), ""
    for _ in range(repeat):
        buf: list[str] = []
        it = Interpreter(write=buf.append)
        t0 = time.perf_counter()
        it.execute(source, "bench.jc")
        best = min(best, time.perf_counter() - t0)
        out = "".join(buf)
    return best, out.strip()


def time_python(source: str, repeat: int) -> tuple[float, str]:
    best, out = float("inf"), ""
    for _ in range(repeat):
        buf = io.StringIO()
        code = compile(source, "bench.py", "exec")
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(buf):
            exec(code, {"__name__": "__main__"})
        best = min(best, time.perf_counter() - t0)
        out = buf.getvalue()
    return best, out.strip()


def time_octave(path: Path) -> tuple[float, str] | None:
    octave = shutil.which("octave-cli")
    if octave is None:
        return None
    script = (f"cd('{path.parent}'); t0 = tic; source('{path.name}'); "
              "fprintf(2, 'ELAPSED %.6f\\n', toc(t0));")
    proc = subprocess.run([octave, "--no-gui", "--quiet", "--norc", "--eval", script],
                          capture_output=True, text=True, timeout=600)
    elapsed = [line for line in proc.stderr.splitlines() if line.startswith("ELAPSED")]
    if proc.returncode != 0 or not elapsed:
        raise RuntimeError(f"octave failed on {path.name}: {proc.stderr.strip()}")
    return float(elapsed[-1].split()[1]), proc.stdout.strip()


# ---- the generated 2,000-line program -----------------------------------------------------

def generated(lines: int = 2000) -> tuple[str, str, str]:
    """The same program in JointLang, Python and Octave, about `lines` lines each."""
    jc, py, m = [], [], ["1;"]
    k = 0
    while len(jc) < lines:
        jc += [f"double f{k}(double x, int n) {{",
               "    double s = 0;",
               "    for (int i = 0; i < n; i++) {",
               "        if (s > 100 && x != 0) {",
               "            s = s - x * 2;",
               "        } else {",
               "            s = s + x / (i + 1);",
               "        }",
               "    }",
               "    matrix A = [1 2; 3 -4] * x;",
               "    return s + A[1,1];",
               "}",
               ""]
        py += [f"def f{k}(x, n):",
               "    s = 0.0",
               "    for i in range(n):",
               "        if s > 100 and x != 0:",
               "            s = s - x * 2",
               "        else:",
               "            s = s + x / (i + 1)",
               "",
               "",
               "    A = np.array([[1, 2], [3, -4]]) * x",
               "    return s + A[0, 0]",
               "",
               ""]
        m += [f"function r = f{k}(x, n)",
              "  s = 0;",
              "  for i = 0:n-1",
              "    if s > 100 && x != 0",
              "      s = s - x * 2;",
              "    else",
              "      s = s + x / (i + 1);",
              "    end",
              "  end",
              "  A = [1 2; 3 -4] * x;",
              "  r = s + A(1,1);",
              "end",
              ""]
        k += 1
    return "\n".join(jc), "\n".join(py), "\n".join(m)


# a typical notebook cell: a function, matrices, a loop, printf and disp
CELL_15 = """double f(double x) {
    double y = x * 2.0 + 1.0;
    if (y > 3) { y = y - 1; }
    return y;
}
matrix A = [1 2; 3 4];
matrix B = A' * A;
int n = 0;
for (int i = 1; i <= 10; i++) {
    n += i % 3;
}
double s = f(2.5) + B[1,2];
printf("%d %f\\n", n, s);
disp(A);
s = s / 2;"""


def time_front_end(source: str, runs: int) -> tuple[float, float]:
    """Best (wall, CPU) seconds of parse + check + compile in a warm interpreter (as in a running
    kernel); the CPU time is what another load on the machine disturbs less."""
    it = Interpreter()
    it.check(source, "front.jc")
    wall = cpu = float("inf")
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        it.check(source, "front.jc")
        wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return wall, cpu


def time_compile_jointlang(source: str, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        it = Interpreter()
        t0 = time.perf_counter()
        it.check(source, "generated.jc")
        best = min(best, time.perf_counter() - t0)
    return best


def time_compile_python(source: str, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        compile(source, "generated.py", "exec")
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per JointLang/CPython row (best is kept)")
    ap.add_argument("--no-octave", action="store_true", help="skip the Octave column")
    args = ap.parse_args()

    rows = []
    for title, name in PROGRAMS:
        jc_t, jc_out = time_jointlang((HERE / f"{name}.jc").read_text(), args.repeat)
        py_t, py_out = time_python((HERE / f"{name}.py").read_text(), args.repeat)
        oc = None if args.no_octave else time_octave(HERE / f"{name}.m")
        outs = [jc_out, py_out] + ([oc[1]] if oc else [])
        if len(set(outs)) != 1:
            raise SystemExit(f"{name}: results differ: {outs}")
        rows.append((title, jc_t, py_t, oc[0] if oc else None))

    jc_src, py_src, m_src = generated()
    jc_t = time_compile_jointlang(jc_src, args.repeat)
    py_t = time_compile_python(py_src, args.repeat)
    oc_t = None
    if not args.no_octave:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "generated.m"
            path.write_text(m_src)
            got = time_octave(path)
            oc_t = got[0] if got else None
    rows.append((f"parse+compile, {len(jc_src.splitlines())}-line program", jc_t, py_t, oc_t))

    print("| benchmark | JointLang (s) | CPython (s) | Octave (s) | JointLang / CPython | JointLang / Octave |")
    print("|---|---:|---:|---:|---:|---:|")
    for title, j, p, o in rows:
        ocs = f"{o:.3f}" if o is not None else "n/a"
        ratio_o = f"{j / o:.2f}" if o else "n/a"
        print(f"| {title} | {j:.3f} | {p:.3f} | {ocs} | {j / p:.2f} | {ratio_o} |")

    cell_wall, cell_cpu = time_front_end(CELL_15, 50 * args.repeat)
    big_wall, big_cpu = time_front_end(jc_src, 2 * args.repeat)
    print("\nFront end (parse + check + compile in a warm interpreter, best of the runs):\n")
    print("| source | wall | CPU | budget |")
    print("|---|---:|---:|---:|")
    print(f"| {len(CELL_15.splitlines())}-line cell | {cell_wall * 1e3:.2f} ms | {cell_cpu * 1e3:.2f} ms | <= 3 ms |")
    print(f"| {len(jc_src.splitlines())}-line program | {big_wall:.3f} s | {big_cpu:.3f} s | <= 0.2 s |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
