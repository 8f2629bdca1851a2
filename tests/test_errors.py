"""How an error is shown: headline, the source line with a caret under the construct, hint."""

from jointlang_kernel.errors import JointLangError, Span


def caret_target(err):
    _, excerpt, caret = err.render().split("\n")[:3]
    return excerpt[caret.index("^")]


def test_short_lines_render_with_gutter_caret_and_hint():
    err = JointLangError("bad", Span(1, 3, 1, 4), source="ab!cd", filename="x", hint="h")
    assert err.render() == "x:1:3: error: bad\n    1 | ab!cd\n      |   ^\nhint: h"


def test_the_caret_stays_under_the_construct_after_tabs():
    err = JointLangError("bad", Span(2, 3, 2, 4), source="a\n\t\t!", filename="x")
    assert caret_target(err) == "!"


def test_a_form_feed_is_shown_as_a_space_and_does_not_split_the_line():
    err = JointLangError("bad", Span(1, 6, 1, 7), source="ab\x0ccd!", filename="x")
    excerpt = err.render().split("\n")[1]
    assert excerpt == "    1 | ab cd!" and caret_target(err) == "!"


def test_a_huge_line_is_clipped_around_the_caret_keeping_position_and_line_number():
    source = "a\nb\n" + "@" * 10_000 + "X" + "@" * 10_000
    err = JointLangError("bad", Span(3, 10_001, 3, 10_002), source=source, filename="x", hint="h")
    headline, excerpt, caret, hint = err.render().split("\n")
    assert headline == "x:3:10001: error: bad"
    assert excerpt.startswith("    3 | ...") and excerpt.endswith("...")
    assert len(excerpt) < 200
    assert excerpt[caret.index("^")] == "X"
    assert hint == "hint: h"


def test_an_error_without_a_location_is_its_headline_and_hint():
    err = JointLangError("the arm file is empty", hint="add a [[joints]] table", filename="arm.toml")
    assert err.render() == "arm.toml: error: the arm file is empty\nhint: add a [[joints]] table"
