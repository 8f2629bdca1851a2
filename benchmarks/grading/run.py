"""Autograding time per submission with nbgrader and the jointlang kernel, projected for a class.

For each assignment, in a scratch copy of the course: ``nbgrader generate_assignment``, then
``nbgrader autograde`` twice, once with 1 submission and once with ``--students`` of them (every
submission the full solution, so every cell runs to the end: the slowest case). The difference
gives the time per submission, the rest is nbgrader's fixed start-up cost per command:
``t(n) = start-up + n * per submission``. Prints a markdown table and the projection for a class of
``--class-size`` students (one ``autograde`` command per assignment). Run from the repository root:
``python benchmarks/grading/run.py [--students N] [--class-size 300]``.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat

REPO = Path(__file__).resolve().parents[2]
# notebooks/build.py, the course's own tooling, under a name no installed package has
_spec = importlib.util.spec_from_file_location("jointlang_course_build", REPO / "notebooks" / "build.py")
build = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build)


def nbgrader(course: Path, *args: str) -> float:
    """Run one nbgrader command in the course; returns its wall-clock seconds."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    start = time.monotonic()
    done = subprocess.run([sys.executable, "-m", "nbgrader", *args], cwd=course, env=env,
                          capture_output=True, text=True)
    seconds = time.monotonic() - start
    if done.returncode != 0:
        raise SystemExit(f"nbgrader {' '.join(args)} failed:\n{done.stderr}")
    return seconds


def submit(course: Path, name: str, student: str, solved: bool) -> None:
    release = course / "release" / name / f"{name}.ipynb"
    tasks = {c.metadata["nbgrader"]["grade_id"] for c in nbformat.read(build.source_path(name), as_version=4).cells
             if c.metadata.get("nbgrader", {}).get("solution")}
    folder = course / "submitted" / student / name
    folder.mkdir(parents=True, exist_ok=True)
    nbformat.write(build.submission(release, name, tasks if solved else set()), folder / f"{name}.ipynb")


def autograde_seconds(course: Path, name: str, students: int) -> float:
    for k in range(students):
        submit(course, name, f"s{students}_{k:03d}", solved=True)
    return nbgrader(course, "autograde", name, "--create", f"--student=s{students}_*")


def scores(course: Path, name: str) -> tuple[float, float, float]:
    """(solution's score, untouched release's score, the maximum): the benchmark graded real work."""
    from nbgrader.api import Gradebook

    submit(course, name, "release", solved=False)
    nbgrader(course, "autograde", name, "--create", "--student=release")
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        solution = gb.find_submission(name, "s1_000")
        return solution.score, gb.find_submission(name, "release").score, solution.max_score


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--students", type=int, default=4, help="submissions in the larger autograde run")
    parser.add_argument("--class-size", type=int, default=300)
    args = parser.parse_args(argv)
    if args.students < 2:
        parser.error("--students needs 2 or more")
    rows, total_per_submission, total_startup = [], 0.0, 0.0
    with tempfile.TemporaryDirectory() as scratch:
        course = build.scratch_course(Path(scratch))
        for name in build.assignment_names():
            nbgrader(course, "generate_assignment", name)
            one = autograde_seconds(course, name, 1)
            many = autograde_seconds(course, name, args.students)
            per = (many - one) / (args.students - 1)
            startup = one - per
            rows.append((name, one, many, per, startup, *scores(course, name)))
            total_per_submission += per
            total_startup += startup
    print(f"| assignment | autograde 1 submission (s) | {args.students} submissions (s) | per submission (s) "
          "| start-up (s) | solution / release / max points |")
    print("|---|---|---|---|---|---|")
    for name, one, many, per, startup, solution, release, most in rows:
        print(f"| {name} | {one:.1f} | {many:.1f} | {per:.2f} | {startup:.1f} | {solution:g} / {release:g} / {most:g} |")
    print(f"| all {len(rows)} | | | {total_per_submission:.2f} | {total_startup:.1f} | |")
    minutes = (total_startup + args.class_size * total_per_submission) / 60
    print(f"\nA class of {args.class_size}: {minutes:.0f} min to autograde all {len(rows)} assignments "
          f"({minutes / len(rows):.1f} min per assignment on average, one autograde command each, "
          f"submissions graded one after the other).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
