"""How an error reaches the front end: the ``render()`` text as traceback lines,
styled with ANSI codes (``render()`` itself clips a very long source line).

Only bold, never a colour: JupyterLab draws an error on a pink background in its
light theme and on a dark red one in its dark theme, while its ANSI palette is the
same in both, so no palette colour reaches a 4.5:1 contrast on both backgrounds
(cyan hint text was 1.6:1 on pink, red 2.7:1).  The default foreground is the
theme's own text colour, readable on either.
"""

from __future__ import annotations

__all__ = ["colour_traceback"]

_BOLD, _RESET = "\x1b[1m", "\x1b[0m"


def colour_traceback(text: str) -> list[str]:
    """The rendered error as traceback lines: headline, caret and the word ``hint:`` in bold."""
    lines = text.split("\n")
    out = []
    for i, line in enumerate(lines):
        if i == 0:
            out.append(f"{_BOLD}{line}{_RESET}")
        elif line.startswith("hint:"):
            out.append(f"{_BOLD}hint:{_RESET}{line[len('hint:'):]}")
        elif line.lstrip().startswith("|") and "^" in line:
            gutter, _, caret = line.partition("|")
            out.append(f"{gutter}|{_BOLD}{caret}{_RESET}")
        else:
            out.append(line)
    return out
