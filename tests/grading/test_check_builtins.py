"""check, checkBetween and checkMatrix, the built-ins of graded check cells, in a real jointlang kernel
(jupyter_client): what a student sees when a check passes, when it fails, and the release's stub."""

from __future__ import annotations

import kernels
import pytest
from course_config import is_warning

REPO = kernels.REPO
STUB = '// YOUR CODE HERE\nassert(0, "not done yet: write your code here, in place of this line");'


@pytest.fixture(scope="module")
def kernel_pair(tmp_path_factory):
    manager, kc = kernels.start("jointlang", REPO, tmp_path_factory.mktemp("ipython"))
    yield manager, kc
    kc.stop_channels()
    manager.shutdown_kernel(now=True)


@pytest.fixture(scope="module")
def client(kernel_pair):
    return kernel_pair[1]


def run(kc, code: str) -> dict:
    """stdout, stderr and the error text of one cell."""
    _, messages = kernels.run(kc, code)
    errors = [kernels.plain(m["content"]["traceback"]) for m in messages if m["msg_type"] == "error"]
    return {"stdout": kernels.stream(messages, "stdout"), "stderr": kernels.stream(messages, "stderr"),
            "error": errors[-1] if errors else ""}


def test_a_failing_check_says_what_went_wrong(client):
    out = run(client, "%arm two_link_planar\ncheck(\"joint 1 final angle\", GetJointAngle(1), 90, 0.5);")
    assert "joint 1 final angle: got 0, expected 90 ± 0.5" in out["error"]
    assert "<cell>" not in out["error"] or ":2:" in out["error"], "the error points at the check's line"
    assert "Traceback" not in out["error"]


def test_a_passing_check_prints_one_line(client):
    out = run(client, 'check("joint 1 final angle", 89.9, 90, 0.5);\n'
                      'checkBetween("ticks of the approach", 42, 11, 199);\n'
                      'checkMatrix("A", [1, 2; 3, 4], [1, 2; 3, 4.01], 0.05);')
    assert out == {"stdout": "✓ joint 1 final angle: 89.900\n✓ ticks of the approach: 42\n✓ A: 2x2, within 0.05\n",
                   "stderr": "", "error": ""}


@pytest.mark.parametrize("code, message", [
    ('checkMatrix("A for tf = 3", zeros(0, 0), eye(4), 1e-9);', "A for tf = 3: got a 0x0 matrix, expected 4x4"),
    ('checkMatrix("c1", [0; 0; 30; -6], [0; 0; 30; -20.0/3], 1e-9);',
     "c1: element (4,1) is -6, expected -6.66667 ± 1e-09"),
    ('checkBetween("lowest ink, y in cm", 30, 35, 60);', "lowest ink, y in cm: got 30, expected between 35 and 60"),
    ('check("run time in s", 3.1, 3, 0.05);', "run time in s: got 3.100, expected 3 ± 0.05"),
    ('check("x", 1, 1, -1);', "check needs a tolerance of 0 or more, not -1"),
    ('checkBetween("x", 1, 2, 1);', "checkBetween needs low <= high, not 2 and 1"),
    ('checkMatrix("x", [1], [1], -0.5);', "checkMatrix needs a tolerance of 0 or more, not -0.5"),
])
def test_check_errors_read_as_sentences(client, code, message):
    out = run(client, code)
    assert message in out["error"], out["error"]
    assert "Traceback" not in out["error"] and "JointLangRuntimeError" not in out["error"]


def test_a_whole_number_is_shown_without_decimals(client):
    out = run(client, 'check("pixels of the block", 112, 112, 0);\ncheck("x", 0.5 + 0.25, 0.75, 0);')
    assert out["stdout"] == "✓ pixels of the block: 112\n✓ x: 0.750\n"


MOVE = ("%arm two_link_planar\n"
        "SetJointAngle(1, 0); SetJointAngle(2, 180);\n"
        "PushJointPoly(1, [0; 60; -20], 3); PushJointPoly(2, [0; -120; 40], 3);\n"
        "StartTimer(); Wait(3.2);\n")


def test_check_run_passes_a_run_from_the_start_to_the_end_and_shows_both_poses(client):
    out = run(client, MOVE + 'checkRun("the move", [0; 180], [90; 0], 0.5);')
    assert out["stdout"].endswith("\n✓ the move: from (0, 180) to (89.900, 0.200) in 3.2 s\n"), out
    assert out["error"] == ""


def test_check_run_rejects_a_pose_set_by_hand_before_the_run(client):
    out = run(client, "%arm two_link_planar\nSetJointAngle(1, 90); SetJointAngle(2, 0);\n"
                      "PushJointPoly(1, [0], 3); StartTimer(); Wait(3);\n"
                      'checkRun("the move", [0; 180], [90; 0], 0.5);')
    assert "the move: the run started with joint 1 at 90, expected 0 ± 0.5" in out["error"], out


def test_check_run_rejects_a_joint_set_by_hand_after_the_run(client):
    out = run(client, MOVE + "EndRun();\nSetJointAngle(1, 90);\n"
                      'checkRun("the move", [0; 180], [90; 0], 0.5);')
    assert "the move: joint 1 is at 90, but the run left it at 89.900: a joint was set by hand after the run" \
        in out["error"], out


def test_check_run_rejects_a_run_that_a_limit_switch_stopped(client):
    out = run(client, "%arm two_link_planar\nSetJointAngle(1, 170); PushJointPoly(1, [20], 2); StartTimer();")
    assert "tripped its upper limit switch" in out["error"]
    out = run(client, "SetJointAngle(1, 170);\n"
                      'checkRun("the move", [170; 0], zeros(0, 0), 0.5);')
    assert "the move: the run was stopped: joint 1 (" in out["error"], out


def test_check_run_without_a_run_says_so(client):
    out = run(client, '%arm two_link_planar\ncheckRun("the move", [0; 0], [0; 0], 0.5);')
    assert "the move: no run was recorded" in out["error"], out
    out = run(client, 'checkRun("the move", [0; 0; 0], [0; 0], 0.5);')
    assert "checkRun needs `start` as 2 joint values (2x1), not a 3x1 matrix" in out["error"], out


def test_end_run_ends_the_run_so_the_same_cell_can_set_joints_and_run_again(client):
    out = run(client, MOVE + "EndRun();\nprintf(\"ended at t = %g\\n\", GetTime());\n"
                      "SetJointAngle(1, 0); SetJointAngle(2, 180);\n"
                      "PushJointPoly(1, [0; 60; -20], 3); StartTimer(); Wait(1); EndRun();\n"
                      'checkRun("the second move", [0; 180], [23.3; 180], 1e-9);\nEndRun();')
    assert out["error"] == "", out
    assert out["stdout"].endswith("\nended at t = 3.2\n✓ the second move: from (0, 180) to (23.300, 180) in 1 s\n")


def test_get_run_hand_gives_the_hand_at_every_sample_of_the_run(client):
    out = run(client, MOVE + 'matrix h = GetRunHand();\nprintf("%d x %d, first (%.3f, %.3f), last y %.3f\\n", '
                      "rows(h), cols(h), h[1,1], h[2,1], h[2, cols(h)]);")
    # 3.2 s of 0.1 s ticks and the t = 0 sample; the hand at the base, then near the top (70 cm)
    assert out["stdout"].endswith("\n3 x 33, first (0.000, 0.000), last y 70.000\n"), out


def test_grip_with_nothing_in_reach_warns(client):
    out = run(client, "%arm scara_gripper\nGrip(1);")
    assert is_warning(out["stderr"]) and "Grip(1) closed the gripper on nothing" in out["stderr"], out
    assert out["error"] == ""


def test_every_warning_on_stderr_is_one_the_course_config_lets_pass(client):
    import re

    from traitlets.config.loader import PyFileConfigLoader

    pattern = PyFileConfigLoader("nbgrader_config.py", path=str(REPO / "notebooks")).load_config().IgnorePattern.pattern
    located = run(client, "int k;\nfor (k = 0; k < 1; k++);")          # the checker's, with its place
    unstarted = run(client, "%arm two_link_planar\nPushJointPoly(1, [1], 1);")   # the session's, without
    grip = run(client, "%arm scara_gripper\nGrip(1);")                  # a built-in's, at its call
    for out in (located, unstarted, grip):
        assert out["stderr"] and out["error"] == "", out
        assert re.search(pattern, out["stderr"]), out["stderr"]
    assert re.match(r"In\[\d+\]:2:24: warning: the ';' right after 'for \(...\)' is its whole body", located["stderr"])


def test_a_cell_nbgrader_restored_runs_with_its_note_line(client):
    out = run(client, "# This cell (id:check_A_and_b) was missing from the submission. It was added back by "
                      "nbgrader.\n\ncheck(\"x\", 1, 1, 0);")
    assert out == {"stdout": "✓ x: 1\n", "stderr": "", "error": ""}


def test_an_interrupted_cell_names_the_line_and_the_function(kernel_pair):
    manager, kc = kernel_pair
    msg_id = kernels.start_running(kc, "void spin(int n)\n{\n    while (n > 0) { n = n + 1; }\n}\nspin(1);",
                                   settle=0.5)
    manager.interrupt_kernel()
    messages = kernels.messages_until_idle(kc, msg_id)
    error = next(kernels.plain(m["content"]["traceback"]) for m in messages if m["msg_type"] == "error")
    assert "In[" in error and ":3:" in error.split("\n")[0], error
    assert "the cell was interrupted while running spin()" in error, error


def test_a_nan_never_passes(client):
    out = run(client, 'double nan = 1e308 * 10 - 1e308 * 10;\ncheck("x", nan, 1, 1e300);')
    assert "x: got nan, expected 1 ± 1e+300" in out["error"]


def test_the_release_stub_stops_with_not_done_yet(client):
    out = run(client, f"matrix derivative(matrix c)\n{{\n    matrix v;\n    {STUB.replace(chr(10), chr(10) + '    ')}\n"
                      "    return v;\n}\nderivative([1; 2])")
    assert "not done yet: write your code here, in place of this line" in out["error"]
    assert out["stderr"] == ""


def test_help_shows_the_check_docs(client):
    out = run(client, "%help checkMatrix")
    text = out["stdout"] + out["error"]
    assert "void checkMatrix(string what, matrix actual, matrix expected, double tol)" in text
    assert "element furthest from its expected value" in text


def test_the_language_reference_lists_the_check_built_ins():
    from jointlang_kernel.lang.builtins import STANDARD_BUILTINS

    readme = (REPO / "docs" / "language.md").read_text(encoding="utf-8")
    for name in ("check", "checkBetween", "checkMatrix"):
        assert f"| `{STANDARD_BUILTINS[name].signature}` |" in readme



def test_the_student_is_the_one_nbgrader_grades_else_the_hub_user_else_nobody(tmp_path):
    from jointlang_kernel.student import student_id, student_seed

    graded = tmp_path / "course" / "autograded" / "ada" / "07_see_locate_pick_place"
    assert student_id(graded, env={"JUPYTERHUB_USER": "bob"}) == "ada"
    assert student_id(tmp_path / "release" / "07", env={"JUPYTERHUB_USER": "bob"}) == "bob"
    assert student_id(tmp_path, env={}) == ""
    assert student_seed("") == 0
    assert student_seed("ada") != student_seed("bob")
    assert all(0 <= student_seed(s) < 1_000_000 for s in ("ada", "bob", "ünï"))


def test_student_seed_without_a_student_is_zero(client):
    out = run(client, 'printf("%d\\n", StudentSeed());')
    assert out["stdout"] == "0\n", out
