"""Shift-Tab inspection and ``%help``: what a name under the cursor is.

Built-ins show their signature and one-paragraph doc, user functions their declared
signature, variables their type and value, magics their usage, keywords a line
saying what they do. The names come from the live session (its interpreter's
built-ins include the robot interface), so what is shown is what the cell can call.
"""

from __future__ import annotations

import re
from typing import Any, Mapping

from jointlang_kernel.lang.keywords import KEYWORD_DOCS

__all__ = ["all_builtins", "describe", "name_at", "inspect_reply"]

_IDENT = re.compile(r"[A-Za-z_]\w*")


def all_builtins(session: Any) -> dict[str, Any]:
    """The built-ins a cell can call in this session, by name (printf, disp and assert included)."""
    builtins = getattr(getattr(session, "interpreter", None), "builtins", None)
    if builtins is None:
        from jointlang_kernel.lang.builtins import STANDARD_BUILTINS

        builtins = STANDARD_BUILTINS
    return dict(builtins)


def describe(name: str, session: Any, magics: Mapping[str, Any]) -> str | None:
    """Plain text about ``name`` (no leading ``%`` needed for magics), or None.

    ``magics`` is the magic table (kernel/magics.py's MAGICS, whose %help calls this), passed in
    so that this module does not import the magics back."""
    bare = name.lstrip("%")
    if name.startswith("%"):
        entry = magics.get(bare)
        return f"{entry.usage}\n\n{entry.doc}" if entry else None
    interpreter = getattr(session, "interpreter", None)
    if interpreter is not None:
        for fn in interpreter.functions():
            if fn.name == name:
                return f"{fn.signature}\n\nA function defined in this notebook."
    builtin = all_builtins(session).get(name)
    if builtin is not None:
        return f"{builtin.signature}\n\n{builtin.doc}"
    from jointlang_kernel.lang.builtins import CONSTANTS

    if name in CONSTANTS:
        return f"{CONSTANTS[name].type} {name}\n\n{CONSTANTS[name].doc}"
    if interpreter is not None:
        for var in interpreter.variables():
            if var.name == name:
                from jointlang_kernel.lang.display import format_value

                return f"{var.type} {var.name} =\n{format_value(var.value, var.type)}"
    if name in KEYWORD_DOCS:
        return KEYWORD_DOCS[name]
    entry = magics.get(bare)
    if entry is not None:
        return f"{entry.usage}\n\n{entry.doc}"
    return None


def name_at(code: str, cursor_pos: int) -> str | None:
    """The name under the cursor; else the function whose call the cursor is in."""
    cursor_pos = max(0, min(cursor_pos, len(code)))
    line_start = code.rfind("\n", 0, cursor_pos) + 1
    line_end = code.find("\n", cursor_pos)
    line = code[line_start: len(code) if line_end < 0 else line_end]
    col = cursor_pos - line_start
    stripped = line.lstrip()
    if stripped.startswith("%"):
        match = re.match(r"%[A-Za-z_]\w*", stripped)
        if match and col <= len(line) - len(stripped) + match.end():
            return match.group(0)
    for match in _IDENT.finditer(line):
        if match.start() <= col <= match.end():
            return match.group(0)
    # inside a call: the identifier before the innermost open parenthesis
    depth = 0
    for i in range(cursor_pos - 1, -1, -1):
        ch = code[i]
        if ch == ")":
            depth += 1
        elif ch == "(":
            if depth == 0:
                match = re.search(r"([A-Za-z_]\w*)\s*$", code[:i])
                return match.group(1) if match else None
            depth -= 1
        elif ch in ";{}":
            return None
    return None


def inspect_reply(code: str, cursor_pos: int, session: Any, magics: Mapping[str, Any]) -> dict:
    """The content of an ``inspect_reply``."""
    name = name_at(code, cursor_pos)
    text = describe(name, session, magics) if name else None
    if text is None:
        return {"status": "ok", "found": False, "data": {}, "metadata": {}}
    return {"status": "ok", "found": True, "data": {"text/plain": text}, "metadata": {}}
