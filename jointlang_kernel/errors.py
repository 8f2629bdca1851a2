"""The one error type of the package, and how it is shown to a student.

Every error a student can cause -- a syntax error, a type error, a runtime
error, a limit-switch trip, a bad arm file -- is a :class:`JointLangError`.
It carries a :class:`Span` into the student's source, so the CLI and the
kernel print the same text: ``FILE:LINE:COL: error: MESSAGE``, the source
line, a caret under the construct, and a hint where one exists.
"""

from __future__ import annotations

from typing import NamedTuple


class Span(NamedTuple):
    """A region of source text; lines and columns are 1-based, end inclusive-exclusive.

    A named tuple: the parser makes one per node, and a tuple is made in less than half the time
    of a frozen dataclass."""

    line: int
    col: int
    end_line: int | None = None
    end_col: int | None = None


class JointLangError(Exception):
    """Base of every error the student or instructor can see."""

    kind = "error"
    notes: tuple[str, ...] = ()   # extra facts, one "note: ..." line each after the hint

    def __init__(
        self,
        message: str,
        span: Span | None = None,
        *,
        hint: str | None = None,
        source: str | None = None,
        filename: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.span = span
        self.hint = hint
        self.source = source
        self.filename = filename

    def located(self, span: Span | None, source: str | None = None, filename: str | None = None) -> "JointLangError":
        """Fill in the location if it is not known yet (errors raised deep in a built-in)."""
        if self.span is None and span is not None:
            self.span = span
        if self.source is None and source is not None:
            self.source = source
        if self.filename is None and filename is not None:
            self.filename = filename
        return self

    def headline(self) -> str:
        """``FILE:LINE:COL: error: MESSAGE`` (the location parts only where known)."""
        where = self.filename or ""
        if self.span is not None:
            where = f"{where}:{self.span.line}:{self.span.col}" if where else f"{self.span.line}:{self.span.col}"
        prefix = f"{where}: " if where else ""
        return f"{prefix}{self.kind}: {self.message}"

    def excerpt(self, width: int = 160) -> list[str]:
        """The source line with a caret under the construct, gutter-numbered.

        Lines are the parser's (split at newlines only); tabs and other control characters
        are shown as spaces so the caret stays under the construct, and a very long line
        (a pasted megabyte) is cut to ``width`` characters around the caret.
        """
        if self.span is None or self.source is None:
            return []
        lines = self.source.split("\n")
        if not 1 <= self.span.line <= len(lines):
            return []
        raw = lines[self.span.line - 1]
        text = _shown(raw)
        col = len(_shown(raw[: max(0, self.span.col - 1)])) + 1
        col = max(1, min(col, len(text) + 1))
        caret = 1
        if self.span.end_line == self.span.line and self.span.end_col and self.span.end_col > self.span.col:
            end = len(_shown(raw[: self.span.end_col - 1])) + 1
            caret = max(1, min(end - col, len(text) + 1 - col))
        if len(text) > width:
            start = max(0, min(col - 1 - width // 2, len(text) - width))
            prefix = "..." if start > 0 else ""
            suffix = "..." if start + width < len(text) else ""
            text = prefix + text[start:start + width] + suffix
            col = col - start + len(prefix)
            caret = max(1, min(caret, len(text) + 1 - col))
        gutter = f"{self.span.line:>5} | "
        return [gutter + text, " " * (len(gutter) - 2) + "| " + " " * (col - 1) + "^" * caret]

    def render(self) -> str:
        """The full text shown to the student."""
        parts = [self.headline(), *self.excerpt()]
        if self.hint:
            parts.append(f"hint: {self.hint}")
        parts.extend(f"note: {note}" for note in self.notes)
        return "\n".join(parts)

    def __str__(self) -> str:
        return self.render()


def _shown(text: str) -> str:
    """A source line as it is printed: tabs expanded, other control characters as spaces."""
    text = text.expandtabs(4)
    return "".join(" " if ch < " " or ch == "\x7f" else ch for ch in text)


class JointLangSyntaxError(JointLangError):
    """The source does not parse."""


class JointLangCompileError(JointLangError):
    """The source parses but is rejected before it runs (types, scopes, returns)."""


class JointLangRuntimeError(JointLangError):
    """The program failed while running (index out of range, singular matrix, ...)."""


class ArmModelError(JointLangError):
    """An arm model file is missing a field, has a wrong type, or is inconsistent."""


class LimitSwitchError(JointLangRuntimeError):
    """A joint tripped its limit switch; the run stopped."""


class EmergencyStop(JointLangRuntimeError):
    """The run was interrupted by the user; the arm stopped where it was."""


def release(exc: BaseException | None) -> None:
    """Let go of what a caught exception keeps alive: the locals of the finished frames on its
    traceback (a deep recursion's matrices) and the exceptions it was raised during.  A traceback
    and the frame that caught it form a cycle that only the cyclic collector would free, maybe
    many cells later; the message and location of a JointLangError stay."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        tb = exc.__traceback__
        while tb is not None:           # traceback.clear_frames, without importing traceback at start-up
            try:
                tb.tb_frame.clear()
            except RuntimeError:        # a frame still running is left as it is
                pass
            tb = tb.tb_next
        exc.__traceback__ = None
        earlier = exc.__cause__ or exc.__context__
        exc.__cause__ = exc.__context__ = None
        exc = earlier
