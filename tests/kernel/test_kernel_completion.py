"""Tab completion and Shift-Tab inspection."""

from kernel_harness import complete, execute, inspect


def matches(kernel, code, cursor_pos=None):
    return complete(kernel, code, cursor_pos)["matches"]


def test_keywords_complete(kernel):
    assert matches(kernel, "whi") == ["while"]
    assert "matrix" in matches(kernel, "ma")


def test_builtins_complete_with_the_cursor_range_of_the_word(kernel):
    reply = complete(kernel, "double a = atan")
    assert reply["matches"] == sorted(n for n in kernel.jl_session.interpreter.builtins if n.startswith("atan"))
    assert "atan2" in reply["matches"]
    assert (reply["cursor_start"], reply["cursor_end"]) == (11, 15)
    kinds = {m["text"]: m["type"] for m in reply["metadata"]["_jupyter_types_experimental"]}
    assert kinds["atan2"] == "function"


def test_magics_complete_at_line_start(kernel):
    reply = complete(kernel, "int x = 1;\n%ex")
    assert reply["matches"] == ["%export"]
    assert reply["cursor_start"] == 11


def test_arm_names_complete_after_arm_magic(kernel):
    from jointlang_kernel.robot.models import available_arms

    assert matches(kernel, "%arm ") == sorted(available_arms())
    assert matches(kernel, "%arm tw") == [n for n in available_arms() if n.startswith("tw")]


def test_trace_and_speed_arguments_complete(kernel):
    assert matches(kernel, "%trace o") == ["off", "on"]
    assert matches(kernel, "%speed m") == ["max"]


def test_a_magic_s_argument_completes_to_the_words_its_declaration_lists(kernel):
    """@magic(..., choices=...) is read by completion (and the handler's check): nothing is copied."""
    from jointlang_kernel.kernel.magics import MAGICS

    declared = {name: entry.choices for name, entry in MAGICS.items() if entry.choices}
    assert declared
    for name, choices in declared.items():
        assert matches(kernel, f"%{name} ") == sorted(choices)
        assert all(word in MAGICS[name].usage.split()[1].split("|") for word in choices), MAGICS[name].usage


def test_session_variables_and_functions_complete(kernel):
    execute(kernel, "double elbow_angle = 30;\ndouble elbow_speed(double t) { return t; }")
    assert matches(kernel, "elbow_") == ["elbow_angle", "elbow_speed"]


def test_completion_in_the_middle_of_a_line_uses_the_text_before_the_cursor(kernel):
    code = "double y = sq + 1;"
    assert matches(kernel, code, cursor_pos=13) == ["sqrt"]


def test_inspect_a_builtin_shows_signature_and_doc(kernel):
    reply = inspect(kernel, "double y = atan2(1.0, 2.0);", cursor_pos=13)
    assert reply["found"]
    text = reply["data"]["text/plain"]
    assert text.startswith("double atan2(double y, double x)")
    from jointlang_kernel.lang.builtins import STANDARD_BUILTINS

    assert STANDARD_BUILTINS["atan2"].doc in text


def test_inspect_inside_a_call_names_the_called_function(kernel):
    code = "double y = sqrt(2.0 + 3.0);"
    reply = inspect(kernel, code, cursor_pos=code.index("3.0"))
    assert reply["data"]["text/plain"].startswith("double sqrt(")


def test_inspect_a_user_function_shows_its_declared_signature(kernel):
    execute(kernel, "matrix rotz(double angle, int n) { return eye(n); }")
    reply = inspect(kernel, "rotz(30, 3)", cursor_pos=2)
    assert reply["data"]["text/plain"].startswith("matrix rotz(double angle, int n)")


def test_inspect_a_magic_and_a_keyword(kernel):
    assert inspect(kernel, "%arm puma560", cursor_pos=2)["data"]["text/plain"].startswith("%arm NAME|PATH")
    assert inspect(kernel, "while (1) {}", cursor_pos=2)["data"]["text/plain"].startswith("while (condition)")


def test_inspect_unknown_name_is_not_found(kernel):
    assert inspect(kernel, "nothing_here", cursor_pos=3)["found"] is False


def test_every_builtin_has_a_doc_for_inspection(kernel):
    from jointlang_kernel.kernel.inspection import all_builtins

    for name in all_builtins(kernel.jl_session):
        reply = inspect(kernel, f"{name}(", cursor_pos=1)
        assert reply["found"], name
        assert "\n\n" in reply["data"]["text/plain"] and len(reply["data"]["text/plain"].split("\n\n")[1]) > 10, name


def test_arm_files_in_the_working_folder_complete_after_arm_magic(kernel, tmp_path, monkeypatch):
    (tmp_path / "my_arm.toml").write_text('name = "mine"\nlength_unit = "cm"\n[[joints]]\ntheta = 0\nd = 0\na = 1\nalpha = 0\n')
    (tmp_path / "settings.toml").write_text("x = 1\n")
    monkeypatch.chdir(tmp_path)
    assert matches(kernel, "%arm my") == ["my_arm.toml"]
    assert matches(kernel, "%arm se") == []


def test_constants_complete_and_inspect(kernel):
    assert "pi" in matches(kernel, "double t = p")
    assert inspect(kernel, "pi", cursor_pos=1)["data"]["text/plain"].startswith("double pi")


def test_completion_still_offers_keywords_and_magics_when_the_session_cannot_be_built(kernel, monkeypatch):
    import jointlang_kernel.session as session_module

    def broken(*args, **kwargs):
        raise RuntimeError("no arm")

    monkeypatch.setattr(session_module, "Session", broken)
    assert matches(kernel, "whi") == ["while"]
    assert matches(kernel, "%ls") == ["%lsmagic"]
    assert "sqrt" in matches(kernel, "sq")
    assert inspect(kernel, "sqrt(", cursor_pos=2)["found"]
