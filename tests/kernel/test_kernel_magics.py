"""The magics of the issue, through the kernel."""

import pytest
from kernel_harness import execute, ok


def test_whos_lists_name_type_and_value(kernel):
    ok(execute(kernel, "int n = 3;\nmatrix A = [1 2; 3 4];\nstring s = \"hi\";"))
    lines = ok(execute(kernel, "%whos")).stdout.splitlines()
    assert lines[0].split() == ["Name", "Type", "Value"]
    rows = {line.split()[0]: line.split()[1:] for line in lines[1:]}
    assert rows["n"] == ["int", "3"]
    assert rows["A"][:2] == ["matrix", "2x2"]
    assert rows["s"] == ["string", "hi"]


def test_whos_with_no_variables_says_so(kernel):
    assert ok(execute(kernel, "%whos")).stdout == "no variables\n"


def test_reset_forgets_variables(kernel):
    ok(execute(kernel, "int gone = 1;"))
    ok(execute(kernel, "%reset"))
    result = execute(kernel, "gone")
    assert result.reply["status"] == "error" and "'gone' is not declared" in result.error_text


def test_arm_magic_loads_a_shipped_arm(kernel):
    from jointlang_kernel.robot.models import available_arms

    name = next(n for n in available_arms() if n != "two_link_planar")
    result = ok(execute(kernel, f"%arm {name}"))
    assert f"arm '{name}' loaded" in result.stdout
    assert kernel.jl_session.robot.arm.name


def test_arm_magic_with_an_unknown_name_lists_the_shipped_arms(kernel):
    result = execute(kernel, "%arm no_such_arm")
    assert result.reply["status"] == "error"
    assert "there is no arm called 'no_such_arm'" in result.error_text
    assert "two_link_planar" in result.error_text


def test_a_magic_error_points_at_the_argument_in_the_cell(kernel):
    result = execute(kernel, "int a = 1;\n  %arm nope\nint b = 2;")
    lines = result.error_text.split("\n")
    assert lines[0].startswith(f"In[{result.reply['execution_count']}]:2:8: error: there is no arm called 'nope'")
    assert lines[1:3] == ["    2 |   %arm nope", "      |        ^^^^"]


def test_a_magic_error_puts_the_caret_under_the_word_it_names(kernel):
    lines = execute(kernel, "%pose 10 ten").error_text.split("\n")
    assert ":1:10: error: %pose: 'ten' is not a number" in lines[0]
    assert lines[2] == "      |          ^^^"


def test_an_arm_file_error_points_at_the_file_argument(kernel, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nlength_unit = "cm"\ndt = 0.1\nfoo = 1\n')
    result = execute(kernel, f"%arm {bad}")
    lines = result.error_text.split("\n")
    assert ":1:6: error: unknown key 'foo'" in lines[0]
    assert lines[2] == "      |      " + "^" * len(str(bad))


def test_pose_magic_checks_the_joint_count(kernel):
    result = execute(kernel, "%pose 10 20 30 40 50 60 70 80 90")
    assert result.reply["status"] == "error"
    assert "%pose needs" in result.error_text and "hint: usage: %pose" in result.error_text
    assert "is not a number" in execute(kernel, "%pose ten").error_text


def test_trace_magic_takes_on_off_or_keep(kernel):
    result = execute(kernel, "%trace maybe")
    assert result.reply["status"] == "error"
    assert "%trace takes 'on', 'off' or 'keep'" in result.error_text


def test_trace_keep_draws_and_keeps_earlier_traces_until_trace_on(kernel):
    robot = kernel.jl_session.robot
    ok(execute(kernel, "%trace keep"))
    assert robot.trace and robot.keep_traces
    ok(execute(kernel, "%trace on"))
    assert robot.trace and not robot.keep_traces
    ok(execute(kernel, "%trace keep\n%trace off"))
    assert not robot.trace and not robot.keep_traces


def test_help_of_trace_says_how_to_keep_earlier_traces(kernel):
    out = ok(execute(kernel, "%help trace")).stdout
    assert "%trace on|off|keep" in out and "fresh trace" in out and "earlier runs" in out


def test_export_magic_checks_its_arguments(kernel):
    assert "%export takes 'm' or 'html'" in execute(kernel, "%export pdf out.pdf").error_text


def test_help_of_a_builtin_shows_signature_and_doc(kernel):
    assert ok(execute(kernel, "%help sqrt")).stdout.startswith("double sqrt(double x)")


@pytest.mark.parametrize("asked", ["?PushJointPoly", "PushJointPoly?", "help PushJointPoly", "  ? PushJointPoly  "])
def test_question_marks_and_help_show_the_help_as_percent_help_does(kernel, asked):
    want = ok(execute(kernel, "%help PushJointPoly")).stdout
    assert want.startswith("void PushJointPoly(int joint, matrix c, double duration)")
    assert ok(execute(kernel, asked)).stdout == want


def test_help_without_a_name_lists_magics_and_builtins(kernel):
    out = ok(execute(kernel, "%help")).stdout
    assert "%lsmagic" in out and "atan2" in out


def test_help_of_an_unknown_name_is_an_error_with_a_hint(kernel):
    result = execute(kernel, "%help frob")
    assert "'frob' is not a built-in, magic, function or keyword" in result.error_text
    assert "hint: %help with no name" in result.error_text


def test_magics_that_take_no_arguments_reject_them(kernel):
    for name in ("view", "dh", "plot", "reset"):
        assert f"%{name} takes no arguments" in execute(kernel, f"%{name} extra").error_text


def test_speed_paces_runs_only_while_a_live_view_is_shown(kernel):
    from jointlang_kernel.pacing import Pacing

    kernel.pacing = Pacing({})
    ok(execute(kernel, "%speed 4"))
    robot = kernel.jl_session.robot
    assert robot.pace is None                      # headless: full speed
    ok(execute(kernel, "%view"))
    assert robot.pace == 0.25
    ok(execute(kernel, "%speed max"))
    assert robot.pace is None


def test_environment_max_speed_overrides_a_live_view(kernel):
    ok(execute(kernel, "%speed 2\n%view"))
    assert kernel.jl_session.robot.pace is None


def test_the_view_speed_control_and_percent_speed_are_one_setting(kernel):
    from jointlang_kernel.pacing import Pacing

    kernel.pacing = Pacing({})
    ok(execute(kernel, "%speed 3\n%view"))
    from jointlang_kernel.viewer.panel import _panels

    panel = _panels[kernel.jl_session.robot][-1]
    assert panel.controls.speed == "3x"
    content = {"type": "speed", "label": "0.5x"}  # as the browser sends the menu's choice
    panel.controls.comm.handle_msg({"content": {"data": {"method": "custom", "content": content}}, "buffers": []})
    kernel.iopub_socket.take()          # the widget's own update, outside any request
    assert panel.controls.speed == "0.5x" and panel.controls.status == ""
    assert kernel.jl_session.robot.pace == 2.0
    assert ok(execute(kernel, "%speed")).stdout == "speed: 0.5x\n"
    ok(execute(kernel, "%speed 4"))
    assert panel.controls.speed == "4x" and kernel.jl_session.robot.pace == 0.25


def test_queues_lists_what_is_pending_per_joint_and_clear_empties_it(kernel):
    assert ok(execute(kernel, "%queues")).stdout == "no polynomials are queued\n"
    pushed = ok(execute(kernel, "PushJointPoly(2, [0, 60, -20], 3);\nPushJointPoly(2, [5], 0.5);\nStopTimerAt(2);"))
    assert pushed.stderr.count("warning: ") == 1
    assert ok(execute(kernel, "%queues")).stdout == (
        "joint 2 (elbow): 2 polynomials, 3.5 s in all\n"
        "  t = 0 to 3 s (3 s): c = [0, 60, -20]\n"
        "  t = 3 to 3.5 s (0.5 s): c = [5]\n"
        "(times are from the next StartTimer(); c is lowest order first; %queues clear discards them)\n"
        "StopTimerAt(2) is set for the next run\n")
    assert ok(execute(kernel, "%queues clear")).stdout == "discarded 2 polynomials; the queues are empty\n"
    assert ok(execute(kernel, "%queues")).stdout == "no polynomials are queued\n"
    assert ok(execute(kernel, "%queues clear")).stdout == "the queues were already empty\n"
    result = execute(kernel, "%queues all")
    assert "%queues takes nothing or 'clear'" in result.error_text and ":1:9:" in result.error_text


def test_the_never_called_warning_is_one_stderr_line_and_does_not_repeat(kernel):
    first = ok(execute(kernel, "PushJointPoly(1, [10], 1);"))
    assert first.stderr == ("warning: polynomials were pushed but StartTimer() was never called, so the arm did not "
                            "move: StartTimer() (in this cell or a later one) runs them, %queues clear discards them\n")
    assert ok(execute(kernel, "int later = 1;")).stderr == ""
    assert ok(execute(kernel, "%queues clear\nint after = 2;")).stderr == ""


def test_a_cell_that_fails_before_its_run_leaves_the_queues_as_they_were(kernel):
    result = execute(kernel, "PushJointPoly(1, [10], 1);\nint x = 1 / 0;\nStartTimer();")
    assert result.reply["status"] == "error" and result.stderr == ""
    assert result.error_text.splitlines()[-1] == (
        "note: the polynomial this cell pushed was discarded: it stopped with this error before its run "
        "started (%queues lists what is still queued)")
    assert ok(execute(kernel, "%queues")).stdout == "no polynomials are queued\n"


def test_held_back_joints_are_noted_on_stderr_as_warnings(kernel):
    """90 deg/s for 1 s, limit 180: wanted accelerations 900, 720, 540, 360 are cut, 180 is not (4 ticks),
    the same braking after t = 1 (4 more): 0.8 s. The ramps lose 22.5 deg and gain it back: it ends at 90."""
    result = ok(execute(kernel, "PushJointPoly(1, [90], 1);\nStartTimer();\nprintf(\"started\\n\");"))
    assert result.stdout == "started\n"
    assert result.stderr == ("warning: joint 1 (shoulder) was held back by its 180°/s² limit for 0.8 s and ended "
                             "0.0° from where its polynomials lead (90.0°)\n")


def test_export_m_magic_creates_missing_folders(kernel, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    kernel._session = None                      # a session whose working directory is tmp_path
    ok(execute(kernel, "PushJointPoly(1, [10], 0.2);\nStartTimer();"))
    assert ok(execute(kernel, "%export m results/run.m")).stdout == "wrote results/run.m\n"
    assert "cmd_vel = [" in (tmp_path / "results" / "run.m").read_text()
