"""Autograding with every core: one ``nbgrader autograde ASSIGNMENT --student=S`` per student,
``W`` of them at once, against nbgrader's own serial run, the scores compared student by student.

In scratch copies of the course, for one assignment: ``nbgrader generate_assignment``, then the
same submissions (full, empty and partial solutions, and one whose first task is an endless loop,
which the course's per-cell timeout interrupts) graded

- serially, as the README says: one ``nbgrader autograde ASSIGNMENT --create`` over all of them;
- by ``W`` workers for each ``--workers`` value, each worker taking the next student's
  ``nbgrader autograde ASSIGNMENT --create --student=S`` (nbgrader's start-up paid per student);
- by ``W`` commands at once, each over its share of the students (every W-th one), the others left
  out with ``--CourseDirectory.student_id_exclude`` (the start-up paid once per worker).

A few submissions are graded first, untimed, so that the serial run does not pay for warming the
machine's caches that the runs after it find warm. Every worker writes to the one SQLite gradebook (``gradebook.db``), so any "database is locked"
in a worker's output is counted.

Prints wall time, speed-up against the serial run, failed commands, locked-database messages,
whether every score equals the serial run's, and the slowest cell that finished (nbclient's
timings in the autograded notebooks) with the longest a timed-out cell took: the figures to choose
the per-cell timeout from. Run from the repository root:
``python benchmarks/grading/parallel.py [--assignment 03_simple_trajectory] [--submissions 8] [--workers 1 2]
[--modes student share] [--endless-every 5]``.
"""

from __future__ import annotations

import argparse
import os
import random
import subprocess
import sys
import tempfile
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from datetime import datetime
from pathlib import Path

import nbformat

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run import REPO, build, nbgrader  # noqa: E402  (the course tooling and the nbgrader runner)

ENDLESS = "while (1) {\n}"
WARM_UP = 3  # submissions graded, untimed, before the timed runs
ENDLESS_SEED = 2026


def submissions(name: str, count: int, endless_every: int) -> dict[str, tuple[set[str], dict[str, str]]]:
    """student -> (solution cells filled in, cells replaced): in turn full, empty and each prefix of
    the tasks; in one submission of every ``endless_every`` the first task never ends instead."""
    tasks = [c.metadata["nbgrader"]["grade_id"] for c in nbformat.read(build.source_path(name), as_version=4).cells
             if c.metadata.get("nbgrader", {}).get("solution")]
    kinds = [(set(tasks), {}), (set(), {})] + [(set(tasks[:k]), {}) for k in range(1, len(tasks))]
    endless = (set(), {tasks[0]: ENDLESS})
    # which students hang is not in step with how the students are shared out (every W-th one):
    # drawn with a fixed seed, so every run grades the same submissions
    hanging = set(random.Random(ENDLESS_SEED).sample(range(count), count // endless_every))
    return {f"s{k:03d}": endless if k in hanging else kinds[k % len(kinds)] for k in range(count)}


def course_with(name: str, into: Path, subs: dict) -> Path:
    course = build.scratch_course(into)
    nbgrader(course, "generate_assignment", name)
    release = course / "release" / name / f"{name}.ipynb"
    for student, (solved, edits) in subs.items():
        folder = course / "submitted" / student / name
        folder.mkdir(parents=True, exist_ok=True)
        nbformat.write(build.submission(release, name, solved, edits), folder / f"{name}.ipynb")
    return course


def autograde(course: Path, name: str, *selection: str) -> tuple[int, str]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    done = subprocess.run([sys.executable, "-m", "nbgrader", "autograde", name, "--create", *selection],
                          cwd=course, env=env, capture_output=True, text=True, timeout=3600)
    return done.returncode, done.stdout + done.stderr


def graded_by_workers(course: Path, name: str, students: list[str], workers: int, shares: bool) -> dict:
    """Per student (``shares`` false) or one command per worker over every W-th student."""
    if shares:
        jobs = {",".join(students[k::workers]): [f"--CourseDirectory.student_id_exclude="
                                                 + ",".join(s for s in students if s not in students[k::workers])]
                for k in range(workers)}
    else:
        jobs = {s: [f"--student={s}"] for s in students}
    start = time.monotonic()
    with ThreadPoolExecutor(max_workers=workers) as pool:
        outcomes = dict(zip(jobs, pool.map(lambda job: autograde(course, name, *jobs[job]), jobs)))
    wall = time.monotonic() - start
    return {"wall": wall,
            "failed": sorted(s for s, (rc, _log) in outcomes.items() if rc != 0),
            "locked": sum(log.count("database is locked") for _rc, log in outcomes.values())}


def scores(course: Path, name: str, students: list[str]) -> dict[str, float | None]:
    from nbgrader.api import Gradebook, MissingEntry

    found = {}
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        for student in students:
            try:
                found[student] = gb.find_submission(name, student).score
            except MissingEntry:
                found[student] = None
    return found


def cell_times(course: Path, name: str, students: list[str]) -> tuple[float, float]:
    """(slowest cell that finished, longest cell that did not) in the autograded notebooks, in s."""
    finished, stopped = [0.0], [0.0]
    for student in students:
        path = course / "autograded" / student / name / f"{name}.ipynb"
        if not path.exists():
            continue
        for cell in nbformat.read(path, as_version=4).cells:
            timing = cell.get("metadata", {}).get("execution", {})
            if "iopub.execute_input" in timing and "shell.execute_reply" in timing:
                seconds = (datetime.fromisoformat(timing["shell.execute_reply"].replace("Z", "+00:00"))
                           - datetime.fromisoformat(timing["iopub.execute_input"].replace("Z", "+00:00"))).total_seconds()
                timed_out = any(o.get("ename") == "KeyboardInterrupt" or "Timeout" in o.get("ename", "")
                                for o in cell.get("outputs", []) if o.get("output_type") == "error")
                (stopped if timed_out else finished).append(seconds)
    return max(finished), max(stopped)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--assignment", default="03_simple_trajectory")
    parser.add_argument("--submissions", type=int, default=8)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--modes", nargs="+", choices=("student", "share"), default=["student"],
                        help="student: one command per student; share: one command per worker over its share")
    parser.add_argument("--endless-every", type=int, default=5,
                        help="one submission in N has an endless loop as its first task (the per-cell timeout ends it)")
    args = parser.parse_args(argv)
    name = args.assignment
    subs = submissions(name, args.submissions, max(args.endless_every, 1))
    students = sorted(subs)
    rows = []
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}", flush=True)
    with tempfile.TemporaryDirectory() as scratch:
        # untimed: a few submissions graded first, so that every timed run below finds the same warm
        # caches (the files nbgrader, the kernel and the course read; the kernel's own caches)
        warm = {s: subs[s] for s in students[:WARM_UP]}
        nbgrader(course_with(name, Path(scratch) / "warm-up", warm), "autograde", name, "--create")
        course = course_with(name, Path(scratch) / "serial", subs)
        serial_wall = nbgrader(course, "autograde", name, "--create")
        reference = scores(course, name, students)
        slowest, stopped = cell_times(course, name, students)
        rows.append(("serial: one autograde command", serial_wall, [], 0, True, slowest, stopped))
        for shares in [mode == "share" for mode in args.modes]:
            for workers in args.workers:
                course = course_with(name, Path(scratch) / f"w{workers}{'s' if shares else ''}", subs)
                got = graded_by_workers(course, name, students, workers, shares)
                same = scores(course, name, students) == reference
                slowest, stopped = cell_times(course, name, students)
                label = "one command per worker over its share" if shares else "one command per student"
                rows.append((f"{workers} worker(s), {label}", got["wall"], got["failed"], got["locked"],
                             same, slowest, stopped))
    counts = Counter(v for v in reference.values() if v is not None)
    scored = ", ".join(f"{counts[v]} × {v:g}" for v in sorted(counts))
    print(f"\n{name}, {len(students)} submissions (scores {scored}; {WARM_UP} graded first, untimed); "
          f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}\n")
    print("| grading | wall (s) | speed-up vs serial | failed commands | 'database is locked' | scores = serial "
          "| slowest finished cell (s) | timed-out cell (s) |")
    print("|---|---:|---:|---|---:|---|---:|---:|")
    for label, wall, failed, locked, same, slowest, stopped in rows:
        print(f"| {label} | {wall:.1f} | {serial_wall / wall:.2f} | {', '.join(failed) or 'none'} | {locked} "
              f"| {'yes' if same else 'NO'} | {slowest:.2f} | {stopped:.1f} |")
    per_submission = serial_wall / max(len(students), 1)
    print(f"\nSerially {per_submission:.1f} s a submission: 600 submissions a term take about "
          f"{600 * per_submission / 60:.0f} minutes on one core; divide by the speed-up above for W workers.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
