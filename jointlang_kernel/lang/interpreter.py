"""The JointLang interpreter: parse, check, compile and run sources against a persistent
environment (one per notebook kernel or CLI run)."""

from __future__ import annotations

import contextvars
import gc
import itertools
import sys
from dataclasses import dataclass
from typing import Callable, Mapping

from jointlang_kernel.deferred import numpy as np, imported, when_imported

from jointlang_kernel.errors import JointLangCompileError, JointLangError, JointLangRuntimeError, Span, release
from jointlang_kernel.lang.runtime import JointLangWarning
from jointlang_kernel.lang import runtime as rt
from jointlang_kernel.lang.builtins import MATRIX_FORM, SPECIAL_FORMS, STANDARD_BUILTINS, Builtin, Param
from jointlang_kernel.lang import nodes as N
from jointlang_kernel.lang.checker import Checker, Environment, Unit
from jointlang_kernel.lang.compiler import compile_unit
from jointlang_kernel.lang.display import format_value
from jointlang_kernel.lang.helpers import TOP, helper_globals
from jointlang_kernel.lang.limits import CURRENT, Limits
from jointlang_kernel.lang.parser import parse
from jointlang_kernel.lang.types import Type

__all__ = ["ExecResult", "FunctionInfo", "Interpreter", "Limits", "Variable"]


@dataclass(frozen=True)
class ExecResult:
    """value/type of a cell's last bare expression (None when there is none)."""

    value: object = None
    type: Type | None = None


@dataclass(frozen=True)
class Variable:
    """A global variable as the kernel and the Python API show it."""

    name: str
    type: Type
    value: object


@dataclass(frozen=True)
class FunctionInfo:
    """A user function as completion and Shift-Tab show it."""

    name: str
    params: tuple[Param, ...]
    returns: Type
    signature: str


_ZERO = {Type.INT: lambda: 0, Type.DOUBLE: lambda: 0.0, Type.STRING: lambda: "",
         Type.MATRIX: lambda: np.zeros((0, 0))}
_CODE_PREFIX = "<jointlang-unit-"
_counter = itertools.count(1)


class _QuietNumpy:
    """numpy's floating-point errors ignored while a program runs: an overflow gives Inf/NaN, as in C,
    and no Python warning.  numpy may not be imported yet (a scalar program never needs it); then the
    ignoring starts when the program's own thread imports it."""

    def __enter__(self) -> None:
        self.errstate = None
        self.token = _WAITING.set(self)
        if imported(np) or "numpy" in sys.modules:
            self.numpy_arrived()

    def numpy_arrived(self) -> None:
        self.errstate = np.errstate(all="ignore")
        self.errstate.__enter__()

    def __exit__(self, *exc) -> None:
        if self.errstate is not None:
            self.errstate.__exit__(None, None, None)
        _WAITING.reset(self.token)


_WAITING: contextvars.ContextVar[_QuietNumpy | None] = contextvars.ContextVar("jointlang_quiet_numpy", default=None)


def _numpy_imported() -> None:
    waiting = _WAITING.get()
    if waiting is not None and waiting.errstate is None:
        waiting.numpy_arrived()


when_imported(np, _numpy_imported)


def _position(code, lasti: int) -> Span | None:
    """The JointLang span the compiler attached to the instruction at byte offset lasti."""
    for k, pos in enumerate(code.co_positions()):
        if k == lasti // 2:
            line, end_line, col, end_col = pos
            if line is None or col is None:
                return None
            return Span(line, col + 1, end_line or line, (end_col if end_col is not None else col + 1) + 1)
    return None


class Interpreter:
    """Runs JointLang sources; globals and functions persist between execute() calls."""

    def __init__(self, builtins: Mapping[str, Builtin] = {}, *, write: Callable[[str], None] | None = None,
                 warn: Callable[[str], None] | None = None, limits: Limits = Limits()) -> None:
        self.builtins: dict[str, Builtin] = {**STANDARD_BUILTINS, **builtins}
        self._write = write
        self._warn = warn
        self.limits = limits
        self.reset()

    # ---- state -----------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget every variable and function."""
        self._env = Environment()
        self._units: dict[str, tuple[str, str]] = {}
        g: dict[str, object] = {"__builtins__": {}}
        g.update(helper_globals({"write": self._emit, "disp": self._disp}))
        g.update({"jb_" + name: b.func for name, b in self.builtins.items() if name not in SPECIAL_FORMS})
        g.update({MATRIX_FORM + name: b.on_matrix for name, b in self.builtins.items() if b.on_matrix is not None})
        self._globals = g

    def _emit(self, text: str) -> None:
        (self._write or sys.stdout.write)(text)

    def _runtime_warning(self, message: str) -> None:
        """A run-time warning (rt.warn) shown with the LINE:COL and caret of the JointLang call
        running now; the program goes on.  Each place warns once per execute(), so a loop does
        not bury the output under copies."""
        note = JointLangWarning(message)
        found = self.call_site()
        if found:
            place = (found[0], found[2])
            if place in self._warned:
                return
            self._warned.add(place)
            note.located(*found)
        self._show_warning(note)

    def _show_warning(self, note: JointLangWarning) -> None:
        """Run-time and compile-time warnings take one channel: the warn callback, else stderr."""
        text = note.render()
        if self._warn is not None:
            self._warn(text)
        else:
            print(text, file=sys.stderr)

    def _disp(self, value, type_name: str) -> None:
        self._emit(format_value(value, Type(type_name)) + "\n")

    def variables(self) -> list[Variable]:
        out = []
        for name, g in sorted(self._env.globals.items()):
            value = self._globals.get(g.py)
            if isinstance(value, np.ndarray):
                value = value.copy()
            out.append(Variable(name, g.type, value))
        return out

    def functions(self) -> list[FunctionInfo]:
        out = []
        for name, sig in sorted(self._env.functions.items()):
            params = tuple(Param(n, t) for t, n in sig.params)
            out.append(FunctionInfo(name, params, sig.returns, sig.signature))
        return out

    # ---- compile and run -------------------------------------------------------------------
    def _compile(self, source: str, filename: str, cell: bool):
        # the front end allocates many short-lived objects (tokens, nodes, Python ast; about 100k for
        # a 2,000-line program) that reference counting frees: the cyclic collector would only walk
        # them again and again while they are being built
        collecting = gc.isenabled()
        gc.disable()
        try:
            return self._compile_source(source, filename, cell)
        finally:
            if collecting:
                gc.enable()

    def _compile_source(self, source: str, filename: str, cell: bool):
        try:
            program = parse(source, filename, cell=cell)
            env = self._env.copy()
            checker = Checker(env, self.builtins, source, filename, cell=cell)
            unit = checker.check(program)
            redone = self._check_callers_again(unit, env) if unit.redefined else []
            code_name = f"{_CODE_PREFIX}{next(_counter)}>"
            code = compile_unit(unit, env.functions, self.builtins, code_name)
        except JointLangError:
            raise
        except RecursionError:
            raise JointLangCompileError("the program is nested too deeply to compile",
                                        hint="split deeply nested expressions or blocks into smaller parts",
                                        source=source, filename=filename) from None
        except Exception:
            raise JointLangCompileError("the compiler failed on this program",
                                        hint="this is a problem in JointLang itself; please report the program",
                                        source=source, filename=filename) from None
        return program, env, unit, code, code_name, checker.warnings, redone

    def _check_callers_again(self, unit: Unit, env: Environment) -> list:
        """Functions of earlier sources that use a name this one redefined, checked again: each
        becomes (code, code_name, source, filename) to install, or, when it no longer fits,
        (None, error, sig) so that calling it says why."""
        here = {f.name for f in unit.functions}
        out = []
        for name, sig in sorted(env.functions.items()):
            changed = sorted(sig.uses & unit.redefined.keys())
            if name in here or not changed or not sig.source:
                continue
            f = next(it for it in parse(sig.source, sig.filename, cell=True).items
                     if isinstance(it, N.FuncDef) and it.name == name)
            try:
                Checker(env, self.builtins, sig.source, sig.filename, cell=True).check_again(f)
            except JointLangCompileError as problem:
                env.functions[name] = sig
                now = "; ".join(unit.redefined[n] for n in changed)
                stale = JointLangRuntimeError(
                    f"'{name}' (defined in {sig.filename}) no longer fits what it uses: {now}",
                    hint=f"at {problem.headline().split(': error: ')[0]}: {problem.message}; "
                         f"change '{name}' to fit, and run its cell again")
                out.append((None, stale, sig))
                continue
            code_name = f"{_CODE_PREFIX}{next(_counter)}>"
            again = Unit(N.Program(f.span, [f]), [f], [], [], set(), False, None)
            out.append((compile_unit(again, env.functions, self.builtins, code_name), code_name, sig))
        return out

    def _install_checked_again(self, redone: list) -> None:
        g = self._globals
        for code, found, sig in redone:
            if code is None:
                g[sig.py] = _failing(found)
                note = JointLangWarning(found.message, hint=found.hint)
                self._show_warning(note)
            else:
                self._units[found] = (sig.source, sig.filename)
                exec(code, g)

    def check(self, source: str, filename: str = "<cell>") -> None:
        """Parse, check and compile without running or changing the environment; the
        compile-time warnings are shown, as a run would show them."""
        for note in self._compile(source, filename, False)[5]:
            self._show_warning(note)

    def execute(self, source: str, filename: str = "<cell>", *, cell: bool = False) -> ExecResult:
        program, env, unit, code, code_name, warnings, redone = self._compile(source, filename, cell)
        for note in warnings:
            self._show_warning(note)
        self._env = env
        self._install_checked_again(redone)
        self._units[code_name] = (source, filename)
        self._warned: set[tuple[Span, str]] = set()
        g = self._globals
        for var in unit.new_globals:
            g[var.py] = _ZERO[var.type]()
        token = CURRENT.set(self.limits)
        warn_token = rt.WARN.set(self._runtime_warning)
        old_limit = sys.getrecursionlimit()
        depth = _stack_depth()
        sys.setrecursionlimit(max(old_limit, depth + self.limits.max_depth + 60))
        quiet = _QuietNumpy()
        quiet.__enter__()
        try:
            exec(code, g)
            value = g[TOP]()
            if unit.has_main:
                g["jf_main"]()
        except JointLangError as exc:
            self._locate(exc, exc.__traceback__)
            release(exc)        # the program's frames (and their matrices) go now, not at some later gc
            raise exc from None
        except RecursionError as exc:
            err = JointLangRuntimeError(
                f"too many nested function calls (the limit is {self.limits.max_depth})",
                hint="check that every recursive call moves toward a base case that returns without recursing")
            self._locate(err, exc.__traceback__)
            release(exc)
            raise err from None
        except Exception as exc:  # a Python-level failure must still reach the student as a JointLang error
            err = _translate(exc)
            self._locate(err, exc.__traceback__)
            release(exc)
            raise err from None
        finally:
            quiet.__exit__(None, None, None)
            sys.setrecursionlimit(old_limit)
            CURRENT.reset(token)
            rt.WARN.reset(warn_token)
        if program.final is None:
            return ExecResult()
        t = program.final.ty
        if t is Type.VOID:
            return ExecResult()
        if t is Type.MATRIX and isinstance(value, np.ndarray):
            value = value.copy()
        elif t is Type.INT and isinstance(value, bool):
            value = int(value)
        return ExecResult(value, t)

    def call_site(self) -> tuple[Span, str, str] | None:
        """(span, source, filename) of the JointLang call running now, for a built-in that
        wants to remember where it was called (StartTimer: a run's later errors point there)."""
        frame = sys._getframe(1)
        while frame is not None:
            found = self._where(frame.f_code, frame.f_lasti)
            if found:
                return found
            frame = frame.f_back
        return None

    def _locate(self, err: JointLangError, tb) -> None:
        """Attach the position of the innermost JointLang construct on the traceback, and a note per
        function call that led there: ``in move_to(30, 0), called from In[8]:14:1``."""
        frames = []
        while tb is not None:
            where = self._where(tb.tb_frame.f_code, tb.tb_lasti)
            if where is not None:
                frames.append((tb.tb_frame, where))
            tb = tb.tb_next
        if not frames:
            return
        err.located(*frames[-1][1])
        if err.notes:
            return
        chain = []
        for (frame, _), (_, (span, _, filename)) in zip(frames[1:][::-1], frames[:-1][::-1]):
            code = frame.f_code
            if not code.co_name.startswith("jf_"):
                continue
            args = ", ".join(_shown(frame.f_locals.get(n)) for n in code.co_varnames[:code.co_argcount])
            chain.append(f"in {code.co_name[3:]}({args}), called from {filename}:{span.line}:{span.col}")
        if len(chain) > 6:
            chain = [*chain[:4], f"... {len(chain) - 5} more calls ...", chain[-1]]
        err.notes = tuple(chain)

    def _where(self, code, lasti: int) -> tuple[Span, str, str] | None:
        """(span, source, filename) of an instruction, if it belongs to compiled JointLang."""
        unit = self._units.get(code.co_filename)
        span = _position(code, lasti) if unit is not None else None
        return (span, *unit) if span is not None else None


def _shown(v) -> str:
    """An argument as a call chain note shows it."""
    if isinstance(v, np.ndarray):
        return f"a {v.shape[0]}x{v.shape[1]} matrix"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, str):
        return '"' + v.encode("unicode_escape").decode("ascii").replace('"', '\\"') + '"'
    return str(v)


def _failing(error: JointLangRuntimeError):
    """What a function that no longer fits is replaced by: calling it raises why."""
    def call(*args):
        raise JointLangRuntimeError(error.message, hint=error.hint)
    return call


def _stack_depth() -> int:
    f = sys._getframe()
    n = 0
    while f is not None:
        n += 1
        f = f.f_back
    return n


def _translate(exc: BaseException) -> JointLangRuntimeError:
    """A Python exception from compiled code -> the student-facing error (no Python names)."""
    if isinstance(exc, ZeroDivisionError):
        return JointLangRuntimeError("division by zero")
    if isinstance(exc, OverflowError):
        return JointLangRuntimeError("a number became too large for a double")
    if isinstance(exc, MemoryError):
        return JointLangRuntimeError("the program ran out of memory",
                                     hint="a matrix is probably far larger than intended")
    return JointLangRuntimeError("the operation failed on these values",
                                 hint="this is a problem in JointLang itself; please report the program that caused it")
