"""Resource limits that keep a student's program from taking the process down."""

from __future__ import annotations

import contextvars
from dataclasses import dataclass

from jointlang_kernel.errors import JointLangRuntimeError


@dataclass(frozen=True)
class Limits:
    """max_elements bounds every matrix a program creates (zeros, ones, eye, literals,
    concatenation, growth by element assignment); max_depth bounds nested JointLang calls."""

    max_elements: int = 10_000_000
    max_depth: int = 10_000


CURRENT: contextvars.ContextVar[Limits] = contextvars.ContextVar("jointlang_limits", default=Limits())


def check_elements(rows: int, cols: int) -> None:
    """Refuse a matrix larger than the current limit, before any memory is allocated."""
    limit = CURRENT.get().max_elements
    if rows * cols > limit:
        raise JointLangRuntimeError(
            f"a {rows}x{cols} matrix has {rows * cols} elements, more than the limit of {limit}",
            hint="use a smaller matrix; the limit protects the computer from running out of memory")
