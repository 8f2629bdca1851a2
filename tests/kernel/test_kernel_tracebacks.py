"""Error text for the front end: coloured lines, long source lines clipped at the caret."""

import re

from jointlang_kernel.errors import JointLangError, Span
from jointlang_kernel.kernel.tracebacks import colour_traceback, render_clipped


def plain(lines):
    return [re.sub(r"\x1b\[[0-9;]*m", "", line) for line in lines]


def test_colouring_changes_no_character_of_the_rendered_text():
    err = JointLangError("'y' is not declared", Span(2, 1, 2, 2), source="int a;\ny = 1;", filename="In[3]",
                         hint="declare it first")
    lines = colour_traceback(err.render())
    assert plain(lines) == err.render().split("\n")
    assert lines[0].startswith("\x1b[1;31m") and lines[-1].startswith("\x1b[36m")


def test_short_lines_render_exactly_as_the_cli_does():
    err = JointLangError("bad", Span(1, 3, 1, 4), source="ab!cd", filename="x")
    assert render_clipped(err) == err.render()


def test_a_huge_line_is_clipped_around_the_caret_keeping_position_and_line_number():
    source = "a\nb\n" + "@" * 10_000 + "X" + "@" * 10_000
    err = JointLangError("bad", Span(3, 10_001, 3, 10_002), source=source, filename="x", hint="h")
    text = render_clipped(err, width=80)
    headline, excerpt, caret, hint = text.split("\n")
    assert headline == "x:3:10001: error: bad"
    assert excerpt.startswith("    3 | ...") and excerpt.endswith("...")
    assert len(excerpt) < 100
    assert excerpt[caret.index("^")] == "X"
    assert hint == "hint: h"
