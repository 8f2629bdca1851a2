"""The instructor's report of an autograded assignment: what nbgrader's scores do not say.

    python report.py                       # every assignment in the gradebook, from the course root
    python report.py 03_simple_trajectory  # one assignment

Run it where ``nbgrader export`` writes grades.csv (the course root, this folder); it writes
``report.csv`` beside it and prints the submissions that need a look. Per submitted notebook:

* ``restored``: graded or locked cells the student deleted, which autograde put back;
* ``changed``: graded or locked cells whose source the student edited, which autograde put back
  (compared with the student version, hidden tests removed, so a hidden-test cell is not reported
  as changed the way nbgrader's checksum warnings report every one of them);
* ``kernel``: the kernel the submission asked for when it was not the assignment's (autograde
  runs the assignment's);
* ``needs_manual_grade``: nbgrader still wants a person to grade a cell;
* ``timeouts``: cells stopped at the course's cell time limit (they score 0, grading went on);
* ``internal_errors``: cells where JointLang itself failed (a bug to report, not the student's).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import nbformat

FIELDS = ("assignment", "student", "notebook", "score", "max_score", "needs_manual_grade",
          "restored", "changed", "kernel", "timeouts", "internal_errors")
RESTORED_NOTE = "# This cell (id:"
INTERRUPTED = "the cell was interrupted"


def _released(source: str) -> str:
    """A cell's source as the student version has it: without the hidden-test region."""
    from nbgrader.preprocessors import ClearHiddenTests

    cell = nbformat.v4.new_code_cell(source)
    ClearHiddenTests(enforce_metadata=False)._remove_hidden_test_region(cell)
    return cell.source


def _same(a: str, b: str) -> bool:
    return [line.rstrip() for line in a.strip().splitlines()] == [line.rstrip() for line in b.strip().splitlines()]


def _grade_id(cell) -> str | None:
    return cell.metadata.get("nbgrader", {}).get("grade_id")


def _errors(cell) -> list[dict]:
    return [o for o in cell.get("outputs", []) if o.get("output_type") == "error"]


def notebook_row(root: Path, assignment: str, student: str, notebook, submission) -> dict:
    """The report row of one submitted notebook (``notebook``: the gradebook's, ``submission``: the student's)."""
    name = notebook.name
    submitted = nbformat.read(root / "submitted" / student / assignment / f"{name}.ipynb", as_version=4)
    graded_path = root / "autograded" / student / assignment / f"{name}.ipynb"
    autograded = nbformat.read(graded_path, as_version=4) if graded_path.is_file() else None
    graded = {g.name for g in notebook.grade_cells}
    kept = {cell.name: cell for cell in notebook.source_cells if cell.locked or cell.name in graded}
    cells = {_grade_id(c): c for c in submitted.cells if _grade_id(c)}
    restored = sorted(k for k in kept if k not in cells)
    changed = sorted(k for k in kept if k in cells and not _same(_released(kept[k].source), cells[k].source))
    wanted = json.loads(notebook.kernelspec).get("name", "") if notebook.kernelspec else ""
    asked = submitted.metadata.get("kernelspec", {}).get("name", "")
    timeouts, internal = [], []
    for index, cell in enumerate(autograded.cells if autograded else []):
        label = _grade_id(cell) or cell.get("id") or f"cell {index + 1}"
        for error in _errors(cell):
            if error.get("ename") == "Interrupted" or INTERRUPTED in error.get("evalue", ""):
                timeouts.append(label)
            elif error.get("ename") == "InternalError":
                internal.append(label)
    return {
        "assignment": assignment, "student": student, "notebook": name,
        "score": submission.score, "max_score": submission.max_score,
        "needs_manual_grade": "yes" if submission.needs_manual_grade else "",
        "restored": " ".join(restored), "changed": " ".join(changed),
        "kernel": asked if asked and wanted and asked != wanted else "",
        "timeouts": " ".join(timeouts), "internal_errors": " ".join(internal),
    }


def report(root: Path, assignments: list[str] | None = None) -> list[dict]:
    """Every submitted notebook's row, of the given assignments (default: all in the gradebook)."""
    from nbgrader.api import Gradebook

    rows = []
    with Gradebook(f"sqlite:///{root / 'gradebook.db'}") as gb:
        for assignment in assignments or [a.name for a in gb.assignments]:
            for notebook in gb.find_assignment(assignment).notebooks:
                for submission in sorted(notebook.submissions, key=lambda s: s.student.id):
                    rows.append(notebook_row(root, assignment, submission.student.id, notebook, submission))
    return rows


def flagged(row: dict) -> list[str]:
    """What a person should look at in a row, as short phrases."""
    said = []
    for field in ("restored", "changed", "timeouts", "internal_errors"):
        if row[field]:
            said.append(f"{field.replace('_', ' ')}: {row[field]}")
    if row["kernel"]:
        said.append(f"kernel switched to {row['kernel']} (graded with the assignment's)")
    if row["needs_manual_grade"]:
        said.append("needs manual grade")
    return said


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("assignments", nargs="*", help="assignment names (default: every one in the gradebook)")
    parser.add_argument("--root", default=".", help="the course root, where gradebook.db is (default: here)")
    args = parser.parse_args(argv)
    root = Path(args.root).resolve()
    if not (root / "gradebook.db").is_file():
        print(f"report: no gradebook.db in {root}: run it from the course root after nbgrader autograde",
              file=sys.stderr)
        return 2
    rows = report(root, args.assignments)
    with open(root / "report.csv", "w", newline="", encoding="utf-8") as out:
        writer = csv.DictWriter(out, fieldnames=FIELDS)
        writer.writeheader()
        writer.writerows(rows)
    for row in rows:
        said = flagged(row)
        if said:
            print(f"{row['assignment']} {row['student']} ({row['score']:g}/{row['max_score']:g}): " + "; ".join(said))
    print(f"report.csv: {len(rows)} submitted notebook(s), {sum(1 for r in rows if flagged(r))} to look at")
    return 0


if __name__ == "__main__":
    sys.exit(main())
