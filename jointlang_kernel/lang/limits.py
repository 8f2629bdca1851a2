"""Resource limits that keep a student's program from taking the process down."""

from __future__ import annotations

import contextvars
import os
from dataclasses import dataclass, field
from pathlib import Path

from jointlang_kernel.errors import JointLangRuntimeError

try:
    import resource
except ImportError:      # not on Windows
    resource = None

MB = 1 << 20
MAX_SOURCE_CHARS = 10_000_000   # one cell or file; the front end reads about a megabyte a second
MAX_STRING_CHARS = 2_000_000    # one string literal, between its quotes
MAX_NUMBER_CHARS = 4_300        # one number literal (Python reads no longer int from text)
MEMORY_CAP_MB = 4096         # the default budget never exceeds this, however large the machine
MEMORY_FLOOR_MB = 256
CHECKED_FROM_BYTES = 1 * MB  # smaller requests are not checked: reading the resident size costs a system call


def _usable_bytes() -> int | None:
    """The memory this process may use: the machine's, a container's (cgroup) or an address-space limit."""
    found = []
    try:
        found.append(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        pass
    for name in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(name).read_text().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < 1 << 60:
            found.append(int(text))
    for which in (resource.RLIMIT_AS, resource.RLIMIT_DATA) if resource is not None else ():
        soft = resource.getrlimit(which)[0]
        if soft != resource.RLIM_INFINITY:
            found.append(soft)
    return min(found) if found else None


def default_memory_mb() -> int:
    """Half of what this process may use, at most MEMORY_CAP_MB (a hub's kernel gets half its container)."""
    usable = _usable_bytes()
    if usable is None:
        return MEMORY_CAP_MB
    return max(MEMORY_FLOOR_MB, min(MEMORY_CAP_MB, usable // 2 // MB))


@dataclass(frozen=True)
class Limits:
    """max_elements bounds every matrix a program creates (zeros, ones, eye, literals,
    concatenation, growth by element assignment); max_depth bounds nested JointLang calls;
    memory_mb bounds the resident memory of the whole process, checked before every large
    allocation (all the matrices a session holds, a recursion's included)."""

    max_elements: int = 10_000_000
    max_depth: int = 10_000
    memory_mb: int = field(default_factory=default_memory_mb)


CURRENT: contextvars.ContextVar[Limits] = contextvars.ContextVar("jointlang_limits", default=Limits())

_PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096


def resident_bytes() -> int:
    """The process's resident memory now (0 where /proc is not there: only the request is checked)."""
    try:
        with open("/proc/self/statm", "rb") as fh:
            return int(fh.read().split()[1]) * _PAGE
    except (OSError, ValueError, IndexError):
        return 0


def _mb(n: int) -> str:
    return f"{n / MB:,.0f} MB" if n >= 10 * MB else f"{n / MB:.1f} MB"


def check_memory(nbytes: int, what: str) -> None:
    """Refuse an allocation of ``nbytes`` that would take the process past its memory budget."""
    if nbytes < CHECKED_FROM_BYTES:
        return
    budget = CURRENT.get().memory_mb * MB
    held = resident_bytes()
    if held + nbytes > budget:
        raise JointLangRuntimeError(
            f"{what} needs {_mb(nbytes)}, but the session already holds {_mb(held)} of its memory budget "
            f"of {_mb(budget)}",
            hint="matrices stay in memory while a variable (or an unfinished call of a recursion) holds them: "
                 "use fewer or smaller ones; the budget is set by JOINTLANG_MEMORY_MB (docs/limits.md)")


def check_elements(rows: int, cols: int) -> None:
    """Refuse a matrix larger than the current limit, or past the memory budget, before any memory is allocated."""
    limit = CURRENT.get().max_elements
    if rows * cols > limit:
        raise JointLangRuntimeError(
            f"a {rows}x{cols} matrix has {rows * cols} elements, more than the limit of {limit}",
            hint="use a smaller matrix; the limit protects the computer from running out of memory")
    check_memory(8 * rows * cols, f"a {rows}x{cols} matrix")
