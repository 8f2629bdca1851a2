"""How an error reaches the front end: the ``render()`` text as traceback lines,
coloured with ANSI codes, with a very long source line clipped around the caret."""

from __future__ import annotations

import copy

from jointlang_kernel.errors import JointLangError, Span

__all__ = ["colour_traceback", "render_clipped"]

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


def render_clipped(err: JointLangError, width: int = 160) -> str:
    """``err.render()``, with a very long source line cut to a window around the caret
    (a pasted 1 MB line must not come back as a 1 MB error)."""
    span, source = err.span, err.source
    if span is None or source is None:
        return err.render()
    lines = source.splitlines()
    if not 1 <= span.line <= len(lines) or len(lines[span.line - 1]) <= width:
        return err.render()
    line = lines[span.line - 1].expandtabs(4)
    start = max(0, min(span.col - 1 - width // 2, len(line) - width))
    window = line[start:start + width]
    prefix = "..." if start > 0 else ""
    suffix = "..." if start + width < len(line) else ""
    shift = start - len(prefix)
    end_col = span.end_col
    if span.end_line == span.line and end_col is not None:
        end_col = min(end_col - shift, len(prefix) + len(window) + 1)
    clipped = copy.copy(err)
    clipped.source = prefix + window + suffix
    clipped.span = Span(1, span.col - shift, 1 if span.end_line == span.line else span.end_line, end_col)
    _, *rest = clipped.render().split("\n")
    if rest:    # the excerpt's gutter shows the real line number
        rest[0] = rest[0].replace(f"{1:>5} | ", f"{span.line:>5} | ", 1)
    return "\n".join([err.headline(), *rest])
