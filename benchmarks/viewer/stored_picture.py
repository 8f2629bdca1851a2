"""What a view's stored picture costs: ``stored_view_bundle`` (the picture, its caption, the replay
data) as ``%view`` calls it first and as the end of every later run calls it again.

Each measurement is a fresh Python process with one checkout on its path, so the first call pays
for whatever the picture imports; the checkouts alternate, best of ``--rounds``.  Per checkout: the
first call (two_link_planar at home), the median of later calls (new poses; then the pen arm after
an inked run), wall and CPU seconds, whether matplotlib was imported, and the picture's bytes.

    python benchmarks/viewer/stored_picture.py [OTHER_CHECKOUT] [--rounds N]

With OTHER_CHECKOUT (e.g. ``git worktree add /tmp/before HEAD~5``) the two are printed side by side
with the ratio this / other.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

CHILD = r"""
import json, statistics, sys, time
from jointlang_kernel.robot.robot import Robot
from jointlang_kernel.viewer.publish import REPLAY_MIME, stored_view_bundle

def timed(func):
    wall, cpu = time.perf_counter(), time.process_time()
    result = func()
    return result, time.perf_counter() - wall, time.process_time() - cpu

robot = Robot("two_link_planar")
first, first_wall, first_cpu = timed(lambda: stored_view_bundle(robot))
later = []
for k in range(20):
    robot.set_pose([7.0 * k, 20.0 + 3.0 * k])
    later.append(timed(lambda: stored_view_bundle(robot))[1:])
pen = Robot("pen_arm")
pen.set_trace(True)
pen.set_pose([60.0, 90.0, 10.0])
for i, delta in enumerate((7.5, 0.0, 0.0)):
    pen.push(i + 1, [0.0, 6.0 * delta / 4.0, -6.0 * delta / 8.0], 2.0)
pen.start()
pen.finish()
inked = []
for k in range(10):
    pen.set_pose([75.0 + k, 90.0, 10.0])
    inked.append(timed(lambda: stored_view_bundle(pen))[1:])
bundle = stored_view_bundle(pen)
picture = sum(len(v) for key, v in bundle.items() if key not in (REPLAY_MIME, "text/plain"))
json.dump({"first_wall": first_wall, "first_cpu": first_cpu,
           "later_wall": statistics.median(w for w, _ in later), "later_cpu": statistics.median(c for _, c in later),
           "inked_wall": statistics.median(w for w, _ in inked), "inked_cpu": statistics.median(c for _, c in inked),
           "matplotlib": "matplotlib" in sys.modules, "picture_bytes": picture,
           "mimes": sorted(k for k in bundle if k != REPLAY_MIME)}, sys.stdout)
"""

ROWS = [("first call (%view), wall s", "first_wall"), ("first call, CPU s", "first_cpu"),
        ("later call (run end), wall s", "later_wall"), ("later call, CPU s", "later_cpu"),
        ("pen arm after an inked run, wall s", "inked_wall"), ("pen arm after an inked run, CPU s", "inked_cpu")]


def measure(checkout: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    out = subprocess.run([sys.executable, "-c", CHILD], cwd=checkout, env=env, capture_output=True, text=True,
                         check=True).stdout
    return json.loads(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("other", nargs="?", help="another checkout to measure beside this one")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    checkouts = {"this": REPO}
    if args.other:
        checkouts["other"] = Path(args.other).resolve()
    best: dict[str, dict] = {}
    for round_ in range(args.rounds):
        order = list(checkouts.items())
        for name, path in order if round_ % 2 == 0 else order[::-1]:
            seen = measure(path)
            kept = best.setdefault(name, seen)
            for _, key in ROWS:
                kept[key] = min(kept[key], seen[key])
    names = list(checkouts)
    heads = {"this": "this checkout", "other": f"other ({checkouts['other'].name})" if args.other else ""}
    print("| | " + " | ".join(heads[n] for n in names) + (" | this / other |" if args.other else " |"))
    print("|---" * (len(names) + 1 + bool(args.other)) + "|")
    for label, key in ROWS:
        cells = [f"{best[n][key]:.4f}" for n in names]
        ratio = [f"{best['this'][key] / best['other'][key]:.3f}"] if args.other else []
        print(f"| {label} | " + " | ".join(cells + ratio) + " |")
    for label, key in (("matplotlib imported", "matplotlib"), ("picture, bytes (HTML + image)", "picture_bytes"),
                       ("picture mimes", "mimes")):
        print(f"| {label} | " + " | ".join(str(best[n][key]) for n in names) + (" | |" if args.other else " |"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
