"""MATLAB's element-wise operators ``.*``, ``./`` and ``.^`` on matrices (at least one operand is a
matrix; scalar ones compile to plain arithmetic).  The operands have one size, or one of them is a
number or a 1x1 matrix; as with '/' and '^', a zero divisor, 0 to a negative power and a negative
number to a fractional power are errors, not Inf or NaN."""

from __future__ import annotations

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.lang.limits import check_elements
from jointlang_kernel.lang.runtime import size


def _operands(op: str, a, b) -> tuple[np.ndarray, np.ndarray]:
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if x.ndim == 2 and y.ndim == 2 and x.shape != y.shape and x.size != 1 and y.size != 1:
        raise JointLangRuntimeError(f"matrix sizes do not match for '{op}': {size(x)} and {size(y)}",
                                    hint=f"'{op}' needs two matrices of the same size, or a matrix and a number")
    shape = x.shape if x.ndim == 2 and x.size != 1 else y.shape if y.ndim == 2 else x.shape
    check_elements(*shape)
    if x.ndim == 2 and x.size == 1 and shape != x.shape:
        x = x.reshape(())
    if y.ndim == 2 and y.size == 1 and shape != y.shape:
        y = y.reshape(())
    return x, y


def emul(a, b) -> np.ndarray:
    x, y = _operands(".*", a, b)
    return np.multiply(x, y)


def ediv(a, b) -> np.ndarray:
    x, y = _operands("./", a, b)
    if (y == 0).any():
        raise JointLangRuntimeError("division by zero in './': the divisor has an element 0")
    return np.divide(x, y)


def epow(a, b) -> np.ndarray:
    x, y = _operands(".^", a, b)
    x, y = np.broadcast_arrays(x, y)
    if ((x == 0) & (y < 0)).any():
        raise JointLangRuntimeError("0 raised to a negative power is undefined (in '.^')")
    if ((x < 0) & (y != np.floor(y))).any():
        raise JointLangRuntimeError("a negative number raised to a fractional power has no real result (in '.^')")
    return np.power(x, y)


_COMPARE = {"<": "less", "<=": "less_equal", ">": "greater", ">=": "greater_equal", "==": "equal",
            "!=": "not_equal"}   # numpy's names (looked up when a matrix is compared, not at import)


def ecompare(a, b, op: str) -> np.ndarray:
    """MATLAB's comparison of a matrix, element by element: 1 where it holds, else 0."""
    if a.__class__ is np.ndarray and b.__class__ is np.ndarray and a.shape != b.shape \
            and a.shape != (1, 1) and b.shape != (1, 1):
        raise JointLangRuntimeError(f"matrix sizes do not match for '{op}': {a.shape[0]}x{a.shape[1]} and "
                                    f"{b.shape[0]}x{b.shape[1]}",
                                    hint="element by element needs two matrices of one size, or a matrix and a number")
    return getattr(np, _COMPARE[op])(a, b).astype(np.float64)
