"""The magics of the issue, through the kernel."""

from kernel_harness import execute


def ok(result):
    assert result.reply["status"] == "ok", result.error_text
    return result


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
    assert "1:1:" in result.error_text and "two_link_planar" in result.error_text


def test_pose_magic_checks_the_joint_count(kernel):
    result = execute(kernel, "%pose 10 20 30 40 50 60 70 80 90")
    assert result.reply["status"] == "error"
    assert "%pose needs" in result.error_text and "hint: usage: %pose" in result.error_text
    assert "is not a number" in execute(kernel, "%pose ten").error_text


def test_trace_magic_takes_on_or_off(kernel):
    result = execute(kernel, "%trace maybe")
    assert result.reply["status"] == "error" and "%trace takes 'on' or 'off'" in result.error_text


def test_export_magic_checks_its_arguments(kernel):
    assert "%export takes 'm' or 'html'" in execute(kernel, "%export pdf out.pdf").error_text


def test_help_of_a_builtin_shows_signature_and_doc(kernel):
    assert ok(execute(kernel, "%help sqrt")).stdout.startswith("double sqrt(double x)")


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
    kernel._speed_forced_max = False
    ok(execute(kernel, "%speed 4"))
    robot = kernel.jl_session.robot
    assert robot.pace is None                      # headless: full speed
    kernel.view_shown()
    assert robot.pace == 0.25
    ok(execute(kernel, "%speed max"))
    assert robot.pace is None


def test_environment_max_speed_overrides_a_live_view(kernel):
    ok(execute(kernel, "%speed 2"))
    kernel.view_shown()
    assert kernel.jl_session.robot.pace is None


def test_jointlang_speed_environment_sets_the_initial_pacing(monkeypatch):
    from jointlang_kernel.kernel.kernel import _env_speed

    for raw, expected in (("max", (True, None)), ("2.5", (False, 2.5)), ("", (False, 1.0)), ("fast", (False, 1.0))):
        monkeypatch.setenv("JOINTLANG_SPEED", raw)
        assert _env_speed() == expected, raw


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
    assert "%queues takes nothing or 'clear'" in result.error_text and "1:1:" in result.error_text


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
