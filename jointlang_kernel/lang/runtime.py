"""Run-time helpers the compiled code calls: matrix operations, C integer arithmetic, indexing.

Matrices are 2-D float64 numpy arrays.  Every helper that builds a matrix returns a new array,
so a value is never shared between two variables.  Errors are JointLangRuntimeError without a
span; the interpreter adds the position of the construct that failed.
"""

from __future__ import annotations

import contextvars
import math
import sys
import threading
import weakref
from typing import Callable

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import JointLangError, JointLangRuntimeError
from jointlang_kernel.lang.limits import CURRENT, check_elements, check_memory


class JointLangWarning(JointLangError):
    """Not raised: rendered like an error (LINE:COL, caret) while the program goes on."""

    kind = "warning"

    def headline(self) -> str:
        """``FILE:LINE:COL: warning: MESSAGE`` in gcc's order, as errors are (editors and problem
        matchers read it), or ``warning: MESSAGE`` where there is no place; a graded notebook's
        nbgrader configuration lets both pass (``notebooks/nbgrader_config.py``)."""
        return warning_line(self.message, self.filename, self.span)


def warning_line(message: str, filename: str | None = None, span=None) -> str:
    """The one form of a warning's first line: gcc's ``FILE:LINE:COL: warning: MESSAGE``."""
    where = filename or ""
    if span is not None:
        where = f"{where}:{span.line}:{span.col}" if where else f"{span.line}:{span.col}"
    return f"{where}: warning: {message}" if where else f"warning: {message}"


def _print_warning(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr)


# where run-time warnings go; the interpreter points it at a function that adds LINE:COL
WARN: contextvars.ContextVar[Callable[[str], None]] = contextvars.ContextVar("jointlang_warn",
                                                                             default=_print_warning)


def warn(message: str) -> None:
    WARN.get()(message)


def interruptible(work: Callable, *args):
    """``work(*args)`` on a worker thread, the program waiting for it in slices of 50 ms: an
    interrupt (which only the main thread receives, and only between bytecodes) stops the program
    at once even while a long LAPACK call, which releases the GIL, runs on.  The abandoned call
    finishes in the background and its result is dropped.  It runs in a copy of the caller's
    context (numpy's error state, the limits)."""
    box: dict = {}
    context = contextvars.copy_context()

    def run() -> None:
        try:
            box["value"] = context.run(work, *args)
        except BaseException as exc:   # handed to the waiting program
            box["error"] = exc

    worker = threading.Thread(target=run, name="jointlang-numeric", daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(0.05)
    if "error" in box:
        raise box.pop("error")
    return box.pop("value")


LONG_WORK = 2e7   # multiply-adds from which a BLAS/LAPACK call runs on the worker (about 10 ms and up)


def numeric(work: float, func: Callable, *args):
    """``func(*args)``, on the worker thread when ``work`` (its multiply-adds) makes it long."""
    return interruptible(func, *args) if work > LONG_WORK else func(*args)


def size(a: np.ndarray) -> str:
    return f"{a.shape[0]}x{a.shape[1]}"


def is_matrix(x) -> bool:
    return isinstance(x, np.ndarray)


def as_matrix(x) -> np.ndarray:
    """A fresh 2-D float64 array (a scalar becomes 1x1, a 1-D sequence a column)."""
    a = np.array(x, dtype=np.float64)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    elif a.ndim == 1:
        a = a.reshape(-1, 1)
    elif a.ndim > 2:
        raise JointLangRuntimeError("a matrix must have two dimensions")
    return a


# ---- C integer semantics -----------------------------------------------------------------

INT_MIN, INT_MAX = -2**31, 2**31 - 1       # C's 32-bit int
_INT_HINT = "C's int holds -2147483648 to 2147483647; use a double for larger numbers"


def int_overflow(v: int) -> int:
    """An int result outside C's 32 bits: C's signed overflow is undefined, so JointLang stops."""
    raise JointLangRuntimeError(f"int overflow: the result {v} does not fit in C's 32-bit int", hint=_INT_HINT)


def idiv(a: int, b: int) -> int:
    """C's int / int: truncates toward zero; INT_MIN / -1 overflows."""
    if b == 0:
        raise JointLangRuntimeError("integer division by zero")
    q = a // b
    if q < 0 and q * b != a:
        q += 1
    if q > INT_MAX:
        int_overflow(q)
    return q


def imod(a: int, b: int) -> int:
    """C's %: the result has the sign of the dividend."""
    if b == 0:
        raise JointLangRuntimeError("integer remainder by zero ('%' with 0 on the right)")
    return a - idiv(a, b) * b


def imul(a: int, b: int) -> int:
    """int * int, an error when C's 32-bit product would overflow (13! does)."""
    p = a * b
    if INT_MIN <= p <= INT_MAX:
        return p
    int_overflow(p)


def to_int(x) -> int:
    """Assigning a double to an int truncates toward zero, as C does; outside C's int it is an error
    (C leaves that undefined)."""
    try:
        v = int(x)
    except (OverflowError, ValueError):
        raise JointLangRuntimeError(f"cannot store {x} in an int",
                                    hint="an int can only hold a finite whole number") from None
    if INT_MIN <= v <= INT_MAX:
        return v
    raise JointLangRuntimeError(f"cannot store {x} in an int: it is outside C's 32-bit int", hint=_INT_HINT)


def spow(a, b) -> float:
    """Scalar '^' (always a double, like C's pow)."""
    try:
        return math.pow(a, b)
    except ValueError:
        if a == 0:
            raise JointLangRuntimeError(f"0 raised to the negative power {b} is undefined") from None
        raise JointLangRuntimeError(f"{a}^{b} has no real result (a negative number raised to a fractional power)") from None
    except OverflowError:
        raise JointLangRuntimeError(f"{a}^{b} is too large for a double") from None


def ldiv(a, b) -> float:
    """MATLAB's scalar ``a \\ b``: b / a, one division (5 \\ 3 is 0.6, not 5^-1 * 3)."""
    if a == 0:
        raise JointLangRuntimeError("division by zero ('\\' with 0 on the left)")
    if b.__class__ is np.ndarray:
        return np.divide(b, a, dtype=np.float64)
    return b / float(a)


# ---- matrix arithmetic -------------------------------------------------------------------

def scalar(a: np.ndarray, needed_by: str, hint: str | None = None) -> float:
    """A matrix where a number is needed: a 1x1 matrix is its element (MATLAB's rule)."""
    if a.shape == (1, 1):
        return float(a[0, 0])
    raise JointLangRuntimeError(f"{needed_by} needs one number, but this is a {size(a)} matrix",
                                hint=hint or "only a 1x1 matrix stands for a number (as in MATLAB); "
                                             "pick one element, e.g. A[1,1]")


def _one_by_one(x) -> bool:
    return is_matrix(x) and x.shape == (1, 1)


def madd(a, b) -> np.ndarray:
    if is_matrix(a) and is_matrix(b) and a.shape != b.shape and not (_one_by_one(a) or _one_by_one(b)):
        raise JointLangRuntimeError(f"matrix sizes do not match for '+': {size(a)} and {size(b)}",
                                    hint="'+' and '-' need two matrices of the same size, or a matrix and a scalar")
    return np.add(a, b, dtype=np.float64)


def msub(a, b) -> np.ndarray:
    if is_matrix(a) and is_matrix(b) and a.shape != b.shape and not (_one_by_one(a) or _one_by_one(b)):
        raise JointLangRuntimeError(f"matrix sizes do not match for '-': {size(a)} and {size(b)}",
                                    hint="'+' and '-' need two matrices of the same size, or a matrix and a scalar")
    return np.subtract(a, b, dtype=np.float64)


def _product_mismatch(a: np.ndarray, b: np.ndarray) -> JointLangRuntimeError:
    return JointLangRuntimeError(
        f"matrix sizes do not match for '*': {size(a)} times {size(b)}",
        hint=f"A * B needs as many columns in A as rows in B (here {a.shape[1]} and {b.shape[0]})")


def mmul(a, b) -> np.ndarray:
    if a.__class__ is np.ndarray and b.__class__ is np.ndarray:
        if a.shape[1] != b.shape[0]:
            if a.shape == (1, 1) or b.shape == (1, 1):      # a 1x1 factor scales, as in MATLAB
                return np.multiply(a, b, dtype=np.float64)
            raise _product_mismatch(a, b)
        check_elements(a.shape[0], b.shape[1])  # an outer product can be far larger than its factors
        if a.shape[0] * a.shape[1] * b.shape[1] <= LONG_WORK:     # the 3x3 and 4x4 products of a course
            return a @ b
        return interruptible(np.matmul, a, b)
    return np.multiply(a, b, dtype=np.float64)


def mdiv(a: np.ndarray, s) -> np.ndarray:
    if s == 0:
        raise JointLangRuntimeError("division of a matrix by zero")
    return np.divide(a, s, dtype=np.float64)


def mneg(a: np.ndarray) -> np.ndarray:
    return np.negative(a)


def mtranspose(a: np.ndarray) -> np.ndarray:
    return a.T.copy()


def _square(a: np.ndarray, what: str) -> None:
    if a.shape[0] != a.shape[1]:
        raise JointLangRuntimeError(f"only a square matrix has an inverse; this one is {size(a)}",
                                    hint=f"{what} needs as many rows as columns")


def _singular(a: np.ndarray) -> JointLangRuntimeError:
    return JointLangRuntimeError(f"the {size(a)} matrix is singular, so it has no inverse",
                                 hint="a row (or column) is a combination of the others; check the matrix")


_EPS = sys.float_info.epsilon   # numpy's finfo(float64).eps, without importing numpy


def _norm1(a: np.ndarray) -> float:
    """The 1-norm (largest column sum of magnitudes); in Python, which for the small matrices of
    a course is several times faster than numpy's per-call overhead."""
    return max(sum(map(abs, column)) for column in a.T.tolist())


def _check_conditioning(a: np.ndarray, a_inv: np.ndarray) -> None:
    """MATLAB's warning when the reciprocal condition number 1/(|A|_1 |A^-1|_1) is below eps."""
    rcond = 1.0 / (_norm1(a) * _norm1(a_inv))
    if rcond < _EPS:
        warn(f"the {size(a)} matrix is close to singular or badly scaled, so the result may be inaccurate "
             f"(RCOND = {rcond:e})")


def inverse(a: np.ndarray) -> np.ndarray:
    """A^-1; a matrix that is singular in floating point (LAPACK finds a zero pivot) is an error,
    a nearly singular one a warning."""
    _square(a, "A^-1")
    if a.size == 0:
        return a.copy()
    try:
        a_inv = numeric(a.shape[0] ** 3, np.linalg.inv, a)
    except np.linalg.LinAlgError:
        raise _singular(a) from None
    _check_conditioning(a, a_inv)
    return a_inv


_IDENTITY: dict[int, np.ndarray] = {}


def solve(a: np.ndarray, b) -> np.ndarray:
    """``A^-1 * B`` computed as a linear solve: the same result, faster and more accurate.  The
    identity is solved for alongside B, so the one factorisation also gives the A^-1 that the
    nearly-singular check needs."""
    if b.__class__ is not np.ndarray:
        return mmul(inverse(a), b)
    n, m = a.shape
    if n == m == b.shape[0] and n:
        identity = _IDENTITY.get(n)
        if identity is None:
            identity = _IDENTITY[n] = np.eye(n)
        k = b.shape[1]
        try:
            both = numeric(n ** 3 + n * n * (k + n), np.linalg.solve, a, np.concatenate((b, identity), axis=1))
        except np.linalg.LinAlgError:
            raise _singular(a) from None
        _check_conditioning(a, both[:, k:])
        return both[:, :k]
    _square(a, "A^-1")
    if m != b.shape[0]:
        raise _product_mismatch(a, b)
    return np.zeros((0, b.shape[1]))


def mpow(a: np.ndarray, n) -> np.ndarray:
    """A^n for a square matrix and a whole number n; A^-1 is the inverse."""
    if a.shape[0] != a.shape[1]:
        raise JointLangRuntimeError(f"'^' needs a square matrix; this one is {size(a)}",
                                    hint="A^n multiplies A by itself, so A must have as many rows as columns")
    if n != int(n):
        raise JointLangRuntimeError(f"a matrix can only be raised to a whole-number power, not {n}")
    n = int(n)
    if n == -1:
        return inverse(a)
    if n < 0:
        return numeric(a.shape[0] ** 3 * (-n).bit_length() * 2, np.linalg.matrix_power, inverse(a), -n)
    return numeric(a.shape[0] ** 3 * n.bit_length() * 2, np.linalg.matrix_power, a, n).astype(np.float64)


# ---- literals and concatenation ----------------------------------------------------------

def concat(rows: list[list]) -> np.ndarray:
    """``[a b; c d]``: elements are scalars or matrices; sizes must fit (MATLAB rules)."""
    blocks = []
    for r, row in enumerate(rows, 1):
        parts = [as_matrix(x) if not is_matrix(x) else x for x in row]
        parts = [p for p in parts if p.size]
        if not parts:
            continue
        h = parts[0].shape[0]
        for p in parts[1:]:
            if p.shape[0] != h:
                raise JointLangRuntimeError(
                    f"cannot put a {size(p)} matrix beside a {size(parts[0])} one in row {r} of the matrix literal",
                    hint="elements side by side ([A b]) need the same number of rows")
        check_elements(h, sum(p.shape[1] for p in parts))
        blocks.append(np.hstack(parts) if len(parts) > 1 else parts[0].copy())
    if not blocks:
        return np.zeros((0, 0))
    w = blocks[0].shape[1]
    for b in blocks[1:]:
        if b.shape[1] != w:
            raise JointLangRuntimeError(
                f"cannot stack a {size(b)} row below a {size(blocks[0])} row in the matrix literal",
                hint="rows stacked with ';' ([A; r]) need the same number of columns")
    check_elements(sum(b.shape[0] for b in blocks), w)
    return np.vstack(blocks) if len(blocks) > 1 else blocks[0]


def row(values: list) -> np.ndarray:
    """Fast path for a literal row of scalars."""
    check_elements(1, len(values))
    return np.array([values], dtype=np.float64)


def matrix(values: list[list]) -> np.ndarray:
    """Fast path for a literal of scalar rows of equal length."""
    w = len(values[0])
    for i, r in enumerate(values[1:], 2):
        if len(r) != w:
            raise JointLangRuntimeError(f"row {i} of the matrix literal has {len(r)} elements, row 1 has {w}",
                                        hint="every row of a matrix needs the same number of elements")
    check_elements(len(values), w)
    return np.array(values, dtype=np.float64)


# ---- indexing ----------------------------------------------------------------------------

def _whole(i, what: str) -> int:
    if isinstance(i, float):
        if not i.is_integer():
            raise JointLangRuntimeError(f"{what} must be a whole number, not {i}")
        i = int(i)
    return i


def get1(a: np.ndarray, k) -> float:
    """v[k]: 1-based, column-major linear index."""
    k = _whole(k, "an index")
    n = a.size
    if not 1 <= k <= n:
        raise JointLangRuntimeError(f"index {k} is out of range for a {size(a)} matrix (valid: 1 to {n})",
                                    hint="indices start at 1" if k == 0 else None)
    k -= 1
    rows = a.shape[0]
    return float(a[k % rows, k // rows])


def get2(a: np.ndarray, i, j) -> float:
    i = _whole(i, "a row index")
    j = _whole(j, "a column index")
    r, c = a.shape
    if not (1 <= i <= r and 1 <= j <= c):
        raise JointLangRuntimeError(f"index [{i},{j}] is out of range for a {size(a)} matrix",
                                    hint="indices start at 1" if i == 0 or j == 0 else f"rows go from 1 to {r}, columns from 1 to {c}")
    return float(a[i - 1, j - 1])


def _grow(a: np.ndarray, r: int, c: int) -> np.ndarray:
    check_elements(r, c)
    g = np.zeros((r, c))
    g[: a.shape[0], : a.shape[1]] = a
    return g


# Vectors grown one element at a time live in a buffer with room to spare (doubling, as a list
# does), so n appends cost O(n), not O(n^2).  The variable holds a view of the buffer's first
# elements; every other use of the value copies it, so the view is the buffer's only user.
_SPARE: dict[int, weakref.ref] = {}   # id(buffer) -> the buffer, dropped when the buffer is freed


def _spare_room(a: np.ndarray) -> np.ndarray | None:
    """The growth buffer a is the leading part of, if it is one of ours (only _grow_vector makes
    views of one, and always of its leading elements)."""
    base = a.base
    if base is None:
        return None
    ref = _SPARE.get(id(base))
    return base if ref is not None and ref() is base else None


def _grow_vector(a: np.ndarray, k: int, along_rows: bool) -> np.ndarray:
    """a (a row, a column or empty) grown to k elements, zeros in between, in amortised O(1) per element."""
    buffer = _spare_room(a)
    capacity = 0 if buffer is None else buffer.size
    if k > capacity:
        check_elements(*((k, 1) if along_rows else (1, k)))
        capacity = max(k, min(2 * a.size, CURRENT.get().max_elements))
        check_memory(8 * capacity, f"growing a vector to {k} elements")
        fresh = np.zeros((capacity, 1) if along_rows else (1, capacity))
        fresh.ravel()[: a.size] = a.ravel()
        key = id(fresh)
        _SPARE[key] = weakref.ref(fresh, lambda _, key=key: _SPARE.pop(key, None))
        buffer = fresh
    return buffer[:k] if along_rows else buffer[:, :k]


def set1(a: np.ndarray, k, value) -> np.ndarray:
    """v[k] = x; a vector (or an empty matrix) grows as in MATLAB; returns the matrix to keep."""
    k = _whole(k, "an index")
    if k < 1:
        raise JointLangRuntimeError(f"index {k} is out of range: indices start at 1")
    r, c = a.shape
    if k > a.size:
        if r <= 1 or c == 0:
            a = _grow_vector(a, k, along_rows=False)
        elif c == 1:
            a = _grow_vector(a, k, along_rows=True)
        else:
            raise JointLangRuntimeError(f"index {k} is out of range for a {size(a)} matrix (valid: 1 to {a.size})",
                                        hint="only a row or column vector grows through a single index; use A[i,j]")
        r = a.shape[0]
    k -= 1
    a[k % r, k // r] = value
    return a


def set2(a: np.ndarray, i, j, value) -> np.ndarray:
    i = _whole(i, "a row index")
    j = _whole(j, "a column index")
    if i < 1 or j < 1:
        raise JointLangRuntimeError(f"index [{i},{j}] is out of range: indices start at 1")
    r, c = a.shape
    if i > r or j > c:
        empty = r == c == 0
        if i == 1 and (r == 1 or empty):
            a = _grow_vector(a, j, along_rows=False)
        elif j == 1 and (c == 1 or empty):
            a = _grow_vector(a, i, along_rows=True)
        else:
            a = _grow(a, max(i, r), max(j, c))
    a[i - 1, j - 1] = value
    return a



# ---- MATLAB's ranges, 'end', ':', masks and parts of a matrix -----------------------------

class Mask:
    """A 0/1 matrix meant as MATLAB's logical index (v[v > 0]): its non-zero places are taken."""

    __slots__ = ("places",)

    def __init__(self, a: np.ndarray) -> None:
        self.places = a != 0


def mask(a: np.ndarray) -> Mask:
    return Mask(a)


def end(a: np.ndarray, k: int, n: int) -> int:
    """MATLAB's 'end' as index k of n: the number of elements (one index), rows or columns."""
    return int(a.size if n == 1 else a.shape[k])


def span(start, step, stop) -> np.ndarray:
    """a:step:b as Octave makes it: start + k*step for k = 0, 1, ... while within stop (a tolerance of
    a few eps for steps like 0.1), as a row; empty when it runs the other way."""
    if step == 0 or (stop - start) * step < 0 or not all(map(math.isfinite, (start, step, stop))):
        if step == 0 or (stop - start) * step < 0:
            return np.zeros((1, 0))
        raise JointLangRuntimeError("a range needs finite numbers")
    n = int(math.floor((stop - start) / step * (1 + 4 * _EPS))) + 1
    check_elements(1, n)
    out = start + np.arange(n) * float(step)
    if n and (out[-1] - stop) * step > 0:
        out[-1] = stop
    return out.reshape(1, -1)


def _places(i, extent: int, what: str) -> np.ndarray:
    """One index of A[...] as 0-based positions: ':' all, a mask its places, else whole numbers >= 1."""
    if i is None:
        return np.arange(extent)
    if i.__class__ is Mask:
        places = i.places.T.ravel()
        if places.size > extent and places[extent:].any():
            raise JointLangRuntimeError(f"the mask has a 1 at place {int(np.flatnonzero(places)[-1]) + 1}, "
                                        f"beyond the {extent} {what}")
        return np.flatnonzero(places)
    values = np.asarray(i, dtype=np.float64).T.ravel() if i.__class__ is np.ndarray else np.array([float(i)])
    if values.size and not (np.all(values == np.floor(values)) and values.min() >= 1):
        bad = next(v for v in values.tolist() if v != math.floor(v) or v < 1)
        raise JointLangRuntimeError(f"index {_show(bad)} is not a whole number of 1 or more",
                                    hint="indices start at 1; a 0/1 matrix indexes as a mask only when it is a "
                                         "comparison written in the index (v[v > 0])")
    return values.astype(np.intp) - 1


def _show(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(x)


def index(a: np.ndarray, args: tuple) -> np.ndarray:
    """A part of a matrix: v[2:4], A[2:end, :], v[v > 0], A[:, [1 3]] (MATLAB's shapes)."""
    r, c = a.shape
    if len(args) == 1:
        places = _places(args[0], a.size, "elements")
        if places.size and places.max() >= a.size:
            raise JointLangRuntimeError(f"index {int(places.max()) + 1} is out of range for a {size(a)} matrix "
                                        f"(valid: 1 to {a.size})")
        flat = a.T.ravel()[places]
        i = args[0]
        if i is None or i.__class__ is Mask and r != 1 and c != 1:
            return flat.reshape(-1, 1)           # A[:] and a mask of a matrix: a column
        if r == 1 or (c == 1 and i.__class__ is not Mask and (i.__class__ is not np.ndarray or 1 in i.shape)):
            return flat.reshape(1, -1) if r == 1 else flat.reshape(-1, 1)   # a vector keeps its direction
        if i.__class__ is Mask:
            return flat.reshape(-1, 1)
        return flat.reshape(i.shape) if i.__class__ is np.ndarray else flat.reshape(1, 1)
    rows = _places(args[0], r, "rows")
    cols = _places(args[1], c, "columns")
    for places, extent, what in ((rows, r, "row"), (cols, c, "column")):
        if places.size and places.max() >= extent:
            raise JointLangRuntimeError(f"{what} {int(places.max()) + 1} is out of range for a {size(a)} matrix")
    return a[np.ix_(rows, cols)]


def index_set(a: np.ndarray, args: tuple, value) -> np.ndarray:
    """A[part] = value: value one number (every place gets it) or as many numbers as places; the
    matrix grows as in MATLAB when an index passes its end; returns the matrix to keep."""
    r, c = a.shape
    if len(args) == 1:
        places = _places(args[0], a.size, "elements")
        need = int(places.max()) + 1 if places.size else 0
        if need > a.size:
            if r > 1 and c > 1:
                raise JointLangRuntimeError(f"index {need} is out of range for a {size(a)} matrix",
                                            hint="only a row or column vector grows through a single index")
            a = _grow(a, need, 1) if c == 1 and r > 1 else _grow(a, 1, need)
            r, c = a.shape
        flat = a.T.copy().ravel()
        flat[places] = _values_for(value, places.size)
        return flat.reshape(c, r).T.copy()
    rows = _places(args[0], r, "rows")
    cols = _places(args[1], c, "columns")
    need_r = max(r, int(rows.max()) + 1 if rows.size else 0)
    need_c = max(c, int(cols.max()) + 1 if cols.size else 0)
    if (need_r, need_c) != (r, c):
        a = _grow(a, need_r, need_c)
    if value.__class__ is np.ndarray and value.shape != (1, 1):
        if value.shape != (rows.size, cols.size) and value.size != rows.size * cols.size:
            raise JointLangRuntimeError(f"cannot put a {size(value)} matrix into a {rows.size}x{cols.size} part",
                                        hint="the part and the value need the same size, or the value one number")
        value = value.reshape(cols.size, rows.size).T if value.shape != (rows.size, cols.size) else value
    elif value.__class__ is np.ndarray:
        value = float(value[0, 0])
    a[np.ix_(rows, cols)] = value
    return a


def _values_for(value, count: int):
    if value.__class__ is not np.ndarray:
        return float(value)
    if value.size == 1:
        return float(value.ravel()[0])
    if value.size != count:
        raise JointLangRuntimeError(f"cannot put {value.size} numbers ({size(value)}) into {count} places",
                                    hint="the part and the value need the same number of elements, or the value one number")
    return value.T.ravel()


# ---- MATLAB's A \ B and A / B --------------------------------------------------------------

def left_divide(a: np.ndarray, b) -> np.ndarray:
    """A \\ B: for a square A the solve of A^-1 * B; for any other A the least-squares solution
    (minimum norm), as Octave computes it (LAPACK's gelsd)."""
    if a.shape[0] == a.shape[1] or b.__class__ is not np.ndarray:
        return solve(a, b)
    if a.shape[0] != b.shape[0]:
        raise JointLangRuntimeError(f"matrix sizes do not match for '\\': {size(a)} and {size(b)}",
                                    hint="A \\ b needs as many rows in A as in b")
    return np.linalg.lstsq(a, b, rcond=None)[0]


def right_divide(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A / B, MATLAB's solution X of X*B = A: (B' \\ A')'."""
    if b.shape == (1, 1):
        return mdiv(a, float(b[0, 0]))
    if a.shape[1] != b.shape[1]:
        raise JointLangRuntimeError(f"matrix sizes do not match for '/': {size(a)} and {size(b)}",
                                    hint="A / B needs as many columns in A as in B")
    return left_divide(b.T.copy(), a.T.copy()).T.copy()
