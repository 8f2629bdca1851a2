"""Protocol-level behaviour of the kernel, in process: replies, IOPub messages,
is_complete, kernel_info, magics that need no session."""

from kernel_harness import execute, is_complete


def test_kernel_info_names_the_language_and_hides_the_python_debugger(kernel):
    info = kernel.kernel_info
    assert info["implementation"] == "jointlang"
    assert info["language_info"]["name"] == "jointlang"
    assert "debugger" not in info["supported_features"]
    assert "JointLang" in info["banner"]


def test_is_complete_while_a_brace_bracket_comment_or_string_is_open(kernel):
    assert is_complete(kernel, "void f() {") == {"status": "incomplete", "indent": "    "}
    assert is_complete(kernel, "matrix A = [1 2")["status"] == "incomplete"
    assert is_complete(kernel, "/* still a comment")["status"] == "incomplete"
    assert is_complete(kernel, 'printf("abc')["status"] == "incomplete"
    assert is_complete(kernel, "if (x > 1)")["status"] == "incomplete"


def test_is_complete_says_invalid_when_no_input_can_fix_it(kernel):
    assert is_complete(kernel, "int x = 1; }")["status"] == "invalid"
    assert is_complete(kernel, "double = ;")["status"] == "invalid"


def test_is_complete_ignores_magic_lines(kernel):
    assert is_complete(kernel, "%arm two_link_planar\nint x = 1;")["status"] == "complete"
    assert is_complete(kernel, "%lsmagic")["status"] == "complete"
    assert is_complete(kernel, "%whos\nvoid f() {")["status"] == "incomplete"


def test_unknown_magic_is_an_error_listing_the_known_ones(kernel):
    result = execute(kernel, "%lsmagic\n%frobnicate 3")
    assert result.reply["status"] == "error"
    text = result.error_text
    assert "2:1: error: unknown magic '%frobnicate'" in text
    assert "%arm" in text and "%export" in text and "%lsmagic" in text
    assert "Traceback" not in text
    (error,) = result.of_type("error")
    assert error["content"]["traceback"] == result.reply["traceback"]


def test_lsmagic_lists_every_magic_of_the_issue(kernel):
    result = execute(kernel, "%lsmagic")
    assert result.reply["status"] == "ok"
    for name in ("arm", "view", "pose", "trace", "speed", "plot", "export", "whos", "reset", "dh", "help", "lsmagic"):
        assert f"%{name}" in result.stdout


def test_speed_magic_rejects_nonsense_with_a_usage_hint(kernel):
    result = execute(kernel, "%speed fast")
    assert result.reply["status"] == "error"
    assert "%speed takes a number from 0.01 to 1000 or 'max'" in result.error_text
    assert "hint: usage: %speed FACTOR|max" in result.error_text


def test_speed_magic_warns_on_stderr_when_the_environment_forces_max(kernel):
    result = execute(kernel, "%speed 2")
    assert result.reply["status"] == "ok"
    assert "JOINTLANG_SPEED=max" in result.stderr
    assert kernel.pacing.factor == 2.0


def test_execution_count_follows_store_history(kernel):
    first = execute(kernel, "%lsmagic").reply["execution_count"]
    second = execute(kernel, "%lsmagic", store_history=False).reply["execution_count"]
    third = execute(kernel, "%lsmagic").reply["execution_count"]
    assert second == first + 1 and third == first + 1
    assert execute(kernel, "%lsmagic").reply["execution_count"] == first + 2


def test_history_keeps_stored_cells(kernel):
    execute(kernel, "%speed 3")
    inputs = kernel.shell.history_manager.input_hist_raw
    assert inputs[-1] == "%speed 3"
