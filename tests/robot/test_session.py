"""The interface built-ins inside programs, run through a Session."""

import os
import stat
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from jointlang_kernel.errors import JointLangError, LimitSwitchError
from jointlang_kernel.robot.events import RobotObserver
from jointlang_kernel.session import Session

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

NAMES = ["PushJointPoly", "StartTimer", "StopTimerAt", "Wait", "GetTime", "GetJointAngle", "GetJointVelocity",
         "GetHandPosition", "NumJoints", "SetJointAngle", "Trace", "Plot", "ExportM"]


def test_every_interface_builtin_is_known_with_its_signature_and_doc(session):
    builtins = session.interpreter.builtins
    for name in NAMES:
        assert builtins[name].doc.strip()
    assert builtins["PushJointPoly"].signature == "void PushJointPoly(int joint, matrix c, double duration)"
    assert builtins["GetHandPosition"].signature == "matrix GetHandPosition()"


def test_assignment_1_reaches_its_end_pose(session, sink):
    session.execute((EXAMPLES / "assignment1.jc").read_text(), "assignment1.jc")
    rec = session.robot.recording
    assert len(rec) == 31 and rec.end_reason == "done"
    # the trapezoid rule on the quadratic velocity is 0.1 degree short (h^2/12 * |v''| * tf)
    np.testing.assert_allclose(rec.pos[-1], [89.9, 0.2], atol=1e-9)
    assert len(sink.figures) == 3 and all(isinstance(f, Figure) for f in sink.figures)
    assert sink.warnings == []


def test_assignment_2_visits_the_three_points(session):
    session.execute((EXAMPLES / "assignment2.jc").read_text(), "assignment2.jc")
    rec = session.robot.recording
    for t, point in ((3.0, (40, 40)), (6.0, (0, 40)), (9.0, (-40, 40))):
        k = int(round(t / 0.1))
        np.testing.assert_allclose(rec.hand[k, :2], point, atol=0.2)


def test_program_statements_take_no_time_and_the_run_finishes_after_main(session, sink):
    session.execute("""
void main() {
    PushJointPoly(1, [10], 0.5);
    printf("%f\\n", GetTime());
    StartTimer();
    printf("%f\\n", GetTime());
}""")
    assert sink.out == ["0.000000\n", "0.000000\n"]
    # 10 deg/s until t = 0.5, then one braking tick (a = -100 deg/s^2) to rest at 0.6
    assert session.robot.recording.duration == pytest.approx(0.6)


def test_wait_and_the_getters_inside_a_program(session, sink):
    session.execute("""
void main() {
    SetJointAngle(2, 90);
    PushJointPoly(1, [10; 0], 1.0);
    StartTimer();
    Wait(0.3);
    printf("%.3f %.3f %.3f %d\\n", GetTime(), GetJointAngle(1), GetJointVelocity(1), NumJoints());
    matrix h = GetHandPosition();
    printf("%.6f %.6f %.6f\\n", h[1,1], h[2,1], h[3,1]);
}""")
    assert sink.out[0] == "0.300 2.500 10.000 2\n"
    q1 = np.radians(2.5)
    x, y = 35 * np.cos(q1) + 35 * np.cos(q1 + np.pi / 2), 35 * np.sin(q1) + 35 * np.sin(q1 + np.pi / 2)
    assert sink.out[1] == f"{x:.6f} {y:.6f} 0.000000\n"


@pytest.mark.parametrize("code, words", [
    ("PushJointPoly(3, [1], 1);", ["no joint 3", "joints 1 to 2"]),
    ("PushJointPoly(0, [1], 1);", ["no joint 0"]),
    ("PushJointPoly(1, [1, 2; 3, 4], 1);", ["row or column vector", "2x2"]),
    ("PushJointPoly(1, [1], 0);", ["duration", "positive"]),
    ("StartTimer(); StartTimer();", ["already called"]),
    ("StartTimer(); SetJointAngle(1, 5);", ["while a run is in progress"]),
    ("SetJointAngle(1, 500);", ["range is -180 to 180"]),
    ("Wait(1);", ["StartTimer"]),
    ("GetJointAngle(7);", ["joints 1 to 2"]),
    ("StopTimerAt(-1);", ["0 or more"]),
    ('ExportM("../x.m");', ["inside the working directory"]),
])
def test_misuse_is_a_located_jointlang_error(session, code, words):
    with pytest.raises(JointLangError) as info:
        session.execute(f"void main() {{\n    {code}\n}}", "prog.jc")
    text = info.value.render()
    assert text.startswith("prog.jc:2:")
    for w in words:
        assert w in text


def test_plot_during_a_run_waits_for_the_run_to_end(session, sink):
    session.execute("""
void main() {
    PushJointPoly(1, [10], 1.0);
    StartTimer();
    Plot();
    ExportM("run.m");
}""")
    assert len(sink.figures) == 3
    lines = sink.figures[0].axes[0].get_lines()
    assert len(lines[0].get_xdata()) == 12   # t = 0 .. 1.0 moving, 1.1 at rest
    text = (session.workdir / "run.m").read_text()
    assert text.count("\n", text.index("t = ["), text.index("];")) == 13  # the opening line + 12 samples


def test_plot_in_a_later_cell_shows_the_last_run(session, sink):
    session.execute("PushJointPoly(1, [10], 0.2); StartTimer();", cell=True)
    session.execute("Plot();", cell=True)
    assert len(sink.figures) == 3


def test_plot_without_any_run_is_a_warning(session, sink):
    session.execute("Plot();", cell=True)
    assert sink.figures == [] and "no run was recorded" in sink.warnings[0]


def test_pushing_without_start_timer_warns(session, sink):
    session.execute("void main() { PushJointPoly(1, [10], 1.0); }")
    assert len(sink.warnings) == 1 and "StartTimer() was never called" in sink.warnings[0]


def test_a_limit_trip_still_exports_and_plots_the_recording(session, sink):
    with pytest.raises(LimitSwitchError) as info:
        session.execute("""
void main() {
    ExportM("trip.m");
    Plot();
    PushJointPoly(1, [100], 5.0);
    StartTimer();
}""", "trip.jc")
    assert "joint 1 (shoulder) tripped its upper limit switch (180 deg)" in info.value.message
    assert (session.workdir / "trip.m").exists() and len(sink.figures) == 3
    with pytest.raises(JointLangError, match="cannot start"):
        session.execute("StartTimer();", cell=True)
    session.execute("SetJointAngle(1, 0); StartTimer();", cell=True)


def test_a_trip_during_wait_points_at_the_wait(session):
    with pytest.raises(LimitSwitchError) as info:
        session.execute("void main() {\n    PushJointPoly(1, [100], 5.0);\n    StartTimer();\n    Wait(5);\n}", "w.jc")
    assert info.value.span.line == 4


def test_runtime_error_after_start_timer_lets_the_arm_finish_its_run(session):
    with pytest.raises(JointLangError, match="no joint 9"):
        session.execute("void main() {\n    PushJointPoly(1, [10], 0.5);\n    StartTimer();\n    GetJointAngle(9);\n}")
    assert not session.robot.running and session.robot.recording.duration == pytest.approx(0.6)


def test_load_arm_and_reset(session):
    arm = session.load_arm("puma560")
    assert session.robot.arm is arm and arm.n == 6
    session.execute("int n = NumJoints();", cell=True)
    assert session.interpreter.variables()[0].value == 6
    session.reset()
    assert session.interpreter.variables() == [] and session.robot.recording is None


def test_keyboard_interrupt_during_the_run_is_an_emergency_stop(session):
    from jointlang_kernel.errors import EmergencyStop

    class Interrupter(RobotObserver):
        def ticks(self, robot, start, stop):
            if stop - 1 == 3:
                raise KeyboardInterrupt

    session.robot.pace = 1e-9   # paced: one tick per block
    session.robot.observers.append(Interrupter())
    with pytest.raises(EmergencyStop):
        session.execute("void main() { PushJointPoly(1, [10], 5.0); StartTimer(); Plot(); }")
    rec = session.robot.recording
    assert rec.end_reason == "estop" and not session.robot.running
    assert len(rec) == 4 and session.robot.time == pytest.approx(0.3)
    assert session.robot.q[0] == rec.pos[-1, 0]


def test_warnings_go_to_stderr_by_default(tmp_path, capsys):
    Session(workdir=tmp_path).execute("PushJointPoly(1, [1], 1);", cell=True)
    assert "StartTimer() was never called" in capsys.readouterr().err


def test_plot_after_the_run_ended_in_the_same_program_shows_that_run(session, sink):
    session.execute("""
void main() {
    PushJointPoly(1, [10], 0.2);
    StopTimerAt(0.2);
    StartTimer();
    Wait(1);
    Plot();
}""")
    assert len(sink.figures) == 3
    assert len(sink.figures[0].axes[0].get_lines()[0].get_xdata()) == 3


def test_a_trip_after_the_program_ended_points_at_the_start_timer_call(session):
    code = "SetJointAngle(1, 150);\nPushJointPoly(1, [40], 2);\n  StartTimer();\nprintf(\"done\\n\");\n"
    with pytest.raises(LimitSwitchError) as info:
        session.execute(code, "cell.jc")
    err = info.value
    assert (err.span.line, err.span.col) == (3, 3)
    assert err.render().startswith("cell.jc:3:3: error: joint 1 (shoulder) tripped its upper limit switch")


# ---- queues a student can see and trust --------------------------------------------------------

MOVE_TO = """
void moveTo(double q1, double q2) {
    PushJointPoly(1, [q1 / 3], 3);
    PushJointPoly(2, [q2 / 3], 3);
}
"""


def test_a_cell_that_fails_before_its_run_discards_its_polynomials_and_says_so(session, sink):
    """Notebook 04's trap: main queued its first move, then stopped; the fixed main must run 9 s, not 12."""
    session.execute(MOVE_TO, "In[1]", cell=True)
    broken = ("void main() {\n    moveTo(30, -30);\n    double k = 1 / 0.0;\n    moveTo(0, -30);\n"
              "    moveTo(-30, 0);\n    StartTimer();\n}")
    with pytest.raises(JointLangError) as info:
        session.execute(broken, "In[2]", cell=True)
    text = info.value.render()
    assert text.startswith("In[2]:3:16: error: division by zero")
    assert text.splitlines()[-1] == ("note: the 2 polynomials this cell pushed were discarded: it stopped with this "
                                     "error before its run started (%queues lists what is still queued)")
    assert not session.robot.controller.pending and sink.warnings == []
    session.execute(broken.replace("1 / 0.0", "1 / 2.0"), "In[3]", cell=True)
    assert session.robot.recording.duration == pytest.approx(9.1)   # 3 moves of 3 s, one tick to rest


def test_a_failed_cell_keeps_what_earlier_cells_queued(session, sink):
    session.execute("PushJointPoly(1, [10], 1);", "In[1]", cell=True)
    with pytest.raises(JointLangError) as info:
        session.execute("PushJointPoly(1, [20], 1);\nStopTimerAt(0.5);\nGetJointAngle(9);", "In[2]", cell=True)
    assert "note: the polynomial this cell pushed was discarded" in info.value.render()
    assert [[seg.coeffs for seg in q] for q in session.queued()] == [[(10.0,)], []]
    assert session.robot.stop_time is None           # its StopTimerAt() went with it
    session.execute("StartTimer();", "In[3]", cell=True)
    assert session.robot.recording.duration == pytest.approx(1.1)


def test_an_error_after_the_run_started_discards_nothing(session):
    with pytest.raises(JointLangError) as info:
        session.execute("PushJointPoly(1, [10], 0.5);\nStartTimer();\nGetJointAngle(9);", "In[1]", cell=True)
    assert "note:" not in info.value.render() and session.robot.recording.duration == pytest.approx(0.6)


def test_a_program_that_fails_before_start_timer_shows_only_its_error(session, sink):
    """The CLI case (issue 12): no 'never called' warning before the real error, and no note either."""
    with pytest.raises(JointLangError) as info:
        session.execute("void main() {\n    PushJointPoly(1, [10], 1);\n    int x = 1 / 0;\n    StartTimer();\n}",
                        "prog.jc")
    assert sink.warnings == [] and "note:" not in info.value.render()


def test_an_interrupt_before_the_run_discards_the_cell_s_polynomials(session, sink):
    session.execute("PushJointPoly(1, [5], 1);", "In[1]", cell=True)
    original = session.robot.joint_index

    def interrupted_at_joint_2(joint):   # the SIGINT arrives while GetJointAngle(2) runs
        if joint == 2:
            raise KeyboardInterrupt
        return original(joint)

    session.robot.joint_index = interrupted_at_joint_2
    with pytest.raises(KeyboardInterrupt):
        session.execute("PushJointPoly(1, [10], 1);\nGetJointAngle(2);", "In[2]", cell=True)
    session.robot.joint_index = original
    assert sink.warnings[-1] == ("warning: the polynomial this cell pushed was discarded: it was interrupted "
                                 "before its run started (%queues lists what is still queued)")
    assert [[seg.coeffs for seg in q] for q in session.queued()] == [[(5.0,)], []]


def test_the_never_called_warning_comes_once_and_names_both_remedies(session, sink):
    session.execute("PushJointPoly(1, [10], 1);", "In[1]", cell=True)
    assert sink.warnings == ["warning: polynomials were pushed but StartTimer() was never called, so the arm did "
                             "not move: StartTimer() (in this cell or a later one) runs them, %queues clear "
                             "discards them"]
    session.execute("int a = 1;", "In[2]", cell=True)
    session.execute("int b = 2;", "In[3]", cell=True)
    assert len(sink.warnings) == 1
    session.execute("PushJointPoly(2, [10], 1);", "In[4]", cell=True)   # more were queued: say so again
    assert len(sink.warnings) == 2
    assert session.clear_queues() == 2 and not session.robot.controller.pending
    session.execute("int c = 3;", "In[5]", cell=True)
    session.execute("PushJointPoly(1, [10], 1);", "In[6]", cell=True)
    session.execute("StartTimer();", "In[7]", cell=True)
    session.execute("int d = 4;", "In[8]", cell=True)
    assert len(sink.warnings) == 3


def test_a_program_left_without_start_timer_gets_the_program_remedy(session, sink):
    session.execute("void main() { PushJointPoly(1, [10], 1.0); }", "prog.jc")
    assert sink.warnings == ["warning: polynomials were pushed but StartTimer() was never called, so the arm did "
                             "not move: call StartTimer() after pushing them"]


def test_queued_lists_the_segments_with_their_times(session):
    session.execute("PushJointPoly(2, [1, 2, 3], 1.5);\nPushJointPoly(2, [4], 0.5);\nStopTimerAt(4);", "In[1]", cell=True)
    first, second = session.queued()[1]
    assert (first.start, first.end, first.coeffs) == (0.0, 1.5, (1.0, 2.0, 3.0))
    assert (second.start, second.end, second.coeffs) == (1.5, 2.0, (4.0,))
    assert session.clear_queues() == 2
    assert session.queued() == [[], []] and session.robot.stop_time is None


# ---- ExportM and files ------------------------------------------------------------------------------

def test_export_m_creates_missing_folders_inside_the_working_directory(session):
    session.execute('PushJointPoly(1, [10], 0.2);\nStartTimer();\nExportM("results/week 3/run.m");', "In[1]", cell=True)
    assert (session.workdir / "results" / "week 3" / "run.m").read_text().startswith("% JointLang recording")


def test_a_file_system_error_of_export_m_points_at_the_call(session):
    (session.workdir / "results").write_text("a file where the folder should be")
    with pytest.raises(JointLangError) as info:
        session.execute('PushJointPoly(1, [10], 0.2);\nStartTimer();\n  ExportM("results/run.m");', "In[1]", cell=True)
    text = info.value.render()
    assert text.startswith("In[1]:3:3: error: cannot write 'results/run.m': ")
    assert str(session.workdir) not in text


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o027, 0o640), (0o002, 0o664)])
def test_exported_files_get_the_users_ordinary_permissions(session, umask, mode):
    old = os.umask(umask)
    try:
        session.execute('PushJointPoly(1, [10], 0.2);\nStartTimer();\nExportM("run.m");', "In[1]", cell=True)
    finally:
        os.umask(old)
    assert stat.S_IMODE((session.workdir / "run.m").stat().st_mode) == mode


def test_an_export_over_an_existing_file_keeps_its_permissions(session):
    target = session.workdir / "run.m"
    target.write_text("old")
    target.chmod(0o600)
    session.execute('PushJointPoly(1, [10], 0.2);\nStartTimer();\nExportM("run.m");', "In[1]", cell=True)
    assert stat.S_IMODE(target.stat().st_mode) == 0o600 and target.read_text().startswith("% JointLang")


def test_plot_with_nothing_to_show_warns_at_its_call(session, sink):
    session.execute("int a = 1;\n   Plot();", "In[1]", cell=True)
    assert sink.warnings == ["In[1]:2:4: warning: Plot() had nothing to show: no run was recorded (call StartTimer())"]


def test_the_language_reference_example_of_when_the_arm_moves(session, sink):
    import re

    reference = (Path(__file__).resolve().parents[2] / "docs" / "language.md").read_text()
    program = re.search(r"\*\*When the arm moves\.\*\*.*?```c\n(.*?)```", reference, re.S).group(1)
    session.execute(program, "language.md", cell=True)
    assert sink.out == ["0\n", "1\n"] and sink.warnings == []
    assert session.robot.recording.duration == 2.1 and session.robot.q[0] == pytest.approx(20.0)


def test_a_shipped_arm_is_loaded_when_a_program_first_uses_it(session, sink):
    """A program that never touches the arm leaves it unloaded (and numpy unimported, tests/lang/
    test_lang_startup.py); the first use loads it at its home pose, as arms/two_link_planar.toml says."""
    session.execute("int x = 1;\nx = x + 1;", "In[1]", cell=True)
    assert session.robot.loaded is False
    session.execute('printf("%g %g\\n", GetJointAngle(1), GetJointAngle(2));', "In[2]", cell=True)
    assert session.robot.loaded is True
    assert "".join(sink.out) == "0 180\n" and sink.warnings == []


def test_an_arm_file_is_read_when_the_session_is_made_so_its_error_comes_first(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \"bad\"\n[[joints\n")
    with pytest.raises(JointLangError) as info:
        Session(str(bad), workdir=tmp_path)
    assert "not valid TOML" in info.value.render()
