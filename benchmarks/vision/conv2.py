"""Conv2 benchmark: JointLang's Conv2 against GNU Octave's conv2(A, K, 'same') on the same matrices.

Each row makes one image and one kernel of whole numbers (seeded), writes them to text files that
Octave loads, and times both sides on this machine in the same run: JointLang's best of 3 calls,
Octave's best of 3 ``tic; conv2(A, K, 'same'); toc`` inside one octave-cli process (its start-up is
not counted).  It also checks that the two results are equal, element by element.

    python benchmarks/vision/conv2.py            # every row
    python benchmarks/vision/conv2.py --quick    # the rows that take Octave under a few seconds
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

from jointlang_kernel.robot import vision  # noqa: E402

# (image shape, kernel shape, largest absolute value of the kernel)
ROWS = [
    ((480, 640), (3, 3), 3),
    ((480, 640), (15, 15), 3),
    ((1000, 1000), (31, 31), 3),
    ((300, 300), (300, 300), 1),
]
QUICK = ROWS[:3]


def best(func, repeat: int = 3) -> float:
    return timing.best(func, repeat)


def octave_times(pairs: list[tuple[Path, Path, Path]]) -> list[float]:
    """Octave's best of 3 for each (image file, kernel file, result file); the results are saved."""
    lines = []
    for img, ker, out in pairs:
        lines += [f"A = load('{img}'); K = load('{ker}'); t = inf;",
                  "for r = 1:3, tic; C = conv2(A, K, 'same'); t = min(t, toc); end",
                  f"save('-ascii', '-double', '{out}', 'C'); printf('%.6f\\n', t);"]
    done = subprocess.run(["octave-cli", "--no-gui", "--norc", "--eval", "\n".join(lines)], capture_output=True,
                          text=True, check=True)
    return [float(x) for x in done.stdout.split()]


def main() -> int:
    if shutil.which("octave-cli") is None:
        print("octave-cli is not installed", file=sys.stderr)
        return 1
    rows = QUICK if "--quick" in sys.argv[1:] else ROWS
    rng = np.random.default_rng(7)
    work = Path(tempfile.mkdtemp(prefix="jl-conv2-"))
    cases, pairs = [], []
    for k, (ishape, kshape, top) in enumerate(rows):
        img = rng.integers(0, 256, ishape).astype(float)
        ker = rng.integers(-top, top + 1, kshape).astype(float)
        files = (work / f"img{k}.txt", work / f"ker{k}.txt", work / f"out{k}.txt")
        np.savetxt(files[0], img, fmt="%d")
        np.savetxt(files[1], ker, fmt="%d")
        cases.append((img, ker))
        pairs.append(files)
    theirs = octave_times(pairs)
    print(f"{'image':>10} {'kernel':>9} {'JointLang s':>12} {'Octave s':>10} {'ratio':>7}  equal")
    for (img, ker), t_octave, (_, _, out) in zip(cases, theirs, pairs):
        ours = vision.conv2(img, ker)
        t_ours = best(lambda: vision.conv2(img, ker))
        same = np.array_equal(ours, np.loadtxt(out, ndmin=2))
        shape = lambda a: f"{a.shape[0]}x{a.shape[1]}"   # noqa: E731
        print(f"{shape(img):>10} {shape(ker):>9} {t_ours:12.4f} {t_octave:10.4f} {t_ours / t_octave:7.2f}  {same}")
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
