"""The run-time helpers compiled code calls, each under the one name the compiler and the
interpreter both take from here (``helper("madd")`` is ``_rt_madd`` in the code's globals)."""

from __future__ import annotations

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.lang import elementwise as ew
from jointlang_kernel.lang import runtime as rt
from jointlang_kernel.lang.printf import sprintf, sprintf_cycle

_PREFIX = "_rt_"
TOP = _PREFIX + "top"          # the function holding a unit's top-level statements


def _assert(cond, message: str = "assertion failed") -> None:
    if not cond:
        raise JointLangRuntimeError(message)


SHARED = {
    "madd": rt.madd, "msub": rt.msub, "mmul": rt.mmul, "mdiv": rt.mdiv, "mpow": rt.mpow, "mneg": rt.mneg,
    "solve": rt.solve, "left_divide": rt.left_divide, "right_divide": rt.right_divide, "inverse": rt.inverse, "mtranspose": rt.mtranspose,
    "spow": rt.spow, "ldiv": rt.ldiv, "idiv": rt.idiv, "imod": rt.imod, "imul": rt.imul, "int_overflow": rt.int_overflow, "to_int": rt.to_int, "float": float,
    "range": range, "row": rt.row, "matrix": rt.matrix, "concat": rt.concat, "as_matrix": rt.as_matrix, "scalar": rt.scalar,
    "end": rt.end, "span": rt.span, "index": rt.index, "index_set": rt.index_set, "mask": rt.mask,
    "get1": rt.get1, "get2": rt.get2, "set1": rt.set1, "set2": rt.set2, "empty": lambda: np.zeros((0, 0)),
    "emul": ew.emul, "ecompare": ew.ecompare, "ediv": ew.ediv, "epow": ew.epow, "sprintf": sprintf, "sprintf_cycle": sprintf_cycle, "assert": _assert,
}
PER_INTERPRETER = ("write", "disp")     # bound by each Interpreter to its own output


def helper(name: str) -> str:
    """The Python name compiled code calls helper ``name`` by."""
    if name not in SHARED and name not in PER_INTERPRETER:
        raise KeyError(f"no run-time helper {name!r}")
    return _PREFIX + name


def helper_globals(per_interpreter: dict) -> dict:
    """Every helper under its Python name, the per-interpreter ones taken from ``per_interpreter``."""
    return {helper(name): f for name, f in {**SHARED, **{k: per_interpreter[k] for k in PER_INTERPRETER}}.items()}
