"""The one place a JointLang cell is processed, for the JointLang kernel and the IPython extension.

A :class:`CellRunner` owns one session (built on a background thread), the printf throttle,
the ``%speed`` pacing and the magic host protocol (``jl_session``, ``pacing``, ``display``,
``write``, ``warn``). :meth:`CellRunner.run_cell` runs a cell's magic lines and code in order
and returns ``None`` when it succeeded or a :class:`CellError` (the rendered JointLang error)
when it failed; how a result or an error reaches the front end is the caller's business
(the kernel sends ``execute_result``/``error`` itself, the extension goes through IPython).

Signals reach only the main thread, so the session is imported and built on another one:
an interrupt while a cell waits for it cannot leave the interpreter's or matplotlib's
modules half imported.
"""

from __future__ import annotations

import base64
import gc
import io
import logging
import os
import sys
import threading
from dataclasses import dataclass
from typing import Any, Callable

from jointlang_kernel.errors import JointLangError, release
from jointlang_kernel.kernel.cells import split_cell
from jointlang_kernel.kernel.magics import run_magic
from jointlang_kernel.kernel.output import ThrottledWriter
from jointlang_kernel.pacing import Pacing

__all__ = ["CellRunner", "CellError", "result_data", "process_runner"]


@dataclass(frozen=True)
class CellError:
    """A failed cell: the error's name, its one-line value and the whole ``render()`` text."""

    ename: str
    evalue: str
    text: str


def _is_figure(obj: Any) -> bool:
    return type(obj).__module__.startswith("matplotlib") and hasattr(obj, "savefig")


def _flush() -> None:
    sys.stdout.flush()
    sys.stderr.flush()


def result_data(result: Any) -> dict | None:
    """The MIME bundle of a cell's last bare expression (text and, for a matrix, an HTML table)."""
    value = getattr(result, "value", None)
    vtype = getattr(result, "type", None)
    if value is None or vtype is None or str(vtype) == "void":
        return None
    from jointlang_kernel.lang.display import format_value, html_value

    data = {"text/plain": format_value(value, vtype)}
    html = html_value(value, vtype)
    if html:
        data["text/html"] = html
    return data


class CellRunner:
    """One session and everything a cell needs around it; the magics' host."""

    def __init__(self, log: logging.Logger | None = None) -> None:
        self.log = log or logging.getLogger("jointlang")
        self.pacing = Pacing()      # %speed, JOINTLANG_SPEED and the live view -> robot.pace
        self._session = None
        self._session_lock = threading.Lock()
        self._building: threading.Event | None = None
        self._build_error: BaseException | None = None
        self.output = ThrottledWriter(self.write, notice_sink=self.warn)

    # ------------------------------------------------------------------ session

    @property
    def jl_session(self):
        """The one session; built on a background thread, the caller waits for it."""
        while self._session is None:
            self.start_build().wait()
            if self._session is None and self._build_error is not None:
                raise self._build_error
        return self._session

    def start_build(self) -> threading.Event:
        """Start building the session unless a build is under way; the event of that build."""
        with self._session_lock:
            if self._building is None:
                self._building = threading.Event()
                threading.Thread(target=self._build, args=(self._building,), name="jointlang-session",
                                 daemon=True).start()
            return self._building

    def _build(self, done: threading.Event) -> None:
        try:
            from jointlang_kernel.lang.parser import warm_up
            from jointlang_kernel.session import Session
            from jointlang_kernel.shared_cache import seed_font_list

            seed_font_list()    # before anything imports matplotlib, which reads its font list once
            warm_up()
            self._session = Session(
                write=self.output, display=self.display, workdir=os.getcwd(),
                warn=lambda m: self.warn(m + "\n"),
            )
            self._session.robot.arm   # the arm (and numpy) now, beside ipykernel's imports, not in the first cell
            self._build_error = None
            self.pacing.apply(self._session.robot)
        except BaseException as exc:    # reported by the request that needs the session
            self._build_error = exc
            self.log.warning("building the JointLang session failed", exc_info=True)
        finally:
            with self._session_lock:
                self._building = None
            done.set()

    def session_if_built(self):
        """The session when it exists, without waiting for it."""
        return self._session

    # ------------------------------------------------------------- magic host

    def write(self, text: str) -> None:
        sys.stdout.write(text)

    def warn(self, text: str) -> None:
        sys.stderr.write(text)

    def display(self, obj: Any) -> None:
        """Show a matplotlib figure as PNG (with a text alt) or anything else through IPython."""
        _flush()
        if _is_figure(obj):
            from IPython.display import publish_display_data

            buffer = io.BytesIO()
            obj.savefig(buffer, format="png", bbox_inches="tight")
            title = ""
            if getattr(obj, "_suptitle", None) is not None:
                title = obj._suptitle.get_text()
            elif obj.axes and obj.axes[0].get_title():
                title = obj.axes[0].get_title()
            width, height = obj.get_size_inches() * obj.dpi
            alt = f"<Figure {int(width)}x{int(height)}" + (f": {title}>" if title else ">")
            publish_display_data(
                {"image/png": base64.b64encode(buffer.getvalue()).decode("ascii"), "text/plain": alt},
                metadata={},
            )
            if "matplotlib.pyplot" in sys.modules:
                sys.modules["matplotlib.pyplot"].close(obj)
            return
        from IPython.display import display

        display(obj)

    # -------------------------------------------------------------- cells

    def run_cell(self, code: str, filename: str, *, silent: bool = False,
                 show_result: Callable[[dict], None] | None = None) -> CellError | None:
        """Run the cell's magics and code in order; ``None`` when it succeeded, else its error.
        Each code run's result (its last bare expression) goes to ``show_result`` as a MIME bundle."""
        self.output.start_cell()
        try:
            for segment in split_cell(code):
                if segment.kind == "magic":
                    run_magic(self, segment.text, lineno=segment.line, col=segment.col, source=code)
                    continue
                result = self.jl_session.execute(segment.padded(), filename, cell=True)
                data = None if silent or show_result is None else result_data(result)
                if data is not None:
                    _flush()
                    show_result(data)
            return None
        except JointLangError as err:
            if err.filename == "<cell>":
                err.filename = filename
            return self._failed(err, type(err).__name__, err.message, err.render())
        except KeyboardInterrupt as exc:
            err = self._interrupted(exc.__traceback__)
            if err.filename == "<cell>":
                err.filename = filename
            return self._failed(exc, "Interrupted", err.message, err.render())
        except Exception as exc:  # a bug in the package, not the student's doing
            self.log.error("internal error while running a cell", exc_info=True)
            self._recover()
            detail = str(exc).strip().split("\n")[0][:200]
            text = (
                f"internal error: {type(exc).__name__}: {detail}\n"
                "hint: this is a bug in JointLang, not in your code; your variables and the arm are kept"
            )
            return self._failed(exc, "InternalError", detail, text)
        finally:
            self.output.finish()

    def _recover(self) -> None:
        """After an internal error, no run is left in progress: the next cell starts from a stopped arm."""
        session = self._session
        if session is not None:
            try:
                session.abandon_run()
            except Exception:
                self.log.error("stopping the run after an internal error failed", exc_info=True)

    def _interrupted(self, tb) -> JointLangError:
        """The interrupt (the user's, or a grader's cell time limit) as an error at the innermost
        JointLang line that was running, naming the function it was in."""
        session = self.session_if_built()      # interrupted while it is being built: no JointLang ran
        place, function = None, None
        while tb is not None and session is not None:
            found = session.interpreter._where(tb.tb_frame.f_code, tb.tb_lasti)
            if found is not None:
                place = found
                if tb.tb_frame.f_code.co_name.startswith("jf_"):     # a JointLang function's frame
                    function = tb.tb_frame.f_code.co_name[3:]
            tb = tb.tb_next
        where = f" while running {function}()" if function else ""
        err = JointLangError(
            f"the cell was interrupted{where} (stopped by hand, or past the time limit of a cell)",
            hint="variables assigned before the interrupt keep their values; a loop that never ends, or a "
                 "computation too big for the time, is the usual cause")
        return err.located(*place) if place is not None else err

    def _failed(self, exc: BaseException, ename: str, evalue: str, text: str) -> CellError:
        """The failed cell's error; what the failure held (a recursion's frames and matrices) is freed."""
        release(exc)
        del exc
        gc.collect(1)               # young cycles the cell made (a full collection costs 0.2 s: not on the reply's path)
        self.output.finish()        # throttled output's tail comes before the error, not after it
        _flush()
        return CellError(ename, evalue, text)


_PROCESS_RUNNER: CellRunner | None = None


def process_runner() -> CellRunner:
    """This process's one cell runner (one session per kernel process), its session build
    started by the first call: the kernel's entry point calls it before importing ipykernel,
    so the session's imports run while ipykernel's do."""
    global _PROCESS_RUNNER
    if _PROCESS_RUNNER is None:
        _PROCESS_RUNNER = CellRunner()
        _PROCESS_RUNNER.start_build()
    return _PROCESS_RUNNER
