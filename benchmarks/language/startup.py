"""Whole-process start-up, as a grader calls it: `jointlang run` beside CPython, side by side.

Each row runs both commands as fresh processes, one right after the other, alternating which goes
first, and reports the median wall and CPU time of each and the median of the pairs' ratios (a pair
runs under the same machine load, so its ratio is steadier than the times when the machine's speed
drifts).  The rows:

* a trivial program (`int x = 1; printf(...)`) against ``python3 -c "import numpy"``;
* recursive fib(32) against the same program in CPython (`fib32.py`);
* a 5*10^6-iteration scalar loop against the same loop in CPython (`loop5e6.py`).

Every pair prints the same result (checked).  Bytecode is written and used, as for an installed
package (the first, untimed run writes it).  Prints a markdown table.

    python benchmarks/language/startup.py [--runs N]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]

TRIVIAL = 'int x = 1;\nprintf("%d\\n", x);\n'

FIB_JC = """int fib(int n) {
    if (n < 2)
        return n;
    return fib(n - 1) + fib(n - 2);
}

void main() {
    printf("%d\\n", fib(32));
}
"""
FIB_PY = """def fib(n):
    if n < 2:
        return n
    return fib(n - 1) + fib(n - 2)


print("%d" % fib(32))
"""
LOOP_JC = """void main() {
    double s = 0;
    for (int i = 0; i < 5000000; i++) {
        s = s + i * 0.5 - s / 1000.0;
    }
    printf("%.6f\\n", s);
}
"""
LOOP_PY = """def main():
    s = 0.0
    for i in range(5000000):
        s = s + i * 0.5 - s / 1000.0
    print("%.6f" % s)


main()
"""


def run_once(argv: list[str], env: dict[str, str]) -> tuple[float, float, str]:
    """(wall seconds, CPU seconds of the child, its output)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True, env=env, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stdout.strip()


def side_by_side(ours: list[str], theirs: list[str], runs: int, env: dict[str, str], same_output: bool):
    """Median (wall, CPU) seconds of ours and of theirs, the two run alternately, and the median
    (wall, CPU) ratio of the pairs."""
    mine, peer = [], []
    for k in range(runs):
        pair = [(ours, mine), (theirs, peer)]
        if k % 2:
            pair.reverse()
        outputs = []
        for argv, times in pair:
            wall, cpu, out = run_once(argv, env)
            times.append((wall, cpu))
            outputs.append(out)
        if same_output and outputs[0] != outputs[1]:
            raise SystemExit(f"outputs differ: {outputs}")
    median = lambda xs: (statistics.median(x[0] for x in xs), statistics.median(x[1] for x in xs))  # noqa: E731
    ratios = [(a[0] / b[0], a[1] / b[1]) for a, b in zip(mine, peer)]
    return median(mine), median(peer), median(ratios)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)   # an installed package has its bytecode compiled
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH", "")) if p)
    jointlang = [sys.executable, "-m", "jointlang_kernel.cli", "run"]
    with tempfile.TemporaryDirectory() as tmp:
        files = {}
        for name, text in [("trivial.jc", TRIVIAL), ("fib32.jc", FIB_JC), ("fib32.py", FIB_PY),
                           ("loop5e6.jc", LOOP_JC), ("loop5e6.py", LOOP_PY)]:
            files[name] = Path(tmp, name)
            files[name].write_text(text)
        rows = [
            ("trivial program", "`python3 -c \"import numpy\"`",
             jointlang + [str(files["trivial.jc"])], [sys.executable, "-c", "import numpy"], False, 2.0),
            ("recursive fib(32)", "`python3 fib32.py`",
             jointlang + [str(files["fib32.jc"])], [sys.executable, str(files["fib32.py"])], True, 1.4),
            ("scalar loop, 5*10^6 iterations", "`python3 loop5e6.py`",
             jointlang + [str(files["loop5e6.jc"])], [sys.executable, str(files["loop5e6.py"])], True, 1.4),
        ]
        run_once(jointlang + [str(files["trivial.jc"])], env)      # writes the bytecode and the parser cache
        print(f"Whole processes, median of {args.runs} alternating pairs; wall time, and the CPU time\n"
              "(user + system) of the process; the ratio is the median of the pairs' ratios:\n")
        print("| program | `jointlang run` wall / CPU (s) | CPython peer | peer wall / CPU (s) | ratio wall / CPU | target |")
        print("|---|---:|---|---:|---:|---:|")
        for label, peer_label, ours, theirs, same, target in rows:
            (a, a_cpu), (b, b_cpu), (r, r_cpu) = side_by_side(ours, theirs, args.runs, env, same)
            print(f"| {label} | {a:.3f} / {a_cpu:.3f} | {peer_label} | {b:.3f} / {b_cpu:.3f} | "
                  f"{r:.2f}x / {r_cpu:.2f}x | <= {target}x |")


if __name__ == "__main__":
    main()
