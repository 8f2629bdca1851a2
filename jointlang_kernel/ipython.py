"""JointLang inside a Python notebook: ``%load_ext jointlang_kernel`` in any IPython kernel
(Colab, VS Code, a hub with only Python).

It registers ``%%jointlang`` (the cell's body is exactly a JointLang kernel cell, magics
included) and ``%jointlang`` (one statement or one JointLang magic). Both go through the
JointLang kernel's own :class:`~jointlang_kernel.kernel.runner.CellRunner`, so magics,
printf output, figures, the live view and errors behave as they do in the kernel. One
session per Python process is kept across cells. A failed cell fails in IPython too, but
shows the JointLang error (``LINE:COL``, caret, hint), never a Python traceback.

The Python side reads and sets the session's variables and reads the last run::

    import jointlang_kernel as jl
    jl.variables()            # {"A": array([[1., 2.]]), "n": 3, ...}
    jl.get_variable("A")
    jl.set_variable("target", np.array([[30.0, 45.0]]))
    run = jl.recording()      # t, pos, vel, acc, hand as numpy arrays (or None before any run)

``%%jointlang --out NAME`` binds the last run's recording (a :class:`Run`) to the Python
variable ``NAME`` after the cell.
"""

from __future__ import annotations

import logging
import math
import re
import shlex
from dataclasses import dataclass
from typing import Any

import numpy as np

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.kernel.runner import CellError, CellRunner, process_runner
from jointlang_kernel.kernel.tracebacks import colour_traceback

__all__ = ["load_ipython_extension", "Run", "variables", "get_variable", "set_variable", "recording",
           "session", "CELL_USAGE"]

CELL_USAGE = "%%jointlang [--out NAME]"
_IDENT = re.compile(r"^[A-Za-z_]\w*$")

def _cells() -> CellRunner:
    """This process's one cell runner (and with it its one session), started on first use. The
    details of an internal error go to the ``jointlang`` logger, not into the notebook (the cell
    shows one "internal error" line): a user's code may add a handler to see them."""
    runner = process_runner()
    if not runner.log.handlers:
        runner.log.addHandler(logging.NullHandler())
    return runner


def session():
    """The JointLang session of this Python process (waits while it is being built)."""
    return _cells().jl_session


# ---------------------------------------------------------------------------- errors


class JointLangCellFailed(Exception):
    """Raised by a magic whose cell failed; IPython shows its JointLang text, not a traceback.
    Subclassed per error name, so IPython reports the same ``ename`` as the JointLang kernel."""

    def __init__(self, failed: CellError) -> None:
        super().__init__(failed.evalue)
        self.failed = failed


_FAILED_CLASSES: dict[str, type] = {}


def _failure(failed: CellError) -> JointLangCellFailed:
    cls = _FAILED_CLASSES.get(failed.ename)
    if cls is None:
        cls = _FAILED_CLASSES[failed.ename] = type(failed.ename, (JointLangCellFailed,), {})
    return cls(failed)


def _show_jointlang_error(shell, etype, value, tb, tb_offset=None):
    """IPython's handler for a failed cell and for a JointLangError out of the Python API:
    the rendered JointLang error as the cell's error output."""
    text = value.failed.text if isinstance(value, JointLangCellFailed) else value.render()
    stb = colour_traceback(text)
    shell._showtraceback(etype, value, stb)
    return stb


def _install_error_display(shell) -> None:
    """Show JointLang errors the JointLang way, keeping any handler already installed for others."""
    ours = (JointLangCellFailed, JointLangError)
    if set(ours) <= set(shell.custom_exceptions):
        return
    earlier_types, earlier_handler = tuple(shell.custom_exceptions), shell.CustomTB

    def handler(shell, etype, value, tb, tb_offset=None):
        if isinstance(value, ours):
            return _show_jointlang_error(shell, etype, value, tb, tb_offset)
        return earlier_handler(etype, value, tb, tb_offset=tb_offset)

    shell.set_custom_exc(ours + tuple(t for t in earlier_types if t not in ours), handler)


# ---------------------------------------------------------------------------- magics


def _prompt_number(shell) -> int:
    """The number the notebook shows beside the running cell: IPython 9 counts the cell before it
    runs it, IPython 8 after."""
    import IPython

    return shell.execution_count - (1 if IPython.version_info[0] >= 9 else 0)


def _run(shell, code: str) -> None:
    """Run a JointLang cell; a result is displayed, an error fails the IPython cell."""
    from IPython.display import publish_display_data

    runner = _cells()
    failed = runner.run_cell(code, f"In[{_prompt_number(shell)}]",
                             show_result=lambda data: publish_display_data(data, metadata={}))
    if failed is not None:
        raise _failure(failed)


def _cell_options(line: str) -> str | None:
    """The ``--out`` name given on the ``%%jointlang`` line (None without one)."""
    def usage(problem: str) -> JointLangCellFailed:
        err = JointLangError(problem, hint=f"usage: {CELL_USAGE}")
        return _failure(CellError("JointLangError", err.message, err.render()))

    try:
        words = shlex.split(line)
    except ValueError:
        raise usage("%%jointlang: the arguments have an unclosed quote") from None
    if not words:
        return None
    if len(words) != 2 or words[0] != "--out":
        raise usage(f"%%jointlang takes only --out NAME, not '{line.strip()}'")
    if not words[1].isidentifier():
        raise usage(f"%%jointlang --out: '{words[1]}' is not a Python variable name")
    return words[1]


def load_ipython_extension(shell) -> None:
    """``%load_ext jointlang_kernel``: register ``%%jointlang`` and ``%jointlang``."""
    _cells()
    _install_error_display(shell)

    def jointlang_line(line: str) -> None:
        """Run one JointLang statement or one JointLang magic (%arm, %view, %plot ...)."""
        _run(shell, line.strip())     # an error's column is counted in the statement

    def jointlang_cell(line: str, cell: str) -> None:
        """Run the cell as a JointLang kernel cell; ``--out NAME`` binds the last run to NAME."""
        out = _cell_options(line)
        try:
            _run(shell, "\n" + cell)     # line 1 is the %%jointlang line: LINE is the cell's line
        finally:
            if out is not None:
                shell.user_ns[out] = recording()

    jointlang_line.__name__ = jointlang_cell.__name__ = "jointlang"
    shell.register_magic_function(jointlang_line, "line", "jointlang")
    shell.register_magic_function(jointlang_cell, "cell", "jointlang")


# ---------------------------------------------------------------------------- Python API


@dataclass(frozen=True)
class Run:
    """One run's recording as numpy arrays (copies): ``t`` (N,), ``pos``, ``vel``, ``acc`` (N, joints,
    in the joints' units: degrees or length units), ``hand`` (N, 3)."""

    arm: str
    joint_names: tuple[str, ...]
    joint_units: tuple[str, ...]
    end_reason: str | None
    t: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    hand: np.ndarray

    def __repr__(self) -> str:
        return (f"<JointLang run of '{self.arm}': {len(self.t)} samples, {self.duration:g} s, "
                f"ended: {self.end_reason}>")

    @property
    def duration(self) -> float:
        return float(self.t[-1]) if len(self.t) else 0.0


def recording() -> Run | None:
    """The last run of the session (None before the first run)."""
    rec = session().robot.recording
    if rec is None:
        return None
    return Run(rec.arm_name, tuple(rec.joint_names), tuple(rec.joint_units), rec.end_reason,
               rec.t.copy(), rec.pos.copy(), rec.vel.copy(), rec.acc.copy(), rec.hand.copy())


def _python_value(value: Any) -> Any:
    return value.copy() if isinstance(value, np.ndarray) else value


def variables() -> dict[str, Any]:
    """Every JointLang variable by name: int, float, str, or a 2-D numpy array (a copy)."""
    return {v.name: _python_value(v.value) for v in session().interpreter.variables()}


def get_variable(name: str) -> Any:
    """One JointLang variable's value (a matrix as a 2-D numpy array)."""
    found = variables()
    if name not in found:
        raise JointLangError(f"'{name}' is not a JointLang variable",
                             hint="jointlang_kernel.variables() lists them all")
    return found[name]


def _number(x: float) -> str:
    if not math.isfinite(x):
        raise JointLangError(f"{x} cannot be given to JointLang", hint="JointLang literals are finite numbers")
    return repr(float(x))


def _string(text: str) -> str:
    """A JointLang string literal (octal escapes: never more than three digits)."""
    return '"' + "".join(f"\\{ord(c):03o}" if c in '"\\' or ord(c) < 32 else c for c in text) + '"'


def _literal(value: Any) -> tuple[str, str]:
    """(JointLang type, literal) of a Python value."""
    if isinstance(value, (bool, np.bool_, int, np.integer)):
        return "int", str(int(value))
    if isinstance(value, (float, np.floating)):
        return "double", _number(float(value))
    if isinstance(value, str):
        return "string", _string(value)
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise JointLangError(f"a {type(value).__name__} cannot be a JointLang value",
                             hint="give an int, a float, a str or a 1-D/2-D array of numbers") from None
    if array.ndim == 0:
        return "double", _number(float(array))
    if array.ndim == 1:
        array = array.reshape(1, -1)
    if array.ndim != 2:
        raise JointLangError(f"a {array.ndim}-D array cannot be a JointLang matrix",
                             hint="a matrix has rows and columns: give a 1-D or 2-D array")
    if array.size == 0:
        return "matrix", f"zeros({array.shape[0]}, {array.shape[1]})"
    rows = "; ".join(", ".join(_number(x) for x in row) for row in array.tolist())
    return "matrix", f"[{rows}]"


def set_variable(name: str, value: Any) -> None:
    """Set a JointLang variable from Python: declared with the value's type if it is new,
    assigned (under JointLang's type rules) if it exists."""
    if not isinstance(name, str) or not _IDENT.match(name):
        raise JointLangError(f"'{name}' is not a JointLang variable name",
                             hint="a name is a letter or _ followed by letters, digits and _")
    jl_type, literal = _literal(value)
    known = {v.name for v in session().interpreter.variables()}
    statement = f"{name} = {literal};" if name in known else f"{jl_type} {name} = {literal};"
    session().execute(statement, "<python>")
