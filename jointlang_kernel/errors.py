"""The one error type of the package, and how it is shown to a student.

Every error a student can cause -- a syntax error, a type error, a runtime
error, a limit-switch trip, a bad arm file -- is a :class:`JointLangError`.
It carries a :class:`Span` into the student's source, so the CLI and the
kernel print the same text: ``FILE:LINE:COL: error: MESSAGE``, the source
line, a caret under the construct, and a hint where one exists.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Span:
    """A region of source text; lines and columns are 1-based, end inclusive-exclusive."""

    line: int
    col: int
    end_line: int | None = None
    end_col: int | None = None


class JointLangError(Exception):
    """Base of every error the student or instructor can see."""

    kind = "error"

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

    def excerpt(self) -> list[str]:
        """The source line with a caret under the construct, gutter-numbered."""
        if self.span is None or self.source is None:
            return []
        lines = self.source.splitlines()
        if not 1 <= self.span.line <= len(lines):
            return []
        text = lines[self.span.line - 1].expandtabs(4)
        col = max(1, min(self.span.col, len(text) + 1))
        width = 1
        if self.span.end_line == self.span.line and self.span.end_col and self.span.end_col > self.span.col:
            width = min(self.span.end_col - self.span.col, max(1, len(text) + 1 - col))
        gutter = f"{self.span.line:>5} | "
        return [gutter + text, " " * (len(gutter) - 2) + "| " + " " * (col - 1) + "^" * width]

    def render(self) -> str:
        """The full text shown to the student."""
        parts = [self.headline(), *self.excerpt()]
        if self.hint:
            parts.append(f"hint: {self.hint}")
        return "\n".join(parts)

    def __str__(self) -> str:
        return self.render()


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
