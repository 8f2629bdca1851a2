"""How an error reaches the front end: the ``render()`` text as traceback lines,
coloured with ANSI codes (``render()`` itself clips a very long source line)."""

from __future__ import annotations

__all__ = ["colour_traceback"]

_RED, _BOLD_RED, _CYAN, _RESET = "\x1b[31m", "\x1b[1;31m", "\x1b[36m", "\x1b[0m"


def colour_traceback(text: str) -> list[str]:
    """The rendered error as traceback lines, headline and caret in red, hint in cyan."""
    lines = text.split("\n")
    out = []
    for i, line in enumerate(lines):
        if i == 0:
            out.append(f"{_BOLD_RED}{line}{_RESET}")
        elif line.startswith("hint:"):
            out.append(f"{_CYAN}{line}{_RESET}")
        elif line.lstrip().startswith("|") and "^" in line:
            gutter, _, caret = line.partition("|")
            out.append(f"{gutter}|{_RED}{caret}{_RESET}")
        else:
            out.append(line)
    return out
