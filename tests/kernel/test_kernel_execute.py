"""Cells against one persistent session: results, errors, persistence, bad input,
interrupts, internal errors -- through the kernel's execute path, in process."""

import random
import time


from kernel_harness import LOG, execute, execute_interrupted, ok


def test_hello_world_goes_to_stdout(kernel):
    result = ok(execute(kernel, 'printf("hello, world\\n");'))
    assert result.stdout == "hello, world\n"


def test_declarations_persist_between_cells(kernel):
    ok(execute(kernel, "double x = 2.5;"))
    ok(execute(kernel, "int twice(int n) { return 2 * n; }"))
    result = ok(execute(kernel, "x * twice(2)"))
    (res,) = result.of_type("execute_result")
    assert res["content"]["data"]["text/plain"] == "10"
    assert res["content"]["execution_count"] == result.reply["execution_count"]


def test_rerunning_a_declaring_cell_replaces_the_declaration(kernel):
    for value in ("1", "2"):
        ok(execute(kernel, f"double x = {value};\nint f() {{ return {value}; }}"))
    result = ok(execute(kernel, "x + f()"))
    assert result.of_type("execute_result")[0]["content"]["data"]["text/plain"] == "4"


def test_cell_defining_main_runs_it(kernel):
    result = ok(execute(kernel, 'void main() {\n  printf("from main\\n");\n}'))
    assert result.stdout == "from main\n"


def test_matrix_result_has_matlab_text_and_an_html_table(kernel):
    result = ok(execute(kernel, "[1 2; 3 4]"))
    data = result.of_type("execute_result")[0]["content"]["data"]
    assert data["text/plain"].split() == ["1", "2", "3", "4"]
    assert data["text/plain"].count("\n") == 1
    assert data["text/html"].startswith("<table") and data["text/html"].count("<tr>") == 2


def test_statement_with_semicolon_has_no_result(kernel):
    assert not ok(execute(kernel, "int n = 3;")).of_type("execute_result")


def test_silent_execution_publishes_no_result(kernel):
    assert not ok(execute(kernel, "1 + 1", silent=True)).of_type("execute_result")


def test_error_shows_the_line_caret_and_message_never_a_python_traceback(kernel):
    result = execute(kernel, "int a = 1;\ny = a + 1;")
    assert result.reply["status"] == "error"
    text = result.error_text
    assert ":2:1: error: 'y' is not declared" in text
    assert "    2 | y = a + 1;" in text and "      | ^" in text
    assert "hint:" in text
    assert "Traceback" not in text and 'File "' not in text
    assert result.reply["ename"] == "JointLangCompileError"
    (error,) = result.of_type("error")
    assert error["content"]["evalue"] == "'y' is not declared"


def test_error_keeps_earlier_variables(kernel):
    ok(execute(kernel, "int kept = 41;"))
    assert execute(kernel, "kept = kept + 1;\nint zero = 0;\nkept = kept / zero;").reply["status"] == "error"
    result = ok(execute(kernel, "kept"))
    assert result.of_type("execute_result")[0]["content"]["data"]["text/plain"] == "42"


def test_hundred_failing_cells_in_a_row_leave_the_session_intact(kernel):
    ok(execute(kernel, "int alive = 7;"))
    for i in range(100):
        assert execute(kernel, f"undeclared_{i} = {i};").reply["status"] == "error"
    assert ok(execute(kernel, "alive")).of_type("execute_result")[0]["content"]["data"]["text/plain"] == "7"


def test_random_bytes_cell_is_a_plain_error(kernel):
    ok(execute(kernel, "int before = 1;"))
    junk = random.Random(4).randbytes(4096).decode("latin-1")
    result = execute(kernel, junk)
    assert result.reply["status"] == "error"
    assert result.reply["ename"] != "InternalError"
    assert "error:" in result.error_text and len(result.error_text) < 2000
    assert ok(execute(kernel, "before")).of_type("execute_result")


def test_one_megabyte_cells_are_answered(kernel):
    big = "/*" + "x" * 1_000_000 + "*/\nint big = 5;"
    ok(execute(kernel, big))
    garbage = "@" * 1_000_000
    result = execute(kernel, garbage)
    assert result.reply["status"] == "error"
    assert len(result.error_text) < 1000          # the 1 MB line is clipped around the caret
    assert ok(execute(kernel, "big")).of_type("execute_result")


def test_interrupt_stops_an_infinite_loop_within_half_a_second(kernel):
    ok(execute(kernel, "int counter = 0;"))
    result, latency = execute_interrupted(kernel, "while (1) { counter = counter + 1; }", after=0.3)
    assert result.reply["status"] == "error"
    assert result.reply["ename"] == "Interrupted"
    assert "interrupted" in result.error_text
    assert latency < 0.5
    after = ok(execute(kernel, "counter > 0"))
    assert after.of_type("execute_result")[0]["content"]["data"]["text/plain"] == "1"


def test_internal_error_is_one_short_message_and_the_session_survives(kernel, monkeypatch):
    ok(execute(kernel, "int safe = 3;"))
    session = kernel.jl_session

    def broken(*args, **kwargs):
        raise ValueError("simulated bug")

    monkeypatch.setattr(session, "execute", broken)
    result = execute(kernel, "safe = 4;")
    assert result.reply["status"] == "error" and result.reply["ename"] == "InternalError"
    assert result.error_text.startswith("internal error: ValueError: simulated bug")
    assert "Traceback" not in result.error_text
    assert "simulated bug" in LOG.getvalue()            # the details go to the kernel log
    monkeypatch.undo()
    assert ok(execute(kernel, "safe")).of_type("execute_result")[0]["content"]["data"]["text/plain"] == "3"


def test_user_expressions_read_variables_without_running_code(kernel):
    ok(execute(kernel, "double ux = 1.5;"))
    result = ok(execute(kernel, "%lsmagic", user_expressions={"a": "ux", "b": "ux = 2"}))
    exprs = result.reply["user_expressions"]
    assert exprs["a"]["status"] == "ok" and float(exprs["a"]["data"]["text/plain"]) == 1.5
    assert exprs["b"]["status"] == "error"


def test_magic_lines_and_code_share_one_cell_with_true_line_numbers(kernel):
    result = execute(kernel, "%lsmagic\nint z = 1;\nz = q;")
    assert ":3:5: error: 'q' is not declared" in result.error_text


def test_failing_cell_still_shows_the_throttled_tail_and_notice(kernel):
    kernel.output.max_lines = 50
    try:
        result = execute(kernel, 'int i;\nfor (i = 0; i < 500; i = i + 1) { printf("%d\\n", i); }\nint z = 1 / 0;')
    finally:
        from jointlang_kernel.kernel.output import DEFAULT_MAX_LINES

        kernel.output.max_lines = DEFAULT_MAX_LINES
    assert result.reply["status"] == "error"
    assert result.stdout.splitlines()[-1] == "499" and "output throttled" in result.stderr
    assert result.stdout.count("\n") < 100


def test_session_build_failure_is_reported_and_the_next_cell_builds_again(kernel, monkeypatch):
    import jointlang_kernel.session as session_module

    real = session_module.Session

    def broken(*args, **kwargs):
        raise RuntimeError("arm files missing")

    monkeypatch.setattr(session_module, "Session", broken)
    result = execute(kernel, "int a = 1;")
    assert result.reply["ename"] == "InternalError" and "arm files missing" in result.error_text
    assert "building the JointLang session failed" in LOG.getvalue()
    monkeypatch.setattr(session_module, "Session", real)
    ok(execute(kernel, "int a = 1;"))


def test_interrupt_while_the_session_is_being_built_leaves_it_intact(kernel, monkeypatch):
    """The build runs off the main thread, so SIGINT cannot break it half-way."""
    import jointlang_kernel.session as session_module

    real = session_module.Session

    def slow(*args, **kwargs):
        time.sleep(0.8)
        return real(*args, **kwargs)

    monkeypatch.setattr(session_module, "Session", slow)
    result, latency = execute_interrupted(kernel, "int b = 2;", after=0.2)
    assert result.reply["ename"] == "Interrupted" and latency < 0.5
    ok(execute(kernel, "int b = 2;"))
    assert ok(execute(kernel, "b")).of_type("execute_result")
