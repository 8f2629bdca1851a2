"""The course notebooks, run as a new user would run them.

`pytest --nbval` compares the tours' and solutions' stored outputs cell by cell
(the student versions have none); these tests check what nbval does not: every
notebook runs top to bottom on a fresh ``jointlang`` kernel started in a copy of
the notebook's own folder (as JupyterLab starts it) with no error outside the cells
tagged ``raises-exception``; those tagged cells really do fail; a student version
writes no file beside itself; the solution and student versions are what
``notebooks/build.py`` makes from the nbgrader source (the executed source, and
nbgrader's release); and ``jupyter nbconvert --to html`` of a solution is a
lecture page with the JointLang cells highlighted by the Pygments lexer.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from course_build import build
from kernels import ANSI

pytestmark = [pytest.mark.slow, pytest.mark.notebooks]

REPO = Path(__file__).resolve().parents[2]
NOTEBOOKS = REPO / "notebooks"
ASSIGNMENTS = NOTEBOOKS / "assignments"
SOLUTIONS = NOTEBOOKS / "solutions"
EXPECTED_PAIRS = {
    "03_simple_trajectory.ipynb",
    "04_multi_trajectory_path.ipynb",
    "05_pen_arm_letter.ipynb",
    "06_beyond_the_paper.ipynb",
    "07_see_locate_pick_place.ipynb",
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
    assert {f"{name}.ipynb" for name in build.assignment_names()} == EXPECTED_PAIRS, \
        "each assignment has its nbgrader source in notebooks/source/<name>/"


@pytest.mark.parametrize("path", NOTEBOOK_PATHS, ids=_id)
def test_notebook_runs_like_a_new_users(path: Path, tmp_path):
    # in a copy of the notebook's folder (its files, not its subfolders): what it writes stays there
    folder = tmp_path / path.parent.name
    shutil.copytree(path.parent, folder, ignore=lambda d, names: [n for n in names if (Path(d) / n).is_dir()])
    (folder / "assignment1.m").unlink(missing_ok=True)
    nb = nbformat.read(path, as_version=4)
    assert nb.metadata["kernelspec"] == {"name": "jointlang", "display_name": "JointLang", "language": "jointlang"}
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    files_before = sorted(p.name for p in folder.iterdir())
    client = NotebookClient(
        nb, kernel_name="jointlang", timeout=300, allow_errors=True, record_timing=False,
        store_widget_state=False, resources={"metadata": {"path": str(folder)}},
    )
    client.execute()
    if path.parent == ASSIGNMENTS:
        assert sorted(p.name for p in folder.iterdir()) == files_before, \
            "the unfinished skeleton writes no file beside the student notebook"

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
        if str(REPO) in _text(cell) or str(folder) in _text(cell):
            problems.append(f"cell {index} shows an absolute path:\n{_text(cell)}")
    assert not problems, "\n\n".join(problems)
    if path == SOLUTIONS / "03_simple_trajectory.ipynb":
        # ExportM("assignment1.m") wrote the run beside the notebook, as a MATLAB/Octave script
        script = (folder / "assignment1.m").read_text()
        for name in ("t", "pos", "vel", "acc", "hand"):
            assert f"\n{name} = [" in script
        assert "plot(" in script


def _shape(nb) -> list[tuple]:
    """What a notebook is apart from its outputs (and the tags build.py adds for nbval)."""
    return [(c.cell_type, c.get("id"), c.source,
             {k: v for k, v in c.metadata.items() if k != "tags"},
             [t for t in c.metadata.get("tags", []) if t not in build.STUDENT_TAGS])
            for c in nb.cells]


def _graded(nb) -> list:
    return [c for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade")]


@pytest.mark.parametrize("name", sorted(EXPECTED_PAIRS))
def test_the_solution_is_the_source_executed(name: str):
    source = nbformat.read(build.source_path(name.removesuffix(".ipynb")), as_version=4)
    solution = nbformat.read(SOLUTIONS / name, as_version=4)
    released = build.without_hidden_tests(nbformat.read(build.source_path(name.removesuffix(".ipynb")), as_version=4))
    assert _shape(solution) == _shape(released), "notebooks/solutions/ drifted from notebooks/source/: run notebooks/build.py"
    text = "\n".join(c.source + "".join(o.get("text", "") for o in c.get("outputs", [])) for c in solution.cells)
    assert "HIDDEN TESTS" not in text, "a solution given to students holds no hidden test, in code or output"
    assert all(c.get("outputs") == [] for c in source.cells if c.cell_type == "code"), "sources keep no outputs"


@pytest.fixture(scope="module")
def fresh_releases(tmp_path_factory) -> dict[str, Path]:
    """nbgrader's release of every source, made now (in-process: one nbgrader start-up for all)."""
    return build.releases(build.assignment_names(), tmp_path_factory.mktemp("course"))


@pytest.mark.parametrize("name", sorted(EXPECTED_PAIRS))
def test_the_student_version_is_the_nbgrader_release(name: str, fresh_releases):
    release = nbformat.read(fresh_releases[name.removesuffix(".ipynb")], as_version=4)
    student = nbformat.read(ASSIGNMENTS / name, as_version=4)
    assert _shape(student) == _shape(release), "notebooks/assignments/ drifted from notebooks/source/: run notebooks/build.py"
    code = [c for c in student.cells if c.cell_type == "code"]
    assert all(c.outputs == [] and c.execution_count is None for c in code), "no stored outputs of the skeleton"
    assert all("nbval-ignore-output" in c.metadata["tags"] for c in code)
    assert any("not done yet" in c.source for c in code), "solutions are replaced by the stub"
    graded = _graded(student)
    assert graded and all("raises-exception" in c.metadata["tags"] for c in graded), \
        "every graded check fails on the skeleton, so the untouched release scores 0"


@pytest.mark.parametrize("name", sorted(EXPECTED_PAIRS))
def test_check_cells_use_the_check_built_ins(name: str):
    source = nbformat.read(build.source_path(name.removesuffix(".ipynb")), as_version=4)
    graded = _graded(source)
    assert graded
    for cell in graded:
        assert "assert(" not in cell.source, cell.source
        assert re.search(r"\b(check|checkBetween|checkAngle|checkMatrix|checkRun)\(", cell.source), cell.source
        points = cell.metadata["nbgrader"]["points"]
        assert f"({points} point" in cell.source.splitlines()[0], "the first line tells the student the points"
    # the task text is the same in the student version
    student = nbformat.read(ASSIGNMENTS / name, as_version=4)
    assert [c.source for c in student.cells if c.cell_type == "markdown"] == \
        [c.source for c in source.cells if c.cell_type == "markdown"]


@pytest.mark.parametrize("path", NOTEBOOK_PATHS, ids=_id)
def test_stored_outputs_come_from_the_build_script(path: Path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    if path.parent == ASSIGNMENTS:
        assert all(c.execution_count is None and c.outputs == [] for c in code)
        return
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
    assert '<span class="c1">// check: the run moved the arm from the start to the end pose (3 points)</span>' in html
    assert '<span class="nb">check</span>' in html
    assert '<span class="kp">%arm</span>' in html
    # the plots of the run and the task text
    assert html.count("data:image/png;base64,") >= 3
    assert len(re.findall(r'<img[^>]+src="data:image/svg\+xml;base64,', html)) == 1   # the %view's stored picture
    assert "Assignment 1: a simple trajectory" in html
