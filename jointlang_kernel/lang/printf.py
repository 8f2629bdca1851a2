"""C's printf format strings: parsed once, checked against the arguments, then formatted."""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.lang.types import Type, article

# %[flags][width][.precision][length]conversion
_SPEC = re.compile(r"%([-+ #0]*)(\d+)?(?:\.(\d*))?(hh|h|ll|l|L)?(.?)", re.S)
CONVERSIONS = "diufFeEgGxXoscp%"
MAX_FIELD = 10_000   # largest printf width or precision: a bigger one would build a string of gigabytes
_ACCEPTS = {
    **{c: (Type.INT,) for c in "diuxXoc"},
    **{c: (Type.INT, Type.DOUBLE) for c in "fFeEgG"},
    "s": (Type.STRING,),
}


@dataclass(frozen=True)
class Conversion:
    text: str           # the spec as written, e.g. "%8.3f"
    conv: str           # conversion letter
    py: str             # the same spec for Python's %-formatting


@dataclass(frozen=True)
class Format:
    pieces: tuple[str | Conversion, ...]

    @property
    def conversions(self) -> list[Conversion]:
        return [p for p in self.pieces if isinstance(p, Conversion)]


class FormatError(ValueError):
    """A malformed format string; the message is student-facing."""


@functools.lru_cache(maxsize=256)
def parse_format(fmt: str) -> Format:
    pieces: list[str | Conversion] = []
    pos = 0
    for m in _SPEC.finditer(fmt):
        if m.start() > pos:
            pieces.append(fmt[pos:m.start()])
        flags, width, prec, _length, conv = m.groups()
        if conv == "%" and not (flags or width or prec):
            pieces.append("%")
        elif conv == "" :
            raise FormatError("the format string ends with a lone '%'; write '%%' to print a percent sign")
        elif conv not in CONVERSIONS or conv in "p%":
            raise FormatError(f"'%{conv}' is not a printf conversion; use %d %i %f %e %g %s %c or %%")
        else:
            for what, n in (("width", width), ("precision", prec)):
                if n and int(n) > MAX_FIELD:
                    raise FormatError(f"the {what} of '{m.group(0)}' is more than {MAX_FIELD} characters")
            py = "%" + flags + (width or "") + ("." + prec if prec is not None else "") + ("d" if conv in "iu" else conv)
            pieces.append(Conversion(m.group(0), conv, py))
        pos = m.end()
    if pos < len(fmt):
        pieces.append(fmt[pos:])
    return Format(tuple(pieces))


def type_problem(conv: Conversion, t: Type, n: int) -> str | None:
    """Why argument n (1-based after the format) of type t cannot be printed by conv, if it cannot."""
    if t in _ACCEPTS[conv.conv]:
        return None
    if t is Type.DOUBLE and conv.conv in "diuxXoc":
        return f"'{conv.text}' prints an int, but argument {n + 1} is a double; use '%f' or '%g' (or round it first)"
    if t is Type.MATRIX:
        return f"printf cannot print a matrix (argument {n + 1}); use disp(A) or print its elements A[i,j]"
    if t is Type.STRING:
        return f"'{conv.text}' prints a number, but argument {n + 1} is a string; use '%s'"
    return f"'{conv.text}' cannot print {article(t)} (argument {n + 1})"


def _type_of(v) -> Type:
    if isinstance(v, bool) or isinstance(v, int):
        return Type.INT
    if isinstance(v, float):
        return Type.DOUBLE
    if isinstance(v, str):
        return Type.STRING
    return Type.MATRIX


def sprintf(fmt: str, *args) -> str:
    """Format like C's printf; a malformed format or a wrong count or type is a runtime error."""
    try:
        f = parse_format(fmt)
    except FormatError as e:
        raise JointLangRuntimeError(str(e)) from None
    convs = f.conversions
    if len(convs) != len(args):
        raise JointLangRuntimeError(count_message(len(convs), len(args)))
    out = []
    k = 0
    for p in f.pieces:
        if isinstance(p, str):
            out.append(p)
            continue
        v = args[k]
        problem = type_problem(p, _type_of(v), k + 1)
        if problem:
            raise JointLangRuntimeError(problem)
        if p.conv == "c" and not 0 <= v < 0x110000:
            raise JointLangRuntimeError(f"'%c' needs a character code between 0 and 1114111, not {v}")
        if p.conv in "fFeEgG":
            v = float(v)
        elif p.conv in "diuxXoc":
            v = int(v)
        try:
            out.append(p.py % v)
        except ValueError:  # Python converts at most 4300 digits of an int to text
            raise JointLangRuntimeError(f"the int has too many digits to print with '{p.text}' (more than 4300)",
                                        hint="print it as a double with %g, or use smaller numbers") from None
        k += 1
    return "".join(out)


def count_message(wanted: int, given: int) -> str:
    conv = "conversion" if wanted == 1 else "conversions"
    arg = "value" if given == 1 else "values"
    return f"the format string has {wanted} {conv} but {given} {arg} to print"
