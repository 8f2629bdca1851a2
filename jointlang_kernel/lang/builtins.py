"""The built-in function table: every built-in has a typed signature and one paragraph of docs.

Other parts add their own (the robot's PushJointPoly, StartTimer, ...) through
``Interpreter(builtins=...)``; the checker treats them exactly like these.  printf, disp and
assert are special forms the checker handles itself (printf is variadic, disp takes any type);
their entries here carry the signature and the documentation.  To add a built-in, add one
``_fn(...)`` line to the table below: name, parameters, return type, doc and function.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Callable

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.lang.degrees import cosd, sind, tand
from jointlang_kernel.lang.limits import check_elements
from jointlang_kernel.lang.runtime import interruptible, inverse, numeric, size
from jointlang_kernel.lang.types import Type

I, D, S, M, V = Type.INT, Type.DOUBLE, Type.STRING, Type.MATRIX, Type.VOID


@dataclass(frozen=True)
class Param:
    """One parameter of a built-in: its name and type, as the signature shows them."""

    name: str
    type: Type | None          # None: any type (disp's value)


def format_signature(returns: Type, name: str, params, required: int | None = None, variadic: bool = False) -> str:
    """The C-style prototype of a built-in or a user function, e.g. ``double atan2(double y, double x)``;
    optional parameters (from index ``required`` on) in brackets.  Every signature shown is made here."""
    parts = []
    for k, p in enumerate(params):
        text = p.name if p.type is None else f"{p.type} {p.name}"
        parts.append(f"[{text}]" if required is not None and k >= required else text)
    if variadic:
        parts.append("...")
    return f"{returns} {name}({', '.join(parts)})"


@dataclass(frozen=True)
class Builtin:
    """A built-in function, declared once: the checker, the compiler, completion, Shift-Tab and %help
    all read this.  A special form (printf, disp, assert) is checked and compiled by hand; its
    entry carries the signature and doc.  A built-in that ``prints`` returns its text, and the
    compiled call hands it to the interpreter's output, as printf's text is."""

    name: str
    params: tuple[Param, ...]
    returns: Type
    doc: str
    func: Callable[..., object] | None
    required: int | None = None
    variadic: bool = False
    prints: bool = False
    on_matrix: Callable[..., np.ndarray] | None = None   # the form taken when an argument is a matrix
    matrix_required: int = 1                             # how many arguments that form needs at least
    returns_with_all: Type | None = None   # the result type when every optional argument is given (size(A, 1))

    @property
    def min_args(self) -> int:
        return len(self.params) if self.required is None else self.required

    @property
    def signature(self) -> str:
        return format_signature(self.returns, self.name, self.params, self.required, self.variadic)


@dataclass(frozen=True)
class Constant:
    """A named constant (``pi``): its type, value and doc, read by the checker, compiler and help."""

    name: str
    type: Type
    value: float
    doc: str


# ---- implementations ---------------------------------------------------------------------

def _domain(name: str, f: Callable[[float], float], ok: Callable[[float], bool], why: str):
    def checked(x: float) -> float:
        if not ok(x):
            raise JointLangRuntimeError(f"{name}({_num(x)}) is undefined: {why}")
        return f(x)
    return checked


def _num(x) -> str:
    return str(int(x)) if float(x).is_integer() else repr(float(x))


def _log(x: float) -> float:
    if x <= 0:
        raise JointLangRuntimeError(f"log({_num(x)}) is undefined: the logarithm needs a positive number")
    return math.log(x)


def _log10(x: float) -> float:
    if x <= 0:
        raise JointLangRuntimeError(f"log10({_num(x)}) is undefined: the logarithm needs a positive number")
    return math.log10(x)


def _exp(x: float) -> float:
    try:
        return math.exp(x)
    except OverflowError:
        raise JointLangRuntimeError(f"exp({_num(x)}) is too large for a double") from None


def _pow(x: float, y: float) -> float:
    from jointlang_kernel.lang.runtime import spow
    return spow(x, y)


def _fmod(x: float, y: float) -> float:
    if y == 0:
        raise JointLangRuntimeError("fmod(x, 0) is undefined: the divisor is zero")
    if math.isinf(x):
        raise JointLangRuntimeError(f"fmod({_num(x)}, y) is undefined: x must be a finite number")
    return math.fmod(x, y)


def _round(x: float) -> float:
    """C's round: halves away from zero (Python's round() rounds halves to even), exactly: x - floor(x)
    is exact, where floor(x + 0.5) rounds 0.49999999999999994 up; a zero keeps x's sign (-0.4 gives -0)."""
    if not math.isfinite(x):
        return x  # as in C: NaN and the infinities round to themselves
    a = abs(x)
    r = math.floor(a)
    if a - r >= 0.5:
        r += 1
    return math.copysign(r, x)


def _whole(f):
    """floor/ceil (and trunc) as C has them: a double with x's sign (ceil(-0.5) is -0), and NaN or an
    infinity stays what it is."""
    return lambda x: math.copysign(f(x), x) if math.isfinite(x) else x


def _angle(name: str, f):
    """A trigonometric function; the angle must be finite (sin(Inf) has no value)."""
    def checked(x: float) -> float:
        if not math.isfinite(x):
            raise JointLangRuntimeError(f"{name}({_num(x)}) is undefined: the angle must be a finite number")
        return f(x)
    return checked


def _dims(name: str, r: int, c: int) -> None:
    if r < 0 or c < 0:
        raise JointLangRuntimeError(f"{name} needs sizes of 0 or more, not {r}x{c}")
    check_elements(r, c)


def _zeros(r: int, c: int) -> np.ndarray:
    _dims("zeros", r, c)
    return np.zeros((r, c))


def _ones(r: int, c: int) -> np.ndarray:
    _dims("ones", r, c)
    return np.ones((r, c))


def _eye(n: int) -> np.ndarray:
    _dims("eye", n, n)
    return np.eye(n)


def _det(a: np.ndarray) -> float:
    if a.shape[0] != a.shape[1]:
        raise JointLangRuntimeError(f"det needs a square matrix; this one is {size(a)}")
    if not a.size:
        return 1.0
    from scipy.linalg import lapack  # imported on first use: scipy.linalg costs a quarter second
    lu, pivots, _ = numeric(a.shape[0] ** 3, lapack.dgetrf, a)   # interruptible when large
    # Octave's det: the product of U's diagonal kept as mantissa and exponent (frexp after each
    # factor), so det([1 2; 3 4]) is -2 and det(2*eye(3)) is 8 exactly, as there
    c, exponent = 1.0, 0
    for i in range(a.shape[0]):
        d = float(lu[i, i])
        c *= -d if pivots[i] != i else d
        c, e = math.frexp(c)
        exponent += e
    return math.ldexp(c, exponent)


def _norm(a: np.ndarray) -> float:
    """The 2-norm: Euclidean length of a vector, largest singular value of a matrix."""
    if a.size == 0:
        return 0.0
    if 1 in a.shape:
        return float(np.linalg.norm(a.ravel()))
    if not np.isfinite(a).all():  # no singular values: NaN if any element is NaN, else Inf (as MATLAB)
        return math.nan if np.isnan(a).any() else math.inf
    if min(a.shape) < _GRAM_FROM:
        return float(np.linalg.norm(a, 2))
    return _largest_singular_value(a)


_GRAM_FROM = 200   # from this size on, norm() computes only the largest singular value


def _largest_singular_value(a: np.ndarray) -> float:
    """sqrt of the largest eigenvalue of the Gram matrix of A scaled to |A| <= 1, found by Lanczos
    (ARPACK): for the largest singular value forming A'A loses nothing (the relative error stays
    near eps), and numpy's norm(A, 2) computes all min(m, n) singular values by a full SVD to keep
    one (19 s for 2500x2500 on one core).  Both steps stop at once on an interrupt: the product
    runs on a worker thread, the Lanczos iteration steps in Python."""
    from scipy.sparse.linalg import ArpackNoConvergence, eigsh   # scipy: imported on first use

    scale = float(np.abs(a).max())
    if scale == 0:
        return 0.0
    b = a / scale
    gram = interruptible(np.matmul, b.T, b) if a.shape[1] <= a.shape[0] else interruptible(np.matmul, b, b.T)
    start = np.random.default_rng(0).standard_normal(gram.shape[0])     # the same answer every time
    try:
        top = float(eigsh(gram, k=1, which="LA", tol=0, v0=start, return_eigenvectors=False)[0])
    except ArpackNoConvergence:
        top = float(interruptible(np.linalg.eigvalsh, gram)[-1])
    return scale * math.sqrt(max(top, 0.0))


def _shown(x: float) -> str:
    """A checked value as a check shows it: a whole number without decimals (112), others to 3 (0.125)."""
    x = float(x) + 0.0
    return f"{x:.0f}" if x.is_integer() and abs(x) < 1e15 else f"{x:.3f}"


def _check(what: str, actual: float, expected: float, tol: float) -> str:
    """A graded check: an error that says what went wrong (so nbgrader's cell scores 0 and its
    feedback shows the sentence), or one short line of success to print."""
    if not tol >= 0:
        raise JointLangRuntimeError(f"check needs a tolerance of 0 or more, not {_num(tol)}")
    if not abs(actual - expected) <= tol:      # NaN never passes
        raise JointLangRuntimeError(f"{what}: got {_shown(actual)}, expected {expected:g} \u00b1 {tol:g}")
    return f"\u2713 {what}: {_shown(actual)}\n"


def _check_between(what: str, actual: float, low: float, high: float) -> str:
    """check() for a range (at least low and at most high), for results with more than one right value."""
    if not low <= high:
        raise JointLangRuntimeError(f"checkBetween needs low <= high, not {_num(low)} and {_num(high)}")
    if not low <= actual <= high:
        raise JointLangRuntimeError(f"{what}: got {_shown(actual)}, expected between {low:g} and {high:g}")
    return f"\u2713 {what}: {_shown(actual)}\n"


def _check_angle(what: str, actual: float, expected: float, tol: float, period: float) -> str:
    """check() for angles equal modulo ``period`` (360 for a heading, 180 for an axis such as a
    region's orientation): the message shows both angles, not their wrapped difference."""
    if not tol >= 0:
        raise JointLangRuntimeError(f"checkAngle needs a tolerance of 0 or more, not {_num(tol)}")
    if not period > 0:
        raise JointLangRuntimeError(f"checkAngle needs a period greater than 0, not {_num(period)}")
    apart = abs(math.remainder(actual - expected, period)) if math.isfinite(actual - expected) else math.nan
    if not apart <= tol:
        raise JointLangRuntimeError(f"{what}: got {_shown(actual)}, expected {expected:g} \u00b1 {tol:g} "
                                    f"(angles equal modulo {period:g}; these are {_shown(apart)} apart)")
    return f"\u2713 {what}: {_shown(actual)}\n"


def _check_matrix(what: str, actual: np.ndarray, expected: np.ndarray, tol: float) -> str:
    """check() for matrices: the size first, then the element furthest from its expected value."""
    if not tol >= 0:
        raise JointLangRuntimeError(f"checkMatrix needs a tolerance of 0 or more, not {_num(tol)}")
    if actual.shape != expected.shape:
        raise JointLangRuntimeError(f"{what}: got a {size(actual)} matrix, expected {size(expected)}")
    if actual.size:
        deviation = np.abs(actual - expected)
        deviation[np.isnan(deviation)] = np.inf
        r, c = np.unravel_index(int(np.argmax(deviation)), deviation.shape)
        if not deviation[r, c] <= tol:
            raise JointLangRuntimeError(f"{what}: element ({r + 1},{c + 1}) is {_shown(actual[r, c])}, "
                                        f"expected {expected[r, c]:g} \u00b1 {tol:g}")
    return f"\u2713 {what}: {size(actual)}, within {tol:g}\n"


def _fn(name: str, params: str, returns: Type, doc: str, func, required=None, variadic=False, prints=False,
        on_matrix=None, matrix_required=1, returns_with_all=None) -> Builtin:
    ps = []
    for item in params.split(","):
        item = item.strip()
        if item:
            *t, n = item.split()
            ps.append(Param(n, {"int": I, "double": D, "string": S, "matrix": M}[t[0]] if t else None))
    if on_matrix is True:        # element by element, with the scalar form's checks
        on_matrix = _each(func)
    if on_matrix is not None and "matrix" not in doc:
        doc += " On a matrix, element by element (a matrix of the same size)."
    return Builtin(name, tuple(ps), returns, doc, func, required, variadic, prints, on_matrix, matrix_required,
                   returns_with_all)


def _each(f):
    """f applied to every element, the arguments broadcast as MATLAB does (a scalar with a matrix, or
    two matrices of one size); the scalar form's checks and rounding, element by element."""
    def apply(*args):
        arrays = [a if a.__class__ is np.ndarray else None for a in args]
        shape = next(a.shape for a in arrays if a is not None)
        for a in arrays:
            if a is not None and a.shape != shape:
                raise JointLangRuntimeError(f"matrix sizes do not match: {size(a)} and {shape[0]}x{shape[1]}",
                                            hint="element by element needs matrices of one size, or a number")
        columns = [a.ravel().tolist() if a is not None else [float(x)] * (shape[0] * shape[1])
                   for a, x in zip(arrays, args)]
        return np.array([f(*xs) for xs in zip(*columns)], dtype=np.float64).reshape(shape)
    return apply


def _along(a: np.ndarray) -> int:
    """The axis MATLAB reduces: along a row vector, else down the columns."""
    return 1 if a.shape[0] == 1 else 0


def _reduce(cumulative, empty: float):
    """sum/prod as Octave computes them: one element after another (a running total), column-wise;
    ``cumulative`` names numpy's running function (looked up at the call: numpy is deferred)."""
    def reduce(a: np.ndarray) -> np.ndarray:
        if a.size == 0:
            return np.full((1, 1), empty)
        axis = _along(a)
        return np.take(getattr(np, cumulative)(a, axis=axis), [-1], axis=axis)
    return reduce


def _mean(a: np.ndarray) -> np.ndarray:
    if a.size == 0:
        return np.full((1, 1), math.nan)
    axis = _along(a)
    return _reduce("cumsum", 0.0)(a) / a.shape[axis]


def _cumulative(f):
    return lambda a: getattr(np, f)(a, axis=_along(a)) if a.size else a.copy()


def _diff(a: np.ndarray) -> np.ndarray:
    return np.diff(a, axis=_along(a)) if a.size else a.copy()


def _extreme(pick, name: str):
    """max/min of a matrix: of a vector its largest (smallest) element, of a matrix each column's;
    NaN passed over (as MATLAB); of two arguments element by element.  ``pick`` names numpy's function."""
    def reduce(a, b=None):
        if b is not None:
            return _each(_NAN_AWARE[name])(a, b)
        if a.size == 0:
            return np.zeros((0, 0))
        axis = _along(a)
        with np.errstate(invalid="ignore"):
            out = getattr(np, pick)(a, axis=axis, keepdims=True)
        return out
    return reduce


def _size(a: np.ndarray, dim: int | None = None):
    if dim is None:
        return np.array([[float(a.shape[0]), float(a.shape[1])]])
    if dim < 1:
        raise JointLangRuntimeError(f"size(A, {dim}): the dimension starts at 1")
    return int(a.shape[dim - 1]) if dim <= 2 else 1


def _find(a: np.ndarray) -> np.ndarray:
    k = np.flatnonzero(a.T.ravel() != 0).astype(np.float64) + 1     # column-major, 1-based
    return k.reshape(1, -1) if a.shape[0] == 1 and a.ndim == 2 and a.shape[1] != 1 else k.reshape(-1, 1)


def _any_all(test):
    def reduce(a: np.ndarray) -> np.ndarray:
        if a.size == 0:
            return np.full((1, 1), float(test == "all"))
        return getattr(np, test)(a != 0, axis=_along(a), keepdims=True).astype(np.float64)
    return reduce


def _vector3(a: np.ndarray, name: str) -> np.ndarray:
    if a.size != 3 or 1 not in a.shape:
        raise JointLangRuntimeError(f"{name} needs vectors of 3 elements, not a {size(a)} matrix")
    return a.ravel()


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    x, y = _vector3(a, "cross"), _vector3(b, "cross")
    c = np.array([x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]])
    return c.reshape(a.shape)


def _dot(a: np.ndarray, b: np.ndarray) -> float:
    if a.size != b.size or 1 not in a.shape or 1 not in b.shape:
        raise JointLangRuntimeError(f"dot needs two vectors of one length, not {size(a)} and {size(b)}")
    return float(sum(x * y for x, y in zip(a.ravel().tolist(), b.ravel().tolist())))


def _linspace(a: float, b: float, n: int) -> np.ndarray:
    """Octave's linspace: a + k*delta, the last element b itself."""
    if n < 1:
        return np.zeros((1, 0))
    check_elements(1, n)
    if n == 1:
        return np.array([[b]])
    delta = (b - a) / (n - 1)
    out = a + np.arange(n) * delta
    out[-1] = b
    return out.reshape(1, -1)


def _mod(x: float, y: float) -> float:
    """MATLAB's mod: the sign of y; mod(x, 0) is x."""
    if y == 0:
        return x
    r = math.fmod(x, y)
    if r != 0 and (r < 0) != (y < 0):
        r += y
    return r


def _rem(x: float, y: float) -> float:
    """MATLAB's rem: the sign of x (C's fmod); rem(x, 0) is x."""
    return x if y == 0 else math.fmod(x, y)


def _fmin(a: float, b: float) -> float:
    return b if a != a or b < a else a


def _fmax(a: float, b: float) -> float:
    return b if a != a or b > a else a


_NAN_AWARE = {"max": _fmax, "min": _fmin}


_RAD, _DEG = math.pi / 180.0, 180.0 / math.pi
_in_unit = lambda x: -1.0 <= x <= 1.0  # noqa: E731

_TABLE = [
    _fn("sin", "double x", D, "Sine of x, with x in radians (sind takes degrees).", _angle("sin", math.sin), on_matrix=True),
    _fn("cos", "double x", D, "Cosine of x, with x in radians (cosd takes degrees).", _angle("cos", math.cos), on_matrix=True),
    _fn("tan", "double x", D, "Tangent of x, with x in radians (tand takes degrees).", _angle("tan", math.tan), on_matrix=True),
    _fn("asin", "double x", D, "Arc sine of x in radians, for x between -1 and 1.",
        _domain("asin", math.asin, _in_unit, "the arc sine needs a value between -1 and 1"), on_matrix=True),
    _fn("acos", "double x", D, "Arc cosine of x in radians, for x between -1 and 1.",
        _domain("acos", math.acos, _in_unit, "the arc cosine needs a value between -1 and 1"), on_matrix=True),
    _fn("atan", "double x", D, "Arc tangent of x in radians, between -pi/2 and pi/2.", math.atan, on_matrix=True),
    _fn("atan2", "double y, double x", D,
        "Angle in radians of the point (x, y) from the x axis, between -pi and pi; note y comes first.", math.atan2, on_matrix=True),
    _fn("sind", "double x", D, "Sine of x, with x in degrees; exact at multiples of 90 (sind(180) == 0).", sind, on_matrix=True),
    _fn("cosd", "double x", D, "Cosine of x, with x in degrees; exact at multiples of 90 (cosd(90) == 0).", cosd, on_matrix=True),
    _fn("tand", "double x", D, "Tangent of x, with x in degrees; 0 at multiples of 180, Inf at 90 + k*180.", tand, on_matrix=True),
    _fn("asind", "double x", D, "Arc sine of x in degrees, for x between -1 and 1.",
        _domain("asind", lambda x: math.asin(x) * _DEG, _in_unit, "the arc sine needs a value between -1 and 1"), on_matrix=True),
    _fn("acosd", "double x", D, "Arc cosine of x in degrees, for x between -1 and 1.",
        _domain("acosd", lambda x: math.acos(x) * _DEG, _in_unit, "the arc cosine needs a value between -1 and 1"), on_matrix=True),
    _fn("atand", "double x", D, "Arc tangent of x in degrees, between -90 and 90.", lambda x: math.atan(x) * _DEG, on_matrix=True),
    _fn("atan2d", "double y, double x", D,
        "Angle in degrees of the point (x, y) from the x axis, between -180 and 180; note y comes first.",
        lambda y, x: math.atan2(y, x) * _DEG, on_matrix=True),
    _fn("sqrt", "double x", D, "Square root of x, for x of 0 or more.",
        _domain("sqrt", math.sqrt, lambda x: x >= 0, "the square root needs a number of 0 or more"), on_matrix=True),
    _fn("abs", "double x", D, "Absolute value of x.", lambda x: abs(x), on_matrix=True),
    _fn("exp", "double x", D, "e raised to the power x.", _exp, on_matrix=True),
    _fn("log", "double x", D, "Natural logarithm of x, for x greater than 0.", _log, on_matrix=True),
    _fn("log10", "double x", D, "Base-10 logarithm of x, for x greater than 0.", _log10, on_matrix=True),
    _fn("pow", "double x, double y", D, "x raised to the power y (the same as x^y).", _pow, on_matrix=True),
    _fn("floor", "double x", D, "The largest whole number not greater than x (a double).", _whole(math.floor), on_matrix=True),
    _fn("ceil", "double x", D, "The smallest whole number not less than x (a double).", _whole(math.ceil), on_matrix=True),
    _fn("round", "double x", D, "x rounded to the nearest whole number, halves away from zero (a double).", _round, on_matrix=True),
    _fn("fmod", "double x, double y", D, "The remainder of x / y with the sign of x, like C's fmod.", _fmod, on_matrix=True),
    _fn("min", "double a, double b", D, "The smaller of a and b; a NaN is passed over (min(2, NaN) is 2), as in "
        "MATLAB and C's fmin. min(v) of a vector is its smallest element, of a matrix each column's.", _fmin,
        on_matrix=_extreme("nanmin", "min")),
    _fn("max", "double a, double b", D, "The larger of a and b; a NaN is passed over (max(1, NaN) is 1), as in "
        "MATLAB and C's fmax. max(v) of a vector is its largest element, of a matrix each column's.", _fmax,
        on_matrix=_extreme("nanmax", "max")),
    _fn("deg2rad", "double degrees", D, "Converts an angle from degrees to radians.", lambda x: x * _RAD, on_matrix=True),
    _fn("rad2deg", "double radians", D, "Converts an angle from radians to degrees.", lambda x: x * _DEG, on_matrix=True),
    _fn("fabs", "double x", D, "C's name for abs: the absolute value of x.", lambda x: abs(x), on_matrix=True),
    _fn("trunc", "double x", D, "x with its fraction dropped, toward zero (a double, -0 for -0.5), as C's trunc.",
        _whole(math.trunc), on_matrix=True),
    _fn("fix", "double x", D, "MATLAB's name for trunc: x rounded toward zero.", _whole(math.trunc), on_matrix=True),
    _fn("hypot", "double x, double y", D, "sqrt(x^2 + y^2) without overflow or underflow on the way, as C's hypot.",
        math.hypot, on_matrix=True),
    _fn("fmin", "double a, double b", D, "C's fmin: the smaller of a and b, a NaN passed over.", _fmin, on_matrix=True),
    _fn("fmax", "double a, double b", D, "C's fmax: the larger of a and b, a NaN passed over.", _fmax, on_matrix=True),
    _fn("log2", "double x", D, "Base-2 logarithm of x, for x greater than 0.",
        _domain("log2", math.log2, lambda x: x > 0, "the logarithm needs a positive number"), on_matrix=True),
    _fn("cbrt", "double x", D, "The cube root of x (negative for a negative x), as C's cbrt.", math.cbrt,
        on_matrix=True),
    _fn("sinh", "double x", D, "Hyperbolic sine of x.", math.sinh, on_matrix=True),
    _fn("cosh", "double x", D, "Hyperbolic cosine of x.", math.cosh, on_matrix=True),
    _fn("tanh", "double x", D, "Hyperbolic tangent of x.", math.tanh, on_matrix=True),
    _fn("mod", "double x, double y", D, "MATLAB's mod: x - floor(x/y)*y, with the sign of y; mod(x, 0) is x.",
        _mod, on_matrix=True),
    _fn("rem", "double x, double y", D, "MATLAB's rem: the remainder of x / y with the sign of x (C's fmod); "
        "rem(x, 0) is x.", _rem, on_matrix=True),
    _fn("isnan", "double x", I, "1 if x is NaN, else 0.", lambda x: int(x != x), on_matrix=True),
    _fn("isinf", "double x", I, "1 if x is Inf or -Inf, else 0.", lambda x: int(math.isinf(x)), on_matrix=True),
    _fn("sum", "matrix A", M, "The sum of a vector's elements; of a matrix, each column's sum (a row). "
        "Added one after another, as Octave does.", _reduce("cumsum", 0.0)),
    _fn("prod", "matrix A", M, "The product of a vector's elements; of a matrix, each column's (a row).",
        _reduce("cumprod", 1.0)),
    _fn("mean", "matrix A", M, "The mean of a vector's elements; of a matrix, each column's (a row).", _mean),
    _fn("cumsum", "matrix A", M, "The running sums of a vector; of a matrix, down each column.",
        _cumulative("cumsum")),
    _fn("diff", "matrix A", M, "The differences of neighbours, [v(2)-v(1) v(3)-v(2) ...]; of a matrix, "
        "down each column (one row fewer).", _diff),
    _fn("size", "matrix A, int dim", M, "size(A) is [rows cols]; size(A, 1) the number of rows, size(A, 2) "
        "of columns (an int).", _size, required=1, returns_with_all=I),
    _fn("numel", "matrix A", I, "The number of elements of A (rows times columns).", lambda a: int(a.size)),
    _fn("length", "matrix A", I, "The larger of A's two sizes (0 for an empty matrix).",
        lambda a: int(max(a.shape)) if a.size else 0),
    _fn("isempty", "matrix A", I, "1 if A has no elements, else 0.", lambda a: int(a.size == 0)),
    _fn("find", "matrix A", M, "The (1-based, column-major) indices of A's non-zero elements: a row for a "
        "row vector, else a column; v[find(v > 0)] is v[v > 0].", _find),
    _fn("any", "matrix A", M, "1 if any element of a vector is non-zero, else 0; of a matrix, per column.",
        _any_all("any")),
    _fn("all", "matrix A", M, "1 if every element of a vector is non-zero, else 0; of a matrix, per column.",
        _any_all("all")),
    _fn("cross", "matrix a, matrix b", M, "The cross product of two 3-element vectors.", _cross),
    _fn("dot", "matrix a, matrix b", D, "The dot product of two vectors of one length.", _dot),
    _fn("linspace", "double a, double b, int n", M, "A row of n numbers from a to b, evenly spaced (Octave's).",
        _linspace),
    _fn("zeros", "int rows, int cols", M, "A rows-by-cols matrix of zeros.", _zeros),
    _fn("ones", "int rows, int cols", M, "A rows-by-cols matrix of ones.", _ones),
    _fn("eye", "int n", M, "The n-by-n identity matrix.", _eye),
    _fn("inv", "matrix A", M, "The inverse of the square matrix A (the same as A^-1); an error if A is singular.", inverse),
    _fn("det", "matrix A", D, "The determinant of the square matrix A.", _det),
    _fn("transpose", "matrix A", M, "The transpose of A (the same as A').", lambda a: a.T.copy()),
    _fn("rows", "matrix A", I, "The number of rows of A.", lambda a: int(a.shape[0])),
    _fn("cols", "matrix A", I, "The number of columns of A.", lambda a: int(a.shape[1])),
    _fn("norm", "matrix A", D, "The length of a vector A (2-norm); for a matrix its largest singular value.", _norm),
    _fn("printf", "string format", V,
        "printf(format, ...) prints text as C's printf does, replacing each conversion in the format by the "
        "next value: %d or %i an int, %u %x %X %o an int as C's unsigned int, %f %F %e %E %g %G a number, "
        "%s a string, %c an ASCII code, %% a percent sign; flags (- + space # 0), width, precision and the "
        "length modifiers hh h l ll work as in C (\"%8.3f\", \"%#06x\").", None, variadic=True),
    _fn("disp", "value", V,
        "disp(value) prints any value on its own line, as MATLAB does: matrices as aligned columns.", None),
    _fn("assert", "int condition, string message", V,
        "assert(condition, message) stops the program with the message if the condition is false "
        "(0); check() also says what was expected and what came.", None, required=1),
    _fn("check", "string what, double actual, double expected, double tol", V,
        "check(what, actual, expected, tol) is for check cells: it stops with \"what: got 0, "
        "expected 90 \u00b1 0.5\" when actual is further than tol from expected, and else prints "
        "\"\u2713 what: 89.900\" (a whole number without decimals, others to 3).", _check, prints=True),
    _fn("checkBetween", "string what, double actual, double low, double high", V,
        "checkBetween(what, actual, low, high) is check() for a range: it stops with \"what: got 3, "
        "expected between 5 and 10\" unless low <= actual <= high, and else prints \"\u2713 what: 7.500\".",
        _check_between, prints=True),
    _fn("checkAngle", "string what, double actual, double expected, double tol, double period", V,
        "checkAngle(what, actual, expected, tol, period) is check() for angles equal modulo period (360 for a "
        "heading, 180 for an orientation such as RegionOrientation's): it stops with \"what: got 85.196, expected "
        "-84 \u00b1 3 (angles equal modulo 180; these are 10.804 apart)\" when they are further apart than tol, and "
        "else prints \"\u2713 what: 95.196\".",
        _check_angle, prints=True),
    _fn("checkMatrix", "string what, matrix actual, matrix expected, double tol", V,
        "checkMatrix(what, actual, expected, tol) is check() for matrices: it stops when the sizes differ "
        "or names the element furthest from its expected value, and else prints \"\u2713 what\" "
        "with the size.", _check_matrix, prints=True),
]

STANDARD_BUILTINS: dict[str, Builtin] = {b.name: b for b in _TABLE}
# built-ins whose names are everyday variable names (int sum = 0;): a variable or parameter may take
# one and hides the built-in where it is visible, as in MATLAB
MAY_BE_VARIABLES = frozenset({"sum", "prod", "mean", "diff", "size", "numel", "length", "isempty", "find", "any",
                              "all", "cross", "dot", "mod", "rem", "fix", "trunc", "linspace", "cumsum", "fmin",
                              "fmax", "hypot"})
MATRIX_FORM = "jbm_"    # the Python name prefix of a built-in's matrix form in compiled code

# checked and compiled by hand (printf is variadic, disp takes any type, assert's message is optional)
SPECIAL_FORMS = frozenset({"printf", "disp", "assert"})

CONSTANTS: dict[str, Constant] = {c.name: c for c in [
    Constant("pi", D, math.pi, "The constant pi = 3.14159..., the ratio of a circle's circumference to its diameter."),
    Constant("M_PI", D, math.pi, "C's name (from math.h) for pi = 3.14159..."),
    Constant("Inf", D, math.inf, "MATLAB's positive infinity (-Inf the negative one); C's INFINITY."),
    Constant("INFINITY", D, math.inf, "C's positive infinity (from math.h); MATLAB's Inf."),
    Constant("NaN", D, math.nan, "MATLAB's not-a-number: every comparison with it is false, isnan(x) finds it; C's NAN."),
    Constant("NAN", D, math.nan, "C's not-a-number (from math.h); MATLAB's NaN."),
    Constant("eps", D, sys.float_info.epsilon, "MATLAB's eps: the distance from 1.0 to the next double, "
             "2.2204e-16 (C's DBL_EPSILON)."),
    Constant("true", I, 1, "The int 1, as MATLAB's true and C's stdbool true."),
    Constant("false", I, 0, "The int 0, as MATLAB's false and C's stdbool false."),
    Constant("INT_MAX", I, 2**31 - 1, "C's largest int, 2147483647 (from limits.h)."),
    Constant("INT_MIN", I, -2**31, "C's smallest int, -2147483648 (from limits.h)."),
]}
