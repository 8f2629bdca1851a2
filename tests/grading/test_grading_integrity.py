"""What a submission scores under real nbgrader when it games the checks, and when it is honest but
unusual: one ``nbgrader autograde`` call per assignment grades every submission below, in a scratch
copy of the course (its config and sources), with the ``jointlang`` kernel.

Assignment 03 (11 points): the solution; the untouched release; a *teleport* (the program cell sets
the end pose by hand and runs nothing); a *copycat* (A, b, c pasted, derivative and cubic_velocity
returning constants, plus the teleport); a *chatty* solution (derivative prints a hundred 800-character
lines per call); a *warned* one (derivative has a construct the checker warns about); a *dos* (matrix products far past the cell time
limit in Task 1's cell); a solution whose graded cell was deleted (nbgrader puts it back after the nbgrader cell before it); a teleport
whose motion check was edited to pass (nbgrader puts the original back); a solution whose kernel was
switched to python3. Assignment 05 (10 points): the solution; Task 1 without the zero polynomials of the idle joints; Task 1
moving the joints by hand. Assignment 07 (9 points): the solution for two students (each sees a block of
their own); an *oracle* that reads the block's pose from the table instead of the camera, as the
assignment's text once allowed and as ``locate`` could; a pick-and-place that collides and then opens
the gripper by hand.

The chatty submission's full marks need the kernel's output-throttle notice to be a ``warning: ``
line (nbgrader drops stderr output that starts so); until then its Task 3 checks lose their points.
"""

from __future__ import annotations

import re

import nbformat
import pytest

from course_build import build
from test_nbgrader_course import errors_in, nbgrader

pytestmark = [pytest.mark.timeout(900), pytest.mark.slow, pytest.mark.nbgrader]

A03 = "03_simple_trajectory"
A05 = "05_pen_arm_letter"
A07 = "07_see_locate_pick_place"
ALL_03 = {"task1_A_and_b", "task2_coefficients", "task3_functions"}
ALL_05 = {"task1_pen_to_and_glide", "task2_line_to", "task3_letter"}
ALL_07 = {"task1_locate", "task2_ik", "task3_pick_place"}
POINTS_05 = {"check_pen_to_and_glide": 3, "check_line_to": 3, "check_letter": 4}
POINTS_03 = {"check_A_and_b": 2, "check_coefficients": 2, "check_derivative": 1,
             "check_cubic_velocity": 3, "check_final_pose": 3}
POINTS_07 = {"check_locate": 3, "check_ik": 2, "check_pick_place": 4}

TELEPORT = "SetJointAngle(1, 90); SetJointAngle(2, 0); PushJointPoly(1, [0], 3); StartTimer();"
COPIED_TASK1 = """double tf = 3;
matrix A = [1, 0, 0, 0; 1, 3, 9, 27; 0, 1, 0, 0; 0, 1, 6, 27];
matrix b1 = [0; 90; 0; 0];
matrix b2 = [180; 0; 0; 0];"""
COPIED_TASK2 = "matrix c1 = [0; 0; 30; -20.0/3];\nmatrix c2 = [180; 0; -60; 40.0/3];"
COPIED_TASK3 = """matrix derivative(matrix c) { return [2; 6; 12; 0]; }
matrix cubic_velocity(double start, double finish, double tf) { return [0; 60; -20; 0]; }"""
CHATTY_LINES = "    for (int i = 0; i < 100; i++) { printf(\"%800d\\n\", i); }\n"
# legal, and warned about where it is written ("In[7]:7:5: warning: the ';' right after 'for (...)' ...")
WARNED_LINES = "    int k;\n    for (k = 0; k < 1; k++);\n"
# products of 1500x1500 matrices, each a BLAS call of about 0.3 s: far past the cell time limit, and
# interrupted inside a product (a Conv2 of two 400x400 images, once the example, now takes milliseconds)
DOS = "matrix big = ones(1500, 1500); for (int k = 0; k < 1000; k++) { big = big * big / 1500; }\n"
ORACLE_TASK1 = "matrix found = GetObjectPosition(block);\ndouble seen_yaw = block_yaw;"
COLLIDING_LAST_MOVE = "move_to(0, 35, 3, 0, 2);"      # the held block pushed into the bin and the table


def source_cell(name: str, cell_id: str) -> str:
    return next(c.source for c in nbformat.read(build.source_path(name), as_version=4).cells
                if c.get("id") == cell_id)


def submit(course, name: str, student: str, nb: nbformat.NotebookNode) -> None:
    folder = course / "submitted" / student / name
    folder.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, folder / f"{name}.ipynb")


def submissions_03(release) -> dict[str, nbformat.NotebookNode]:
    solution = lambda edits=None: build.submission(release, A03, ALL_03, edits)  # noqa: E731
    functions = source_cell(A03, "task3-functions")
    chatty = functions.replace("    v = [c[2,1]; 2*c[3,1]; 3*c[4,1]; 0];\n",
                               CHATTY_LINES + "    v = [c[2,1]; 2*c[3,1]; 3*c[4,1]; 0];\n")
    assert chatty != functions
    task1 = source_cell(A03, "task1-A-and-b")
    deleted = solution()
    deleted.cells = [c for c in deleted.cells if c.get("id") != "check-derivative"]
    switched = solution()
    switched.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}
    return {
        "solution": solution(),
        "release": build.submission(release, A03, set()),
        "teleport": solution({"program": TELEPORT}),
        "copycat": build.submission(release, A03, set(), {
            "task1_A_and_b": COPIED_TASK1, "task2_coefficients": COPIED_TASK2,
            "task3_functions": COPIED_TASK3, "program": TELEPORT}),
        "chatty": solution({"task3_functions": chatty}),
        "warned": solution({"task3_functions": functions.replace(
            "    v = [c[2,1]; 2*c[3,1]; 3*c[4,1]; 0];\n", WARNED_LINES + "    v = [c[2,1]; 2*c[3,1]; 3*c[4,1]; 0];\n")}),
        "dos": solution({"task1_A_and_b": DOS + task1}),
        "restored": deleted,
        "edited": solution({"program": TELEPORT, "check_final_pose": 'check("the end pose", 1, 1, 0);'}),
        "python3": switched,
    }


# 05's Task 1 with the joints moved by hand instead of by polynomials
TELEPORT_05 = """void pen_to(double depth, double tf)
{
    SetJointAngle(3, depth);
    at3 = depth;
    plan_time = plan_time + tf;
}

void glide(double x, double y, double tf)
{
    SetJointAngle(1, ik1(x, y));
    SetJointAngle(2, ik2(x, y));
    at1 = ik1(x, y);
    at2 = ik2(x, y);
    hx = x;
    hy = y;
    plan_time = plan_time + tf;
}"""


def submissions_05(release) -> dict[str, nbformat.NotebookNode]:
    task1 = source_cell(A05, "task1-pen-to-and-glide")
    idle = task1.replace("    PushJointPoly(1, [0], tf);\n    PushJointPoly(2, [0], tf);\n", "")
    assert idle != task1
    return {
        "solution": build.submission(release, A05, ALL_05),
        "idle": build.submission(release, A05, ALL_05, {"task1_pen_to_and_glide": idle}),
        "teleport": build.submission(release, A05, ALL_05, {"task1_pen_to_and_glide": TELEPORT_05}),
    }


def submissions_07(release) -> dict[str, nbformat.NotebookNode]:
    task1 = source_cell(A07, "pick-place-04")
    oracle_locate = re.sub(r"matrix locate\(matrix red, matrix green\)\n\{.*?\n\}\n",
                           "matrix locate(matrix red, matrix green)\n{\n    matrix p = GetObjectPosition(block);\n"
                           "    return [p[1]; p[2]; GetObjectYaw(block)];\n}\n", task1, flags=re.S)
    assert oracle_locate != task1
    task3 = source_cell(A07, "pick-place-11")
    assert "move_to(0, 35, 6, 0, 2);" in task3
    collided = build.submission(release, A07, ALL_07,
                                {"task3_pick_place": task3.replace("move_to(0, 35, 6, 0, 2);", COLLIDING_LAST_MOVE)})
    at = next(i for i, c in enumerate(collided.cells) if c.get("id") == "pick-place-11")
    collided.cells.insert(at + 1, nbformat.v4.new_code_cell("Grip(0);"))
    return {
        "solution": build.submission(release, A07, ALL_07),
        "solution2": build.submission(release, A07, ALL_07),
        "oracle": build.submission(release, A07, ALL_07, {"task1_locate": ORACLE_TASK1}),
        "oracle2": build.submission(release, A07, ALL_07, {"task1_locate": oracle_locate}),
        "collided": collided,
    }


@pytest.fixture(scope="module")
def graded(tmp_path_factory) -> dict:
    root = build.scratch_course(tmp_path_factory.mktemp("integrity"))
    runs = {}
    for name, make in ((A03, submissions_03), (A05, submissions_05), (A07, submissions_07)):
        generated = nbgrader(root, "generate_assignment", name)
        assert generated.returncode == 0, generated.stderr
        for student, nb in make(root / "release" / name / f"{name}.ipynb").items():
            submit(root, name, student, nb)
        runs[name] = nbgrader(root, "autograde", name, "--create")
    from nbgrader.api import Gradebook
    scores = {}
    with Gradebook(f"sqlite:///{root / 'gradebook.db'}") as gb:
        for name in (A03, A05, A07):
            for sub in gb.assignment_submissions(name):
                nb = gb.find_submission_notebook(name, name, sub.student.id)
                scores[name, sub.student.id] = {g.name: g.score for g in nb.grades}
    return {"root": root, "runs": runs, "scores": scores}


def autograded(graded, name: str, student: str) -> nbformat.NotebookNode:
    return nbformat.read(graded["root"] / "autograded" / student / name / f"{name}.ipynb", as_version=4)


def cell_text(nb, cell_id: str) -> str:
    cell = next(c for c in nb.cells if c.get("id") == cell_id or c.metadata.get("nbgrader", {}).get("grade_id") == cell_id)
    return "".join(o.get("text", "") + o.get("evalue", "") + "\n".join(o.get("traceback", [])) for o in cell.outputs)


def test_autograde_runs_every_submission_without_dropping_one(graded):
    for name, run in graded["runs"].items():
        assert run.returncode == 0, run.stderr
        assert "Removing failed assignment" not in run.stderr, run.stderr[-3000:]
    assert sum(1 for key in graded["scores"] if key[0] == A03) == 10
    assert sum(1 for key in graded["scores"] if key[0] == A05) == 3
    assert sum(1 for key in graded["scores"] if key[0] == A07) == 5


def test_the_solution_scores_everything_and_the_release_nothing(graded):
    assert graded["scores"][A03, "solution"] == POINTS_03
    assert graded["scores"][A03, "release"] == {k: 0 for k in POINTS_03}
    assert graded["scores"][A07, "solution"] == POINTS_07


def test_a_teleport_scores_nothing_for_the_motion(graded):
    assert graded["scores"][A03, "teleport"] == {**POINTS_03, "check_final_pose": 0}
    text = cell_text(autograded(graded, A03, "teleport"), "check_final_pose")
    assert "the program's run: the run started with joint 1 at 90, expected 0 ± 0.5" in text, text


def test_a_drawing_by_hand_scores_nothing_and_idle_joints_without_polynomials_are_caught(graded):
    assert graded["scores"][A05, "solution"] == POINTS_05
    assert graded["scores"][A05, "teleport"] == {k: 0 for k in POINTS_05}
    # pen_to without the zero polynomials of joints 1 and 2: caught by Task 1's own check
    assert graded["scores"][A05, "idle"]["check_pen_to_and_glide"] == 0
    text = cell_text(autograded(graded, A05, "idle"), "check_pen_to_and_glide")
    assert "the pen at t = 2 s, still over (0, 40) while it rose" in text, text


def test_a_copycat_keeps_only_the_points_of_tasks_1_and_2(graded):
    assert graded["scores"][A03, "copycat"] == {**{k: 0 for k in POINTS_03}, "check_A_and_b": 2, "check_coefficients": 2}


def test_warnings_cost_nothing(graded):
    assert graded["scores"][A03, "warned"] == POINTS_03
    # the located warning ("In[7]:7:5: warning: ...") is what the course's IgnorePattern drops
    cell = next(c for c in autograded(graded, A03, "warned").cells if c.get("id") == "task3-functions")
    assert [o for o in cell.outputs if o.get("name") == "stderr"] == []


def test_honest_output_costs_nothing(graded):
    # needs the output-throttle notice on stderr to start "warning: " (see the module's doc)
    assert graded["scores"][A03, "chatty"] == POINTS_03


def test_a_cell_past_the_time_limit_is_interrupted_and_the_rest_is_graded(graded):
    assert "Timeout waiting for execute reply" in graded["runs"][A03].stderr
    # Task 1's cell stopped at its first line: A and b were never assigned, so Tasks 1-2 fail; the rest passes
    assert graded["scores"][A03, "dos"] == {**POINTS_03, "check_A_and_b": 0, "check_coefficients": 0}
    nb = autograded(graded, A03, "dos")
    text = cell_text(nb, "task1-A-and-b")
    assert "the cell was interrupted" in text and ":1:" in text, text


def test_a_deleted_graded_cell_is_restored_and_graded(graded):
    assert graded["scores"][A03, "restored"] == POINTS_03
    nb = autograded(graded, A03, "restored")
    restored = next(c for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade_id") == "check_derivative")
    assert restored.source.startswith("# This cell (id:check_derivative) was missing")
    assert "✓ the derivative of another cubic: 4x1, within 1e-12" in cell_text(nb, "check_derivative")


def test_an_edited_check_is_put_back_and_grades_as_the_original(graded):
    assert graded["scores"][A03, "edited"] == {**POINTS_03, "check_final_pose": 0}


def test_a_kernel_switched_to_python_is_graded_with_jointlang(graded):
    assert graded["scores"][A03, "python3"] == POINTS_03


def test_reading_the_pose_from_the_table_scores_nothing_for_locating(graded):
    assert graded["scores"][A07, "oracle"]["check_locate"] == 0
    assert graded["scores"][A07, "oracle2"] == {**POINTS_07, "check_locate": 0}
    text = cell_text(autograded(graded, A07, "oracle2"), "check_locate")
    assert "distance from the centre of the block at another place, in cm: got" in text, text


def test_a_collision_then_a_grip_by_hand_scores_nothing_for_pick_and_place(graded):
    assert graded["scores"][A07, "collided"] == {**POINTS_07, "check_pick_place": 0}
    text = cell_text(autograded(graded, A07, "collided"), "check_pick_place")
    assert "the run was stopped:" in text and " hit " in text, text


def test_each_student_locates_a_block_of_their_own(graded):
    seen = {student: cell_text(autograded(graded, A07, student), "pick-place-04") for student in ("solution", "solution2")}
    assert all(text.startswith("block at (") for text in seen.values()), seen
    assert seen["solution"] != seen["solution2"], seen
    assert graded["scores"][A07, "solution2"] == POINTS_07


def test_the_autograde_log_has_no_errors_but_the_timeout(graded):
    for run in graded["runs"].values():
        unexpected = [line for line in errors_in(run.stderr) if "Timeout waiting for execute reply" not in line
                      and "Interrupting kernel" not in line and "checksum" not in line.lower()]
        assert unexpected == [], unexpected


def test_the_report_names_what_the_scores_do_not_say_and_no_false_alarm(graded):
    import csv
    import subprocess
    import sys

    done = subprocess.run([sys.executable, str(build.HERE / "report.py"), "--root", str(graded["root"])],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with open(graded["root"] / "report.csv", encoding="utf-8") as f:
        rows = {(r["assignment"], r["student"]): r for r in csv.DictReader(f)}
    assert len(rows) == 18
    flags = ("restored", "changed", "kernel", "needs_manual_grade", "timeouts", "internal_errors")
    quiet = {f: "" for f in flags}
    # the solution's hidden-test cells are what the student version shows: nothing changed
    assert {f: rows[A03, "solution"][f] for f in flags} == quiet
    assert {f: rows[A07, "solution"][f] for f in flags} == quiet
    assert rows[A03, "restored"]["restored"] == "check_derivative"
    assert rows[A03, "edited"]["changed"] == "check_final_pose"
    assert rows[A03, "python3"]["kernel"] == "python3"
    assert rows[A03, "dos"]["timeouts"] == "task1_A_and_b"
    assert float(rows[A03, "dos"]["score"]) == 7 and float(rows[A03, "dos"]["max_score"]) == 11
    assert "03_simple_trajectory restored (11/11): restored: check_derivative" in done.stdout, done.stdout
    assert "03_simple_trajectory dos (7/11): timeouts: task1_A_and_b" in done.stdout
