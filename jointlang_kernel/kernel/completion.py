"""Tab completion: keywords, built-ins, magics, arm names after ``%arm`` and the
session's own variables and functions.

Matches are sorted and carry their kind in the ``_jupyter_types_experimental``
metadata that JupyterLab shows beside each match.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from jointlang_kernel.lang.keywords import KEYWORDS

__all__ = ["complete", "complete_reply"]

_WORD_BEFORE = re.compile(r"[A-Za-z_]\w*$")
_MAGIC_BEFORE = re.compile(r"^([ \t]*)(%[A-Za-z_]\w*|%)$")
_MAGIC_ARG = re.compile(r"^[ \t]*%([A-Za-z_]\w*)[ \t]+(?:.*[ \t])?(\S*)$")


def _looks_like_arm(path: Path) -> bool:
    """An arm file has joints tables (pyproject.toml and friends do not); read by the read rule, so a
    FIFO or a device named ``*.toml`` does not hang the completion."""
    from jointlang_kernel.errors import JointLangError
    from jointlang_kernel.files import read_text

    try:
        return "[[joints]]" in read_text(path, limit=1_000_000)
    except JointLangError:
        return False


def _arm_names(prefix: str, workdir: Path) -> list[tuple[str, str]]:
    from jointlang_kernel.robot.models import available_arms

    names = [(n, "arm") for n in available_arms() if n.startswith(prefix)]
    folder = workdir / Path(prefix).parent if prefix else workdir
    try:
        for path in sorted(folder.glob("*.toml")):
            if not _looks_like_arm(path):
                continue
            shown = str(path.relative_to(workdir)) if prefix and "/" in prefix else path.name
            if shown.startswith(prefix):
                names.append((shown, "path"))
    except (OSError, ValueError):
        pass
    return names


def _magic_argument(name: str, before: str, session: Any, workdir: Path) -> list[tuple[str, str]]:
    from jointlang_kernel.kernel.magics import MAGICS

    if name == "arm":
        return _arm_names(before, workdir)
    if name == "help":
        names = _identifiers(session)
        names += [(f"%{m}", "magic") for m in MAGICS]
        return [(n, k) for n, k in names if n.startswith(before)]
    entry = MAGICS.get(name)
    return [(w, "keyword") for w in (entry.choices if entry else ()) if w.startswith(before)]


def _identifiers(session: Any) -> list[tuple[str, str]]:
    from jointlang_kernel.kernel.inspection import all_builtins

    found: dict[str, str] = {}
    for word in KEYWORDS:
        found[word] = "keyword"
    for name in all_builtins(session):
        found[name] = "function"
    from jointlang_kernel.lang.builtins import CONSTANTS

    for name in CONSTANTS:
        found[name] = "constant"
    interpreter = getattr(session, "interpreter", None)
    if interpreter is not None:
        for fn in interpreter.functions():
            found[fn.name] = "function"
        for var in interpreter.variables():
            found[var.name] = "instance"
    return list(found.items())


def complete(code: str, cursor_pos: int, session: Any, workdir: Path | None = None) -> tuple[list[tuple[str, str]], int, int]:
    """``(matches with kinds, cursor_start, cursor_end)`` for the text before the cursor."""
    from jointlang_kernel.kernel.magics import MAGICS

    workdir = workdir or Path.cwd()
    cursor_pos = max(0, min(cursor_pos, len(code)))
    line_start = code.rfind("\n", 0, cursor_pos) + 1
    line = code[line_start:cursor_pos]

    magic = _MAGIC_BEFORE.match(line)
    if magic:
        typed = magic.group(2)
        start = line_start + len(magic.group(1))
        matches = [(f"%{m}", "magic") for m in MAGICS if f"%{m}".startswith(typed)]
        return sorted(matches), start, cursor_pos
    argument = _MAGIC_ARG.match(line)
    if argument:
        before = argument.group(2)
        matches = _magic_argument(argument.group(1), before, session, workdir)
        return sorted(set(matches)), cursor_pos - len(before), cursor_pos

    word = _WORD_BEFORE.search(line)
    prefix = word.group(0) if word else ""
    if not prefix:
        return [], cursor_pos, cursor_pos
    matches = [(n, k) for n, k in _identifiers(session) if n.startswith(prefix)]
    return sorted(matches), cursor_pos - len(prefix), cursor_pos


def complete_reply(code: str, cursor_pos: int, session: Any, workdir: Path | None = None) -> dict:
    """The content of a ``complete_reply``."""
    matches, start, end = complete(code, cursor_pos, session, workdir)
    return {
        "status": "ok",
        "matches": [m for m, _ in matches],
        "cursor_start": start,
        "cursor_end": end,
        "metadata": {
            "_jupyter_types_experimental": [
                {"text": m, "type": kind, "start": start, "end": end} for m, kind in matches
            ]
        },
    }
