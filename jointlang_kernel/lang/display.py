"""How values look to a student: MATLAB-style text (disp, cell results) and an HTML table."""

from __future__ import annotations

import math

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.lang.types import Type


def _scalar(x: float) -> str:
    """MATLAB's 'format short' for one number: whole numbers plain, others with 4 decimals."""
    if isinstance(x, (bool, np.bool_)):
        return str(int(x))
    if isinstance(x, int):
        try:
            return str(x)
        except ValueError:  # more than 4300 digits
            return _big_int(x)
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "Inf" if x > 0 else "-Inf"
    if x.is_integer() and abs(x) < 1e10:
        return str(int(x))
    # Octave's format short: 5 significant digits, e-notation outside 0.01 <= |x| < 10^4
    digits = math.floor(math.log10(abs(x))) + 1
    if digits >= 5 or digits <= -2:
        return f"{x:.4e}"
    decimals = 5 - digits if digits > 0 else 4 if digits == 0 else 6
    return f"{x:.{decimals}f}"


def _big_int(x: int) -> str:
    """An int too long to convert to text, as MATLAB's short e-notation (1.2346e+5000)."""
    e = int(math.log10(abs(x)))
    lead = abs(x) // 10 ** (e - 4)
    while lead >= 100_000:
        lead, e = lead // 10, e + 1
    while lead < 10_000:
        e -= 1
        lead = abs(x) // 10 ** (e - 4)
    return f"{'-' if x < 0 else ''}{lead // 10_000}.{lead % 10_000:04d}e+{e}"


def _matrix_cells(a: np.ndarray) -> list[list[str]]:
    finite = a[np.isfinite(a)]
    whole = bool(np.all(finite == np.round(finite))) and (finite.size == 0 or np.max(np.abs(finite)) < 1e10)
    big = finite.size and (np.max(np.abs(finite)) >= 1e5 or np.min(np.abs(finite[finite != 0]), initial=1.0) < 1e-4)

    def cell(x: float) -> str:
        if math.isnan(x):
            return "NaN"
        if math.isinf(x):
            return "Inf" if x > 0 else "-Inf"
        if whole or x == 0:
            return str(int(x))
        if big:
            return f"{x:.4e}"
        return f"{x:.4f}"

    return [[cell(float(x)) for x in r] for r in a]


def format_value(value, type: Type) -> str:
    """The text disp() prints (without the trailing newline)."""
    if type is Type.STRING:
        return str(value)
    if type is Type.VOID or value is None:
        return ""
    if type is Type.MATRIX or isinstance(value, np.ndarray):
        a = np.asarray(value, dtype=np.float64)
        if a.size == 0:
            return f"[]({a.shape[0]}x{a.shape[1]})"
        cells = _matrix_cells(a)
        width = max(len(c) for r in cells for c in r)
        return "\n".join("".join(c.rjust(width + 3) for c in r) for r in cells)
    if type is Type.INT:
        return _scalar(int(value))
    return _scalar(float(value))


def html_value(value, type: Type) -> str | None:
    """A small HTML table for a matrix (notebooks show it next to the text); None otherwise."""
    import html     # here, not at the top: a command-line run never needs it

    if type is not Type.MATRIX:
        return None
    a = np.asarray(value, dtype=np.float64)
    if a.size == 0:
        return None
    cells = _matrix_cells(a)
    body = "".join("<tr>" + "".join(f"<td style=\"text-align:right\">{html.escape(c)}</td>" for c in r) + "</tr>"
                   for r in cells)
    return f"<table class=\"jointlang-matrix\" title=\"{a.shape[0]}x{a.shape[1]} matrix\">{body}</table>"
