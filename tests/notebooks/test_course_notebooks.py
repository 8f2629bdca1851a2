"""The course notebooks, run as a new user would run them.

`pytest --nbval` compares the notebooks' stored outputs cell by cell; these tests
check what nbval does not: every notebook runs top to bottom on a fresh
``jointlang`` kernel started in the notebook's own folder (as JupyterLab starts
it) with no error outside the cells tagged ``raises-exception``; those tagged
cells really do fail; the student and solution versions of an assignment share
their check cells; the stored outputs come from ``notebooks/build.py``; and
``jupyter nbconvert --to html`` of a solution is a lecture page with the
JointLang cells highlighted by the Pygments lexer.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

REPO = Path(__file__).resolve().parents[2]
NOTEBOOKS = REPO / "notebooks"
ASSIGNMENTS = NOTEBOOKS / "assignments"
SOLUTIONS = NOTEBOOKS / "solutions"
ANSI = re.compile(r"\x1b\[[0-9;]*m")
EXPECTED_PAIRS = {
    "03_simple_trajectory.ipynb",
    "04_multi_trajectory_path.ipynb",
    "05_pen_arm_letter.ipynb",
    "06_beyond_the_paper.ipynb",
}


def all_notebooks() -> list[Path]:
    found = sorted(NOTEBOOKS.glob("*.ipynb"))
    for folder in (ASSIGNMENTS, SOLUTIONS):
        found += sorted(folder.glob("*.ipynb"))
    return found


def _id(path: Path) -> str:
    return path.relative_to(NOTEBOOKS).as_posix()


def _tags(cell) -> set[str]:
    return set(cell.get("metadata", {}).get("tags", []))


def _errors(cell) -> list[str]:
    return [
        ANSI.sub("", "\n".join(out.get("traceback", [])) or f"{out.get('ename')}: {out.get('evalue')}")
        for out in cell.get("outputs", [])
        if out.output_type == "error"
    ]


def _text(cell) -> str:
    parts = []
    for out in cell.get("outputs", []):
        if out.output_type == "stream":
            parts.append(out.text)
        elif out.output_type == "error":
            parts.append("\n".join(out.get("traceback", [])))
        else:
            parts.extend(v for k, v in out.get("data", {}).items() if k.startswith("text/") and isinstance(v, str))
    return "".join(parts)


# a notebook on the python3 kernel (JointLang through the IPython extension) is run by tests/extension
NOTEBOOK_PATHS = [p for p in all_notebooks() if nbformat.read(p, as_version=4).metadata["kernelspec"]["name"] != "python3"]


def test_every_notebook_is_there():
    names = {_id(p) for p in NOTEBOOK_PATHS}
    assert {"01_language_tour.ipynb", "02_arm_model.ipynb"} <= names
    assert {p.name for p in ASSIGNMENTS.glob("*.ipynb")} == EXPECTED_PAIRS
    assert {p.name for p in SOLUTIONS.glob("*.ipynb")} == EXPECTED_PAIRS


@pytest.mark.parametrize("path", NOTEBOOK_PATHS, ids=_id)
def test_notebook_runs_like_a_new_users(path: Path, monkeypatch):
    monkeypatch.setenv("JOINTLANG_SPEED", "max")
    if path.name == "03_simple_trajectory.ipynb":
        (path.parent / "assignment1.m").unlink(missing_ok=True)
    nb = nbformat.read(path, as_version=4)
    assert nb.metadata["kernelspec"] == {"name": "jointlang", "display_name": "JointLang", "language": "jointlang"}
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    client = NotebookClient(
        nb, kernel_name="jointlang", timeout=300, allow_errors=True, record_timing=False,
        store_widget_state=False, resources={"metadata": {"path": str(path.parent)}},
    )
    client.execute()

    assert nb.metadata["language_info"]["name"] == "jointlang"
    assert nb.metadata["language_info"]["pygments_lexer"] == "jointlang"
    problems = []
    for index, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        errors = _errors(cell)
        intended = "raises-exception" in _tags(cell)
        if errors and not intended:
            problems.append(f"cell {index} failed:\n{cell.source}\n--->\n" + "\n".join(errors))
        if intended and not errors:
            problems.append(f"cell {index} is tagged raises-exception but ran without error:\n{cell.source}")
        for out in cell.outputs:
            # an intended error is the student's mistake, never a failure inside JointLang
            if out.output_type == "error" and (out.ename == "InternalError" or "compiler failed" in out.evalue):
                problems.append(f"cell {index} hit an internal error:\n{cell.source}\n---> {out.evalue}")
        if str(REPO) in _text(cell):
            problems.append(f"cell {index} shows an absolute path:\n{_text(cell)}")
    assert not problems, "\n\n".join(problems)
    if path.name == "03_simple_trajectory.ipynb":
        # ExportM("assignment1.m") wrote the run beside the notebook, as a MATLAB/Octave script
        script = (path.parent / "assignment1.m").read_text()
        for name in ("t", "pos", "vel", "acc", "hand"):
            assert f"\n{name} = [" in script
        assert "plot(" in script


@pytest.mark.parametrize("name", sorted(EXPECTED_PAIRS))
def test_student_and_solution_share_their_checks(name: str):
    student = nbformat.read(ASSIGNMENTS / name, as_version=4)
    solution = nbformat.read(SOLUTIONS / name, as_version=4)
    checks_student = [c for c in student.cells if "check" in _tags(c)]
    checks_solution = [c for c in solution.cells if "check" in _tags(c)]
    assert checks_student, "an assignment has check cells"
    assert [c.source for c in checks_student] == [c.source for c in checks_solution], \
        "the student version checks exactly what the solution passes"
    assert all("assert(" in c.source for c in checks_solution), "check cells are written with assert"
    assert not [c.source for c in checks_solution if "raises-exception" in _tags(c)], \
        "every check cell of a solution passes"
    assert any("raises-exception" in _tags(c) for c in checks_student), \
        "some checks fail on the skeleton (tagged raises-exception)"
    # the task text is the same in both versions
    assert [c.source for c in student.cells if c.cell_type == "markdown"] == \
        [c.source for c in solution.cells if c.cell_type == "markdown"]
    assert len(student.cells) == len(solution.cells)


@pytest.mark.parametrize("path", NOTEBOOK_PATHS, ids=_id)
def test_stored_outputs_come_from_the_build_script(path: Path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert [c.execution_count for c in code] == list(range(1, len(code) + 1)), \
        "every cell executed once, in order (run notebooks/build.py)"
    assert "widgets" not in nb.metadata, "no widget state is stored"
    for cell in code:
        assert "execution" not in cell.metadata, "no execution timings are stored"
        for out in cell.outputs:
            model = out.get("data", {}).get("application/vnd.jupyter.widget-view+json")
            if model is not None:
                assert "0x" not in out.data["text/plain"].replace("object at 0x0", "")


def test_html_lecture_page_highlights_jointlang(tmp_path: Path):
    source = SOLUTIONS / "03_simple_trajectory.ipynb"
    subprocess.run(
        [sys.executable, "-m", "jupyter", "nbconvert", "--to", "html", "--output-dir", str(tmp_path), str(source)],
        check=True, capture_output=True, text=True, timeout=240,
    )
    html = (tmp_path / "03_simple_trajectory.html").read_text(encoding="utf-8")
    # Pygments token classes of the JointLang lexer: types, built-ins, numbers, comments, magics
    assert '<span class="kt">matrix</span>' in html
    assert '<span class="nb">PushJointPoly</span>' in html
    assert '<span class="nb">StartTimer</span>' in html
    assert '<span class="mi">90</span>' in html
    assert '<span class="c1">// check: where the arm ended</span>' in html
    assert '<span class="kp">%arm</span>' in html
    # the plots of the run and the task text
    assert html.count("data:image/png;base64,") >= 3
    assert "Assignment 1: a simple trajectory" in html
