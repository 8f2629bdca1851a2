"""Source text before parsing: one pass that lark cannot do context-free, and positions.

:func:`prepare` blanks comments and, inside matrix literals, turns element-separating whitespace
into ',' and row-ending newlines into ';' (MATLAB's rule: ``[1 -2]`` has two elements, ``[1 - 2]``
and ``[1-2]`` one).  It replaces characters one for one, so an offset into the prepared text is an
offset into the student's text; :class:`Positions` turns offsets into lines and columns of the
original source.  It also notes what the syntax-error explainer needs: brackets still open or
mismatched, an unclosed string or comment.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass, field

from jointlang_kernel.errors import Span
from jointlang_kernel.lang.keywords import KEYWORDS
from jointlang_kernel.lang.limits import MAX_NUMBER_CHARS, MAX_STRING_CHARS


class Positions:
    """Maps character offsets of a source text to 1-based (line, column)."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.starts = [0] + [m.end() for m in re.finditer("\n", source)]

    def line_col(self, offset: int) -> tuple[int, int]:
        line = bisect.bisect_right(self.starts, offset) - 1
        return line + 1, offset - self.starts[line] + 1

    def span(self, start: int, end: int | None = None) -> Span:
        starts = self.starts
        line = bisect.bisect_right(starts, start)          # 1-based
        first = starts[line - 1]
        if end is None or end <= start:
            end = start + 1
        if line == len(starts) or end < starts[line]:     # ends on the same line
            return Span(line, start - first + 1, line, end - first + 1)
        end_line = bisect.bisect_right(starts, end)
        return Span(line, start - first + 1, end_line, end - starts[end_line - 1] + 1)


@dataclass
class Prepared:
    """The text lark parses, plus what the pre-pass learned about brackets, strings, comments."""

    text: str
    open: list[tuple[str, int]] = field(default_factory=list)   # still-open brackets at the end
    mismatch: tuple[int, str, str | None, int | None] | None = None  # (offset, closer, opener, opener offset)
    unclosed_string: int | None = None
    unclosed_comment: int | None = None
    oversized: tuple[int, str, int] | None = None   # (offset, "string" or "number", limit) of a literal too long


_CLOSER = {")": "(", "]": "[", "}": "{"}
IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NUMBER = re.compile(r"0[xX][0-9a-fA-F]+|(\d+\.(?![*/^])\d*|\.\d+|\d+)([eE][+-]?\d+)?")   # 2.*A is 2 .* A


def prepare(source: str) -> Prepared:
    """Blank comments and make MATLAB's bracket whitespace rule explicit (see module doc)."""
    out = list(source)
    n = len(source)
    stack: list[tuple[str, int, str]] = []      # (char, offset, kind) kind: { ( index matrix
    result = Prepared(text="")
    prev = "start"                               # value | open | op | kw | sep | start
    pending: list[int] = []                      # offsets of whitespace since the last token
    i = 0
    while i < n:
        c = source[i]
        if c in " \t\r\n\f\v":
            pending.append(i)
            i += 1
            continue
        if c == "/" and i + 1 < n and source[i + 1] == "/":
            j = source.find("\n", i)
            j = n if j < 0 else j
            for k in range(i, j):
                out[k] = " "
                pending.append(k)
            i = j
            continue
        if c == "/" and i + 1 < n and source[i + 1] == "*":
            j = source.find("*/", i + 2)
            if j < 0:
                result.unclosed_comment = i
                j = n
            else:
                j += 2
            for k in range(i, j):
                if out[k] != "\n":
                    out[k] = " "
                pending.append(k)
            i = j
            continue
        # a token starts at i: apply the matrix-literal whitespace rule first
        in_matrix = bool(stack) and stack[-1][2] == "matrix"
        if in_matrix and pending and prev == "value":
            newline = next((k for k in pending if source[k] == "\n"), None)
            if newline is not None and c not in "];,":
                out[newline] = ";"
                prev = "sep"
            elif _starts_element(source, i):
                out[pending[-1]] = ","
                prev = "sep"
        had_space = bool(pending)
        pending = []
        if c == '"':
            j = i + 1
            while j < n and source[j] != '"' and source[j] != "\n":
                j += 2 if source[j] == "\\" else 1
                if j - i > MAX_STRING_CHARS + 1:
                    result.oversized = (i, "string", MAX_STRING_CHARS)
                    break
            if result.oversized is not None:
                break
            if j >= n or source[j] != '"':
                if result.unclosed_string is None:
                    result.unclosed_string = i
                i = min(j, n)
            else:
                i = j + 1
            prev = "value"
            continue
        m = IDENT.match(source, i)
        if m:
            prev = "kw" if m.group() in KEYWORDS else "value"
            i = m.end()
            continue
        m = _NUMBER.match(source, i)
        if m:
            if m.end() - i > MAX_NUMBER_CHARS and result.oversized is None:
                result.oversized = (i, "number", MAX_NUMBER_CHARS)
            prev = "value"
            i = m.end()
            continue
        if c == "[":
            index = prev == "value" and not (in_matrix and had_space)
            stack.append((c, i, "index" if index else "matrix"))
            prev = "open"
        elif c in "({":
            stack.append((c, i, c))
            prev = "open"
        elif c in _CLOSER:
            if stack and stack[-1][0] == _CLOSER[c]:
                stack.pop()
            elif result.mismatch is None:
                opener = stack[-1] if stack else None
                result.mismatch = (i, c, opener[0] if opener else None, opener[1] if opener else None)
                if opener and c != "}":
                    stack.pop()
            prev = "value" if c in ")]" else "sep"
        elif c == "'":
            prev = "value"
        elif c in "+-" and i + 1 < n and source[i + 1] == c and prev == "value":
            i += 2            # postfix ++ / -- keep the operand a value
            continue
        else:
            prev = "op"
        i += 1
    result.text = "".join(out)
    result.open = [(ch, off) for ch, off, _ in stack]
    return result


def _starts_element(source: str, i: int) -> bool:
    """Does the token at i begin a new matrix element after whitespace (MATLAB's rule)?"""
    c = source[i]
    nxt = source[i + 1] if i + 1 < len(source) else ""
    if c.isalnum() or c in "_([\"":
        return True
    if c == "." and nxt.isdigit():
        return True
    if c == "!" and nxt != "=":
        return True
    if c in "+-":
        return nxt not in " \t\r\n\f\v=" and nxt != c and nxt != ""
    return False


_ESCAPES = re.compile(r'\\(x[0-9A-Fa-f]*|u[0-9A-Fa-f]{4}|U[0-9A-Fa-f]{8}|[0-7]{1,3}|.)', re.S)
_SIMPLE_ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "\\": "\\", '"': '"', "'": "'", "a": "\a",
                   "b": "\b", "f": "\f", "v": "\v", "?": "?", "e": "\x1b", "E": "\x1b"}


class EscapeError(ValueError):
    """A string literal C refuses (or whose bytes are not text): the message, the offset in the body."""

    def __init__(self, message: str, offset: int, hint: str) -> None:
        super().__init__(message)
        self.offset, self.hint = offset, hint


def unescape(body: str) -> str:
    """The value of a string literal's body, as C's char array holds it: the escapes (\\n, \\x41,
    \\101, \\u00b0, GNU's \\e) resolved to bytes, the text UTF-8, cut at the first NUL (C's strings end
    there).  Escaped bytes that are not UTF-8 text (\\xff alone) are an EscapeError."""
    if "\\" not in body:
        return body
    out = bytearray()
    pos = 0
    for m in _ESCAPES.finditer(body):
        out += body[pos:m.start()].encode("utf-8")
        pos = m.end()
        e = m.group(1)
        if e[0] == "x":
            if len(e) == 1:
                raise EscapeError("\\x used with no following hex digits", m.start(),
                                  "write the byte's hex digits after \\x, e.g. \\x41 for 'A'")
            value = int(e[1:], 16)
            if value > 0xFF:
                raise EscapeError(f"hex escape sequence '\\{e}' out of range (C reads every hex digit after \\x)",
                                  m.start(), "a byte is at most \\xff; write the characters after it as escapes too: \\x"
                                             + e[1:3] + "".join(f"\\x{ord(ch):02x}" for ch in e[3:]))
            out.append(value)
        elif e[0] in "uU":
            out += chr(int(e[1:], 16)).encode("utf-8")
        elif e[0] in "01234567":
            value = int(e, 8)
            if value > 0xFF:
                raise EscapeError(f"octal escape sequence '\\{e}' out of range", m.start(), "a byte is at most \\377")
            out.append(value)
        else:
            out += _SIMPLE_ESCAPES.get(e, e).encode("utf-8")
    out += body[pos:].encode("utf-8")
    nul = out.find(0)
    if nul >= 0:
        out = out[:nul]
    try:
        return out.decode("utf-8")
    except UnicodeDecodeError as err:
        raise EscapeError(f"the escaped bytes of this string are not UTF-8 text (byte {err.start + 1} is "
                          f"0x{out[err.start]:02x})", 0,
                          "JointLang strings are UTF-8 text: write the character itself, or its "
                          "UTF-8 bytes in full (\\xc2\\xb0 is °), or \\u00b0") from None
