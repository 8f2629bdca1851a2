"""The course graded by nbgrader itself, in a scratch copy of notebooks/ (its config and sources).

One assignment (03) goes the whole way, with the real ``nbgrader`` commands and the ``jointlang``
kernel: generate_assignment, four submissions (the solution, the untouched release, a half-done
one, and one with an endless loop, a limit-switch trip and kernel warnings on stderr), autograde, generate_feedback; the
scores are read from the gradebook with nbgrader's Gradebook API.
"""

from __future__ import annotations

import html
import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from nbgrader.api import Gradebook

from course_build import build

REPO = Path(__file__).resolve().parents[2]

# the module's fixture runs four nbgrader commands (each a new Python process and kernels): on a loaded
# machine that can pass the suite's 300 s per test
pytestmark = [pytest.mark.timeout(900), pytest.mark.slow, pytest.mark.nbgrader]

NAME = "03_simple_trajectory"
ALL_TASKS = {"task1_A_and_b", "task2_coefficients", "task3_functions"}
POINTS = {"check_A_and_b": 2, "check_coefficients": 2, "check_derivative": 1,
          "check_cubic_velocity": 3, "check_final_pose": 3}
ENDLESS_TASK2 = """matrix c1;
matrix c2;
while (1) { }
c1 = A^-1 * b1;
c2 = A^-1 * b2;"""
# a student who edits the given program to go past joint 1's 180 deg limit switch
TRIPPING_PROGRAM = "finish1 = 250;\n"
# a correct derivative that also queues a move no run starts: the kernel warns on stderr after every
# cell that calls it, graded check cells included
SOLVED_DERIVATIVE = "    v = [c[2,1]; 2*c[3,1]; 3*c[4,1]; 0];\n"
STRAY_PUSH = "    PushJointPoly(2, [0], 0.5);\n"


def nbgrader(course: Path, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    env.pop("JOINTLANG_SPEED", None)          # the course config must set it for the grading kernels
    return subprocess.run([sys.executable, "-m", "nbgrader", *args], cwd=course, env=env,
                          capture_output=True, text=True, timeout=600)


def errors_in(log: str) -> list[str]:
    return [line for line in log.splitlines() if "| ERROR" in line or "Traceback" in line]


def submit(course: Path, student: str, nb: nbformat.NotebookNode) -> None:
    folder = course / "submitted" / student / NAME
    folder.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, folder / f"{NAME}.ipynb")


@pytest.fixture(scope="module")
def course(tmp_path_factory) -> dict:
    root = build.scratch_course(tmp_path_factory.mktemp("course"))
    generated = nbgrader(root, "generate_assignment", NAME)
    assert generated.returncode == 0, generated.stderr
    release = root / "release" / NAME / f"{NAME}.ipynb"
    program = next(c for c in nbformat.read(release, as_version=4).cells if c.get("id") == "program")
    submit(root, "ada", build.submission(release, NAME, ALL_TASKS))
    submit(root, "bob", build.submission(release, NAME, set()))
    submit(root, "cy", build.submission(release, NAME, {"task1_A_and_b", "task2_coefficients"}))
    graded = nbgrader(root, "autograde", NAME, "--create")
    functions = next(c.source for c in nbformat.read(build.source_path(NAME), as_version=4).cells
                     if c.get("id") == "task3-functions")
    assert SOLVED_DERIVATIVE in functions
    submit(root, "dee", build.submission(
        release, NAME, ALL_TASKS,
        {"task2_coefficients": ENDLESS_TASK2,
         "task3_functions": functions.replace(SOLVED_DERIVATIVE, SOLVED_DERIVATIVE + STRAY_PUSH),
         "program": program.source.replace("SetJointAngle(1, start1);", TRIPPING_PROGRAM + "SetJointAngle(1, start1);")}))
    # graded on its own: only this run waits out the course's cell timeout (nbgrader_config.py)
    stuck = nbgrader(root, "autograde", NAME, "--create", "--student=dee")
    feedback = nbgrader(root, "generate_feedback", NAME)
    return {"root": root, "release": release, "generate": generated, "autograde": graded,
            "stuck": stuck, "feedback": feedback}


def scores(root: Path, student: str) -> dict[str, float]:
    with Gradebook(f"sqlite:///{root / 'gradebook.db'}") as gb:
        nb = gb.find_submission_notebook(NAME, NAME, student)
        return {grade.name: grade.score for grade in nb.grades}


def test_the_release_has_stubs_and_no_hidden_tests(course):
    nb = nbformat.read(course["release"], as_version=4)
    text = "\n".join(c.source for c in nb.cells)
    assert "BEGIN SOLUTION" not in text and "HIDDEN TESTS" not in text
    assert "cubic_velocity(10, 30, 2)" not in text, "the hidden checks are not in the student version"
    assert text.count('assert(0, "not done yet: write your code here, in place of this line");') == 4
    assert "A^-1 * b1" not in text
    assert all(c.get("outputs") == [] for c in nb.cells if c.cell_type == "code")


def test_the_solution_scores_full_points_without_errors(course):
    assert course["autograde"].returncode == 0, course["autograde"].stderr
    assert errors_in(course["autograde"].stderr) == []
    assert scores(course["root"], "ada") == POINTS
    autograded = nbformat.read(course["root"] / "autograded" / "ada" / NAME / f"{NAME}.ipynb", as_version=4)
    graded = [c for c in autograded.cells if c.metadata.get("nbgrader", {}).get("grade")]
    assert len(graded) == len(POINTS)
    for cell in graded:
        assert [o.get("name") for o in cell.outputs] == ["stdout"], "a passing check prints only its ✓ lines"
        assert all(line.startswith("✓ ") for line in cell.outputs[0].text.splitlines())
    hidden = next(c for c in graded if c.metadata["nbgrader"]["grade_id"] == "check_cubic_velocity")
    assert "✓ distance travelled from 10 to 30 deg in 2 s: 20.000" in hidden.outputs[0].text, \
        "the hidden checks are put back and run at autograde"


def test_the_untouched_release_scores_zero(course):
    assert scores(course["root"], "bob") == {name: 0 for name in POINTS}


def test_a_half_done_submission_gets_partial_credit(course):
    assert scores(course["root"], "cy") == {**{name: 0 for name in POINTS}, "check_A_and_b": 2, "check_coefficients": 2}


def test_an_endless_loop_and_a_limit_switch_trip_cost_their_cells_only_and_warnings_nothing(course):
    stuck = course["stuck"]
    assert stuck.returncode == 0, stuck.stderr
    assert "Timeout waiting for execute reply" in stuck.stderr, "the endless cell was interrupted"
    # the loop left c1, c2 empty (their check fails), the trip stopped the run (the pose check fails);
    # every cell after them was still graded; the stray push's warnings (stderr) cost nothing
    assert scores(course["root"], "dee") == {**POINTS, "check_coefficients": 0, "check_final_pose": 0}
    autograded = nbformat.read(course["root"] / "autograded" / "dee" / NAME / f"{NAME}.ipynb", as_version=4)
    program = next(c for c in autograded.cells if c.get("id") == "program")
    assert "tripped its upper limit switch" in "".join(o.get("evalue", "") for o in program.outputs)


def feedback_page(root: Path, student: str) -> tuple[str, str]:
    """The feedback HTML and its text (tags stripped, entities decoded)."""
    page = (root / "feedback" / student / NAME / f"{NAME}.html").read_text(encoding="utf-8")
    return page, html.unescape(re.sub(r"<[^>]+>", "", page))


def test_feedback_pages_show_highlighted_code_and_each_failed_check(course):
    assert course["feedback"].returncode == 0, course["feedback"].stderr
    assert errors_in(course["feedback"].stderr) == []
    page, text = feedback_page(course["root"], "bob")
    assert '<span class="nb">checkMatrix</span>' in page, "JointLang is highlighted by its Pygments lexer"
    assert '<span class="kt">matrix</span>' in page
    assert "A for tf = 3: got a 0x0 matrix, expected 4x4" in text
    assert "not done yet: write your code here, in place of this line" in text
    assert re.search(r"Score: 0(\.0)? / 11(\.0)?", text), text[:400]
    _, half = feedback_page(course["root"], "cy")
    assert re.search(r"Score: 4(\.0)? / 11(\.0)?", half)
    assert "✓ A for tf = 3: 4x4, within 1e-09" in half


def test_the_course_config_sets_the_grading_limits():
    from traitlets.config.loader import PyFileConfigLoader

    config = PyFileConfigLoader("nbgrader_config.py", path=str(REPO / "notebooks")).load_config()
    assert 5 <= config.Execute.timeout <= 60
    assert config.Execute.interrupt_on_timeout is True
    assert config.IgnorePattern.enabled is True and config.IgnorePattern.pattern == r"^warning: "
    assert "jointlang" in config.ClearSolutions.code_stub
    assert os.environ.get("JOINTLANG_SPEED") == "max", "the config sets the speed for the kernels it starts"
