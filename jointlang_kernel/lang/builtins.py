"""The built-in function table: every built-in has a typed signature and one paragraph of docs.

Other parts add their own (the robot's PushJointPoly, StartTimer, ...) through
``Interpreter(builtins=...)``; the checker treats them exactly like these.  printf, disp and
assert are special forms the checker handles itself (printf is variadic, disp takes any type);
their entries here carry the signature and the documentation.  To add a built-in, add one
``_fn(...)`` line to the table below: name, parameters, return type, doc and function.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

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
    """C's round: halves away from zero (Python's round() rounds halves to even)."""
    if not math.isfinite(x):
        return x  # as in C: NaN and the infinities round to themselves
    return float(math.floor(x + 0.5)) if x >= 0 else -float(math.floor(-x + 0.5))


def _whole(f):
    """floor/ceil as C has them: a double, and NaN or an infinity stays what it is."""
    return lambda x: float(f(x)) if math.isfinite(x) else x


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
    return float(numeric(a.shape[0] ** 3, np.linalg.det, a)) if a.size else 1.0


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


def _check(what: str, actual: float, expected: float, tol: float) -> str:
    """A graded check: an error that says what went wrong (so nbgrader's cell scores 0 and its
    feedback shows the sentence), or one short line of success to print."""
    if not tol >= 0:
        raise JointLangRuntimeError(f"check needs a tolerance of 0 or more, not {_num(tol)}")
    if not abs(actual - expected) <= tol:      # NaN never passes
        raise JointLangRuntimeError(f"{what}: got {actual:.3f}, expected {expected:g} \u00b1 {tol:g}")
    return f"\u2713 {what}: {actual:.3f}\n"


def _check_between(what: str, actual: float, low: float, high: float) -> str:
    """check() for a range (at least low and at most high), for results with more than one right value."""
    if not low <= high:
        raise JointLangRuntimeError(f"checkBetween needs low <= high, not {_num(low)} and {_num(high)}")
    if not low <= actual <= high:
        raise JointLangRuntimeError(f"{what}: got {actual:.3f}, expected between {low:g} and {high:g}")
    return f"\u2713 {what}: {actual:.3f}\n"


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
            raise JointLangRuntimeError(f"{what}: element ({r + 1},{c + 1}) is {actual[r, c]:.3f}, "
                                        f"expected {expected[r, c]:g} \u00b1 {tol:g}")
    return f"\u2713 {what}: {size(actual)}, within {tol:g}\n"


def _fn(name: str, params: str, returns: Type, doc: str, func, required=None, variadic=False, prints=False) -> Builtin:
    ps = []
    for item in params.split(","):
        item = item.strip()
        if item:
            *t, n = item.split()
            ps.append(Param(n, {"int": I, "double": D, "string": S, "matrix": M}[t[0]] if t else None))
    return Builtin(name, tuple(ps), returns, doc, func, required, variadic, prints)


_RAD, _DEG = math.pi / 180.0, 180.0 / math.pi
_in_unit = lambda x: -1.0 <= x <= 1.0  # noqa: E731

_TABLE = [
    _fn("sin", "double x", D, "Sine of x, with x in radians (sind takes degrees).", _angle("sin", math.sin)),
    _fn("cos", "double x", D, "Cosine of x, with x in radians (cosd takes degrees).", _angle("cos", math.cos)),
    _fn("tan", "double x", D, "Tangent of x, with x in radians (tand takes degrees).", _angle("tan", math.tan)),
    _fn("asin", "double x", D, "Arc sine of x in radians, for x between -1 and 1.",
        _domain("asin", math.asin, _in_unit, "the arc sine needs a value between -1 and 1")),
    _fn("acos", "double x", D, "Arc cosine of x in radians, for x between -1 and 1.",
        _domain("acos", math.acos, _in_unit, "the arc cosine needs a value between -1 and 1")),
    _fn("atan", "double x", D, "Arc tangent of x in radians, between -pi/2 and pi/2.", math.atan),
    _fn("atan2", "double y, double x", D,
        "Angle in radians of the point (x, y) from the x axis, between -pi and pi; note y comes first.", math.atan2),
    _fn("sind", "double x", D, "Sine of x, with x in degrees; exact at multiples of 90 (sind(180) == 0).", sind),
    _fn("cosd", "double x", D, "Cosine of x, with x in degrees; exact at multiples of 90 (cosd(90) == 0).", cosd),
    _fn("tand", "double x", D, "Tangent of x, with x in degrees; 0 at multiples of 180, Inf at 90 + k*180.", tand),
    _fn("asind", "double x", D, "Arc sine of x in degrees, for x between -1 and 1.",
        _domain("asind", lambda x: math.asin(x) * _DEG, _in_unit, "the arc sine needs a value between -1 and 1")),
    _fn("acosd", "double x", D, "Arc cosine of x in degrees, for x between -1 and 1.",
        _domain("acosd", lambda x: math.acos(x) * _DEG, _in_unit, "the arc cosine needs a value between -1 and 1")),
    _fn("atand", "double x", D, "Arc tangent of x in degrees, between -90 and 90.", lambda x: math.atan(x) * _DEG),
    _fn("atan2d", "double y, double x", D,
        "Angle in degrees of the point (x, y) from the x axis, between -180 and 180; note y comes first.",
        lambda y, x: math.atan2(y, x) * _DEG),
    _fn("sqrt", "double x", D, "Square root of x, for x of 0 or more.",
        _domain("sqrt", math.sqrt, lambda x: x >= 0, "the square root needs a number of 0 or more")),
    _fn("abs", "double x", D, "Absolute value of x.", lambda x: abs(x)),
    _fn("exp", "double x", D, "e raised to the power x.", _exp),
    _fn("log", "double x", D, "Natural logarithm of x, for x greater than 0.", _log),
    _fn("log10", "double x", D, "Base-10 logarithm of x, for x greater than 0.", _log10),
    _fn("pow", "double x, double y", D, "x raised to the power y (the same as x^y).", _pow),
    _fn("floor", "double x", D, "The largest whole number not greater than x (a double).", _whole(math.floor)),
    _fn("ceil", "double x", D, "The smallest whole number not less than x (a double).", _whole(math.ceil)),
    _fn("round", "double x", D, "x rounded to the nearest whole number, halves away from zero (a double).", _round),
    _fn("fmod", "double x, double y", D, "The remainder of x / y with the sign of x, like C's fmod.", _fmod),
    _fn("min", "double a, double b", D, "The smaller of a and b.", lambda a, b: a if a <= b else b),
    _fn("max", "double a, double b", D, "The larger of a and b.", lambda a, b: a if a >= b else b),
    _fn("deg2rad", "double degrees", D, "Converts an angle from degrees to radians.", lambda x: x * _RAD),
    _fn("rad2deg", "double radians", D, "Converts an angle from radians to degrees.", lambda x: x * _DEG),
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
        "check(what, actual, expected, tol) is for check cells: it stops with \"what: got 0.000, "
        "expected 90 \u00b1 0.5\" when actual is further than tol from expected, and else prints "
        "\"\u2713 what: 90.000\".", _check, prints=True),
    _fn("checkBetween", "string what, double actual, double low, double high", V,
        "checkBetween(what, actual, low, high) is check() for a range: it stops with \"what: got 3.000, "
        "expected between 5 and 10\" unless low <= actual <= high, and else prints \"\u2713 what: 7.000\".",
        _check_between, prints=True),
    _fn("checkMatrix", "string what, matrix actual, matrix expected, double tol", V,
        "checkMatrix(what, actual, expected, tol) is check() for matrices: it stops when the sizes differ "
        "or names the element furthest from its expected value, and else prints \"\u2713 what\" "
        "with the size.", _check_matrix, prints=True),
]

STANDARD_BUILTINS: dict[str, Builtin] = {b.name: b for b in _TABLE}

# checked and compiled by hand (printf is variadic, disp takes any type, assert's message is optional)
SPECIAL_FORMS = frozenset({"printf", "disp", "assert"})

CONSTANTS: dict[str, Constant] = {c.name: c for c in [
    Constant("pi", D, math.pi, "The constant pi = 3.14159..., the ratio of a circle's circumference to its diameter."),
]}
