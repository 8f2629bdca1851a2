"""C's printf format strings: parsed once, checked against the arguments, then formatted."""

from __future__ import annotations

import functools
import math
import re

from jointlang_kernel.deferred import numpy as np
from dataclasses import dataclass

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.lang.types import Type, article

# %[flags][width][.precision][length]conversion
_SPEC = re.compile(r"%([-+ #0]*)(\d+)?(?:\.(\d*))?(hh|h|ll|l|L|j|z|t)?(.?)", re.S)
CONVERSIONS = "diufFeEgGxXoscp%"
MAX_FIELD = 10_000   # largest printf width or precision: a bigger one would build a string of gigabytes
_ACCEPTS = {
    **{c: (Type.INT,) for c in "diuxXoc"},
    **{c: (Type.INT, Type.DOUBLE) for c in "fFeEgG"},
    "s": (Type.STRING,),
}
# the length modifiers C allows with each conversion (l on a floating conversion is C99's no-op)
_LENGTHS = {**{c: ("", "hh", "h", "l", "ll") for c in "diuxXo"}, **{c: ("", "l") for c in "fFeEgG"},
            "c": ("",), "s": ("",)}
# the bits of the C type each integer length modifier prints: char, short, int, long, long long
_BITS = {"hh": 8, "h": 16, "": 32, "l": 64, "ll": 64}
INT_MIN, INT_MAX = -2**31, 2**31 - 1
LONG_MIN, LONG_MAX = -2**63, 2**63 - 1


@dataclass(frozen=True)
class Conversion:
    """One % conversion of a format string, parsed once."""

    text: str               # the spec as written, e.g. "%8.3f"
    conv: str               # conversion letter
    flags: str = ""
    width: int = 0
    precision: int | None = None
    length: str = ""        # "", "hh", "h", "l" or "ll"


@dataclass(frozen=True)
class Format:
    """A parsed format string: literal text and conversions, in order."""

    pieces: tuple[str | Conversion, ...]

    @property
    def conversions(self) -> list[Conversion]:
        return [p for p in self.pieces if isinstance(p, Conversion)]


class FormatError(ValueError):
    """A malformed format string; the message is student-facing."""


def _length_problem(spec: str, length: str, conv: str) -> str:
    if conv in "diuxXo":
        return (f"'{spec}': the length modifier '{length}' does not exist for JointLang ints; "
                "use none, hh (char), h (short), l (long) or ll (long long)")
    if conv in "fFeEgG":
        return f"'{spec}': a JointLang double is C's double, which takes no length modifier (or 'l'); write '%{conv}'"
    return f"'{spec}': '%{conv}' takes no length modifier in JointLang; write '%{conv}'"


@functools.lru_cache(maxsize=256)
def parse_format(fmt: str) -> Format:
    pieces: list[str | Conversion] = []
    pos = 0
    for m in _SPEC.finditer(fmt):
        if m.start() > pos:
            pieces.append(fmt[pos:m.start()])
        flags, width, prec, length, conv = m.groups()
        length = length or ""
        if conv == "%" and not (flags or width or prec or length):
            pieces.append("%")
        elif conv == "" and not (flags or width or prec or length):
            raise FormatError("the format string ends with a lone '%'; write '%%' to print a percent sign")
        elif conv not in CONVERSIONS or conv in "p%" or conv == "":
            shown = m.group(0) if (length or conv in ("", "%")) else "%" + conv
            raise FormatError(f"'{shown}' is not a printf conversion; use %d %i %f %e %g %s %c or %%")
        elif length not in _LENGTHS[conv]:
            raise FormatError(_length_problem(m.group(0), length, conv))
        else:
            for what, n in (("width", width), ("precision", prec)):
                if n and int(n) > MAX_FIELD:
                    raise FormatError(f"the {what} of '{m.group(0)}' is more than {MAX_FIELD} characters")
            precision = None if prec is None else int(prec or "0")
            pieces.append(Conversion(m.group(0), conv, flags, int(width or "0"), precision, length))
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
        out.append(format_one(p, v))
        k += 1
    return "".join(out)


def sprintf_cycle(fmt: str, *args) -> str:
    """Octave's printf with matrices: every matrix's elements (column by column) and the other
    values in one list; the format is used again until the list is used up, and the output stops at
    the first conversion left without a value ("%d %d\\n" of [1 2 3] is "1 2\\n3 ")."""
    try:
        f = parse_format(fmt)
    except FormatError as e:
        raise JointLangRuntimeError(str(e)) from None
    values: list = []
    for a in args:
        values.extend(a.T.ravel().tolist() if a.__class__ is np.ndarray else [a])
    if not f.conversions:
        return "".join(f.pieces)
    out: list[str] = []
    k = 0
    if not values:      # no values at all: the format once, its conversions empty
        return "".join(p if isinstance(p, str) else "" for p in f.pieces)
    while True:
        for p in f.pieces:
            if isinstance(p, str):
                out.append(p)
                continue
            if k == len(values):
                return "".join(out)
            v = values[k]
            k += 1
            if isinstance(v, float) and p.conv in "diuxXoc":
                if not v.is_integer():
                    raise JointLangRuntimeError(
                        f"'{p.text}' prints an int, but value {k} to print is {v!r}",
                        hint="use '%g' or '%f' for numbers with a fraction (Octave would switch to one silently)")
                v = int(v)
            problem = type_problem(p, _type_of(v), k)
            if problem:
                raise JointLangRuntimeError(problem.replace(f"argument {k + 1}", f"value {k}"))
            out.append(format_one(p, v))
        if k == len(values):
            return "".join(out)


def count_message(wanted: int, given: int) -> str:
    conv = "conversion" if wanted == 1 else "conversions"
    arg = "value" if given == 1 else "values"
    return f"the format string has {wanted} {conv} but {given} {arg} to print"


def format_one(conv: Conversion, v) -> str:
    """One value printed by one conversion, as glibc's printf prints it."""
    c = conv.conv
    if c in "fFeEgG":
        return _floating(conv, float(v))
    if c == "s":
        return _string(conv, v)
    v = int(v)
    if c == "c":
        if not 0 <= v <= 127:   # above ASCII C prints one byte of a multi-byte character: no text
            raise JointLangRuntimeError(f"'%c' prints an ASCII character code between 0 and 127, not {v}",
                                        hint='print other characters inside a string with %s, e.g. printf("%s", "é")')
        return _pad(conv, "", chr(v), zeros=False)
    return _integer(conv, v)


def _string(conv: Conversion, v: str) -> str:
    """%s as C prints a char array: width and precision count bytes of the UTF-8 text ("°C" is 3)."""
    if v.isascii():
        text = v if conv.precision is None else v[:conv.precision]
        return _pad(conv, "", text, zeros=False)
    data = v.encode("utf-8")
    if conv.precision is not None and conv.precision < len(data):
        data = data[:conv.precision]
        try:
            data.decode("utf-8")
        except UnicodeDecodeError:
            raise JointLangRuntimeError(
                f"'{conv.text}' would cut the string {v!r} inside a character (C counts bytes, and "
                "a character outside ASCII takes 2 to 4)", hint="choose a precision that ends on a whole character") from None
    room = conv.width - len(data)
    text = data.decode("utf-8")
    if room <= 0:
        return text
    return text + " " * room if "-" in conv.flags else " " * room + text


def _integer(conv: Conversion, v: int) -> str:
    c, bits = conv.conv, _BITS[conv.length]
    if conv.length or c not in "di":
        _in_c_range(conv, v)
    if c in "di":
        if conv.length in ("hh", "h"):
            v = (v + 2 ** (bits - 1)) % 2 ** bits - 2 ** (bits - 1)   # C converts to signed char / short
        sign = "-" if v < 0 else "+" if "+" in conv.flags else " " if " " in conv.flags else ""
        magnitude = abs(v)
    else:
        sign, magnitude = "", v % 2 ** bits                            # C's unsigned view of the bits
    try:
        digits = {"d": str, "i": str, "u": str, "x": "{:x}".format, "X": "{:X}".format,
                  "o": "{:o}".format}[c](magnitude)
    except ValueError:  # Python converts at most 4300 digits of an int to text
        raise JointLangRuntimeError(f"the int has too many digits to print with '{conv.text}' (more than 4300)",
                                    hint="print it as a double with %g, or use smaller numbers") from None
    if conv.precision is not None:
        digits = "" if conv.precision == 0 and magnitude == 0 else digits.rjust(conv.precision, "0")
    prefix = ""
    if "#" in conv.flags:
        if c == "o" and not digits.startswith("0"):
            digits = "0" + digits
        elif c in "xX" and magnitude != 0:
            prefix = "0" + c
    return _pad(conv, sign + prefix, digits, zeros=conv.precision is None)


def _in_c_range(conv: Conversion, v: int) -> None:
    """A value C's int (or long, for l and ll) cannot hold has no C output: say so."""
    if conv.length in ("l", "ll"):
        if not LONG_MIN <= v <= LONG_MAX:
            raise JointLangRuntimeError(
                f"'{conv.text}' prints a 64-bit C long, which holds -{2**63} to {LONG_MAX}; {v} is outside",
                hint="print such a large int with %d")
        return
    if not INT_MIN <= v <= INT_MAX:
        what = "an unsigned view of a C int" if conv.conv in "uxXo" else "a C int narrowed to " + (
            "a char" if conv.length == "hh" else "a short")
        raise JointLangRuntimeError(
            f"'{conv.text}' prints {what}, and a C int holds {INT_MIN} to {INT_MAX}; {v} is outside",
            hint=f"print it with %d, or with '%l{conv.conv}' for a 64-bit value")


def _floating(conv: Conversion, x: float) -> str:
    if math.isfinite(x):
        spec = "%" + conv.flags + (str(conv.width) if conv.width else "")
        spec += "" if conv.precision is None else f".{conv.precision}"
        return (spec + conv.conv) % x
    # glibc: inf/nan (INF/NAN for the capital conversions), a sign also on NaN, never zero-padded
    text = "inf" if math.isinf(x) else "nan"
    if conv.conv in "FEG":
        text = text.upper()
    negative = math.copysign(1.0, x) < 0
    sign = "-" if negative else "+" if "+" in conv.flags else " " if " " in conv.flags else ""
    return _pad(conv, sign, text, zeros=False)


def _pad(conv: Conversion, head: str, body: str, *, zeros: bool) -> str:
    """head (sign, 0x) and body padded to the width: left-justified with '-', zeros after the head
    with '0' where C zero-pads, else spaces in front."""
    room = conv.width - len(head) - len(body)
    if room <= 0:
        return head + body
    if "-" in conv.flags:
        return head + body + " " * room
    if zeros and "0" in conv.flags:
        return head + "0" * room + body
    return " " * room + head + body
