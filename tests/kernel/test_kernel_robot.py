"""Runs, the e-stop, figures, exports and the live view through the kernel."""

from kernel_harness import execute, execute_interrupted, ok
from stored_views import stored_svg

MOVE = "matrix c = [10];\nPushJointPoly(1, c, 1.0);\nStopTimerAt(1.0);\nStartTimer();"


def value(result):
    return result.of_type("execute_result")[0]["content"]["data"]["text/plain"]


def test_a_run_moves_the_arm_and_the_state_persists(kernel):
    ok(execute(kernel, MOVE))
    assert float(value(ok(execute(kernel, "GetJointAngle(1)")))) > 5


def test_plot_magic_sends_png_figures_with_a_text_alt(kernel):
    ok(execute(kernel, MOVE))
    result = ok(execute(kernel, "%plot"))
    figures = result.of_type("display_data")
    assert figures
    for fig in figures:
        data = fig["content"]["data"]
        assert data["image/png"][:4] == "iVBO"       # base64 of the PNG signature
        assert data["text/plain"].startswith("<Figure")


def test_plot_builtin_in_a_cell_sends_figures(kernel):
    assert ok(execute(kernel, MOVE + "\nPlot();")).of_type("display_data")


def test_plot_magic_before_any_run_is_a_clear_error(kernel):
    result = execute(kernel, "%plot")
    assert result.reply["status"] == "error"
    assert "no run was recorded yet" in result.error_text and "hint:" in result.error_text


def test_export_m_magic_writes_the_script_in_the_working_folder(kernel, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ok(execute(kernel, MOVE))
    result = ok(execute(kernel, "%export m run.m"))
    assert (tmp_path / "run.m").read_text().strip()
    assert result.stdout == "wrote run.m\n"   # relative: stored notebook outputs carry no machine paths


def test_pose_and_trace_magics_drive_the_robot(kernel):
    ok(execute(kernel, "%pose 10 20"))
    assert float(value(ok(execute(kernel, "GetJointAngle(2)")))) == 20
    ok(execute(kernel, "%trace on"))
    assert kernel.jl_session.robot.trace is True
    ok(execute(kernel, "%trace off"))
    assert kernel.jl_session.robot.trace is False


def test_robot_builtins_complete_and_inspect(kernel):
    from kernel_harness import complete, inspect

    assert "PushJointPoly" in complete(kernel, "Push")["matches"]
    text = inspect(kernel, "PushJointPoly(", cursor_pos=3)["data"]["text/plain"]
    assert text.startswith("void PushJointPoly(int joint, matrix c, double duration)")


def test_interrupt_during_a_run_is_the_emergency_stop(kernel):
    from jointlang_kernel.pacing import Pacing

    kernel.pacing = Pacing({}, live_view=True)            # paced in real time, as with a live view
    kernel.pacing.apply(kernel.jl_session.robot)
    assert kernel.jl_session.robot.pace == 1.0
    result, latency = execute_interrupted(kernel, "matrix c = [10];\nPushJointPoly(1, c, 100.0);\nStopTimerAt(100.0);\nStartTimer();", after=0.4)
    assert result.reply["status"] == "error"
    assert result.reply["ename"] == "EmergencyStop"
    assert latency < 0.5
    robot = kernel.jl_session.robot
    assert 0 < len(robot.recording) < 1000                # the recording so far is kept
    angle = float(value(ok(execute(kernel, "GetJointAngle(1)"))))
    assert 0 < angle < 100 * 10                          # stopped where it was, not at the end
    assert float(value(ok(execute(kernel, "GetJointAngle(1)")))) == angle


def test_view_magic_displays_a_widget_over_a_comm(kernel):
    result = ok(execute(kernel, "%view"))
    shown, stored = result.of_type("display_data")  # the panel, then its stored picture (viewer/publish.py)
    assert "application/vnd.jupyter.widget-view+json" in shown["content"]["data"]
    assert stored_svg(stored["content"]["data"]).startswith("<svg")
    assert result.of_type("comm_open")
    model_id = shown["content"]["data"]["application/vnd.jupyter.widget-view+json"]["model_id"]
    assert model_id in kernel.comm_manager.comms


def test_dh_magic_displays_the_editor_widget(kernel):
    (shown,) = ok(execute(kernel, "%dh")).of_type("display_data")
    assert "application/vnd.jupyter.widget-view+json" in shown["content"]["data"]
