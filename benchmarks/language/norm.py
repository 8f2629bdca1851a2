"""norm benchmark: JointLang's norm of a large matrix against GNU Octave's norm and numpy's full SVD.

For each size, one seeded matrix is written to a text file that Octave loads; JointLang's norm
(the Lanczos iteration on the scaled Gram matrix), numpy's ``norm(A, 2)`` (the full SVD it used
before) and Octave's ``norm(A)`` are timed on this machine in the same run, best of 3 each (Octave's
start-up and load not counted).  The relative differences from Octave's value are printed too.

    python benchmarks/language/norm.py
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import timing  # noqa: E402  (benchmarks/timing.py)

from jointlang_kernel.lang.builtins import STANDARD_BUILTINS  # noqa: E402

SIZES = [500, 1000, 2000]
norm = STANDARD_BUILTINS["norm"].func


def best(func, repeat: int = 3) -> float:
    return timing.best(func, repeat)


def main() -> int:
    if shutil.which("octave-cli") is None:
        print("octave-cli is not installed", file=sys.stderr)
        return 1
    rng = np.random.default_rng(3)
    work = Path(tempfile.mkdtemp(prefix="jl-norm-"))
    mats, lines = [], []
    for n in SIZES:
        a = rng.standard_normal((n, n))
        path = work / f"a{n}.txt"
        np.savetxt(path, a, fmt="%.17g")
        mats.append(a)
        lines += [f"A = load('{path}'); t = inf;", "for r = 1:3, tic; s = norm(A); t = min(t, toc); end",
                  "printf('%.6f %.17g\\n', t, s);"]
    out = subprocess.run(["octave-cli", "--no-gui", "--norc", "--eval", "\n".join(lines)], capture_output=True,
                         text=True, check=True).stdout.split()
    print(f"{'size':>10} {'JointLang s':>12} {'numpy SVD s':>12} {'Octave s':>10} {'ratio':>7}  rel. diff")
    for k, a in enumerate(mats):
        t_octave, s_octave = float(out[2 * k]), float(out[2 * k + 1])
        t_ours = best(lambda: norm(a))
        t_svd = best(lambda: np.linalg.norm(a, 2))
        diff = abs(norm(a) - s_octave) / s_octave
        shape = f"{a.shape[0]}x{a.shape[1]}"
        print(f"{shape:>10} {t_ours:12.3f} {t_svd:12.3f} {t_octave:10.3f} {t_ours / t_octave:7.2f}  {diff:.1e}")
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
