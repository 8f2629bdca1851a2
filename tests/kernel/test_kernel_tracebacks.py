"""Error text for the front end: coloured lines over exactly the CLI's text."""

import re

from jointlang_kernel.errors import JointLangError, Span
from jointlang_kernel.kernel.tracebacks import colour_traceback


def plain(lines):
    return [re.sub(r"\x1b\[[0-9;]*m", "", line) for line in lines]


def test_colouring_changes_no_character_of_the_rendered_text():
    err = JointLangError("'y' is not declared", Span(2, 1, 2, 2), source="int a;\ny = 1;", filename="In[3]",
                         hint="declare it first")
    lines = colour_traceback(err.render())
    assert plain(lines) == err.render().split("\n")
    assert lines[0].startswith("\x1b[1;31m") and lines[-1].startswith("\x1b[36m")
