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
