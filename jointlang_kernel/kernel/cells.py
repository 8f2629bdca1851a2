"""Splitting a cell into magic lines and JointLang code.

A line is a magic line when it starts (after blanks) with ``%`` directly followed
by a letter, and no bracket, brace, parenthesis, string or comment is open at its
start -- so a ``%`` continuing an expression (``a\\n % b``) or inside a comment is
never taken for a magic. Code segments keep their line numbers: they are padded
with the blank lines that precede them, so an error's ``LINE:COL`` and caret point
into the cell as the student sees it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["Segment", "split_cell", "code_only", "MAGIC_LINE"]

MAGIC_LINE = re.compile(r"^[ \t]*%([A-Za-z_]\w*)(.*)$")


@dataclass(frozen=True)
class Segment:
    """One part of a cell: a magic line or a run of code lines."""

    kind: str        # "magic" | "code"
    line: int        # 1-based line of the cell where the segment starts
    text: str        # magic: the whole line; code: the lines, joined with "\n"
    col: int = 1     # magic: column of the '%'

    def padded(self) -> str:
        """The code with blank lines in front, so its line numbers are the cell's."""
        return "\n" * (self.line - 1) + self.text


HELP_LINE = re.compile(r"^\s*(?:\?\s*([A-Za-z_]\w*)|([A-Za-z_]\w*)\s*\?|help\s+([A-Za-z_]\w*))\s*;?\s*$")


def _scan_line(line: str, state: dict) -> None:
    """Advance the open-bracket/comment state over one line."""
    i, n = 0, len(line)
    while i < n:
        ch = line[i]
        if state["comment"]:
            end = line.find("*/", i)
            if end < 0:
                return
            state["comment"] = False
            i = end + 2
            continue
        if ch == '"':
            i += 1
            while i < n and line[i] != '"':
                i += 2 if line[i] == "\\" else 1
            i += 1          # an unterminated string ends at the end of the line
            continue
        if line.startswith("//", i):
            return
        if line.startswith("/*", i):
            state["comment"] = True
            i += 2
            continue
        if ch in "([{":
            state["depth"] += 1
        elif ch in ")]}":
            state["depth"] = max(0, state["depth"] - 1)
        i += 1


def split_cell(source: str) -> list[Segment]:
    """The cell's magic lines and code runs, in order."""
    segments: list[Segment] = []
    code: list[str] = []
    code_start = 1
    state = {"depth": 0, "comment": False}
    lines = source.split("\n")
    for number, line in enumerate(lines, start=1):
        at_top = state["depth"] == 0 and not state["comment"]
        match = MAGIC_LINE.match(line) if at_top else None
        asked = HELP_LINE.match(line) if at_top and not match else None
        if asked:       # ?Name, Name? and help Name (IPython's and MATLAB's ways) are %help Name
            if any(part.strip() for part in code):
                segments.append(Segment("code", code_start, "\n".join(code)))
            code = []
            code_start = number + 1
            name = asked.group(1) or asked.group(2) or asked.group(3)
            segments.append(Segment("magic", number, f"%help {name}", col=len(line) - len(line.lstrip()) + 1))
            continue
        if match:
            if any(part.strip() for part in code):
                segments.append(Segment("code", code_start, "\n".join(code)))
            code = []
            code_start = number + 1
            segments.append(Segment("magic", number, line.strip(), col=line.index("%") + 1))
            continue
        if not code:
            code_start = number
        code.append(line)
        _scan_line(line, state)
    if any(part.strip() for part in code):
        segments.append(Segment("code", code_start, "\n".join(code)))
    return segments


def code_only(source: str) -> str:
    """The cell with its magic lines blanked out (for ``is_complete`` and checks)."""
    lines = source.split("\n")
    for segment in split_cell(source):
        if segment.kind == "magic":
            lines[segment.line - 1] = ""
    return "\n".join(lines)
