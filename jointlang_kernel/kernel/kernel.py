"""The JointLang Jupyter kernel: a thin protocol layer over one :class:`Session`.

Design: the kernel subclasses ipykernel's ``IPythonKernel`` and routes
``do_execute``, ``do_complete``, ``do_inspect`` and ``do_is_complete`` to JointLang.
What it inherits is exactly what widgets and figures need and what is easiest to
get subtly wrong by hand: the ``comm.get_comm_manager()`` singleton wired into
``shell_handlers`` for ``comm_open``/``comm_msg``/``comm_close`` (the pitfalls of
metakernel #284/#365), a display publisher whose ``display_data`` is parented to
the executing request, ``IPython.display.display`` for ipywidgets and anywidget
views, the history database, and signal-based interrupts. The IPython shell never
sees a cell. (The alternative, ipykernel's bare ``Kernel`` with the comm manager
wired by hand, would save nothing at start-up -- both import ipykernel's machinery --
and would re-implement display and history.) Start-up stays close to the IPython kernel's because everything
JointLang-specific (lark, numpy, matplotlib, the interpreter, the robot) is imported
after start-up, on a background thread that builds the session shortly after the
first ``kernel_info`` has been answered (or at once when a request needs it earlier).

Every error a student can cause reaches the front end as the ``JointLangError``'s
``render()`` text; an unexpected exception inside the package is logged and shown
as one "internal error" line, and the session (variables, arm, recording) is kept.
"""

from __future__ import annotations

import base64
import io
import os
import re
import sys
import threading
from typing import Any

from ipykernel.ipkernel import IPythonKernel

from jointlang_kernel import __version__
from jointlang_kernel.errors import JointLangError
from jointlang_kernel.kernel.cells import code_only, split_cell
from jointlang_kernel.kernel.magics import MAGICS, run_magic
from jointlang_kernel.kernel.output import ThrottledWriter
from jointlang_kernel.kernel.tracebacks import colour_traceback
from jointlang_kernel.pacing import Pacing

__all__ = ["JointLangKernel", "LANGUAGE_INFO"]

LANGUAGE_INFO = {
    "name": "jointlang",
    "version": __version__,
    "mimetype": "text/x-jointlang",
    "file_extension": ".jc",
    "codemirror_mode": "text/x-csrc",
    "pygments_lexer": "jointlang",
    "nbconvert_exporter": "script",
}

WARM_UP_DELAY = 0.1     # seconds after the first kernel_info reply
_IDENT = re.compile(r"^[A-Za-z_]\w*$")


def _is_figure(obj: Any) -> bool:
    return type(obj).__module__.startswith("matplotlib") and hasattr(obj, "savefig")


class JointLangKernel(IPythonKernel):
    """Runs notebook cells as JointLang against one persistent session."""

    implementation = "jointlang"
    implementation_version = __version__
    language_info = LANGUAGE_INFO

    @property
    def banner(self) -> str:  # type: ignore[override]
        return f"JointLang {__version__}: joint-level robot programming (%lsmagic lists the magics)"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.help_links = []        # the help is in the kernel: %help, %lsmagic, Shift-Tab
        self.pacing = Pacing()      # %speed, JOINTLANG_SPEED and the live view -> robot.pace
        self._session = None
        self._session_lock = threading.Lock()
        self._building: threading.Event | None = None
        self._build_error: BaseException | None = None
        self._warm_up_started = False
        self.output = ThrottledWriter(self.write, notice_sink=self.warn)

    # ------------------------------------------------------------------ session

    @property
    def jl_session(self):
        """The one session of this kernel. It is built on a background thread (signals reach
        only the main thread, so an interrupt while the first cell waits cannot leave the
        interpreter's or matplotlib's modules half imported); the caller waits for it."""
        while self._session is None:
            self._start_build().wait()
            if self._session is None and self._build_error is not None:
                raise self._build_error
        return self._session

    def _start_build(self) -> threading.Event:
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

            warm_up()
            self._session = Session(
                write=self.output, display=self.display, workdir=os.getcwd(),
                warn=lambda m: self.warn(m + "\n"),
            )
            self._build_error = None
            self.pacing.apply(self._session.robot)
        except BaseException as exc:    # reported by the request that needs the session
            self._build_error = exc
            self.log.warning("building the JointLang session failed", exc_info=True)
        finally:
            with self._session_lock:
                self._building = None
            done.set()

    async def kernel_info_request(self, stream, ident, parent):
        await super().kernel_info_request(stream, ident, parent)
        if not self._warm_up_started:
            # shortly after the first reply, so the front end's start-up traffic is not slowed
            self._warm_up_started = True
            timer = threading.Timer(WARM_UP_DELAY, self._start_build)
            timer.daemon = True
            timer.start()

    # ------------------------------------------------------------- magic host

    def write(self, text: str) -> None:
        sys.stdout.write(text)

    def warn(self, text: str) -> None:
        sys.stderr.write(text)

    def display(self, obj: Any) -> None:
        """Show a matplotlib figure as PNG (with a text alt) or anything else through IPython."""
        sys.stdout.flush()
        sys.stderr.flush()
        if _is_figure(obj):
            buffer = io.BytesIO()
            obj.savefig(buffer, format="png", bbox_inches="tight")
            title = ""
            if getattr(obj, "_suptitle", None) is not None:
                title = obj._suptitle.get_text()
            elif obj.axes and obj.axes[0].get_title():
                title = obj.axes[0].get_title()
            width, height = obj.get_size_inches() * obj.dpi
            alt = f"<Figure {int(width)}x{int(height)}" + (f": {title}>" if title else ">")
            self.shell.display_pub.publish(
                {"image/png": base64.b64encode(buffer.getvalue()).decode("ascii"), "text/plain": alt},
                metadata={},
            )
            if "matplotlib.pyplot" in sys.modules:
                sys.modules["matplotlib.pyplot"].close(obj)
            return
        from IPython.display import display

        display(obj)

    # -------------------------------------------------------------- protocol

    @property
    def kernel_info(self) -> dict:
        info = dict(super().kernel_info)
        info["supported_features"] = [f for f in info.get("supported_features", []) if f != "debugger"]
        return info

    async def do_execute(
        self,
        code,
        silent,
        store_history=True,
        user_expressions=None,
        allow_stdin=False,
        *,
        cell_meta=None,
        cell_id=None,
    ):
        shell = self.shell
        count = shell.execution_count
        if store_history:
            shell.history_manager.store_inputs(count, code, code)
        reply = self.run_cell(code, count=count, silent=silent)
        if store_history:
            shell.execution_count += 1
        reply["execution_count"] = count
        reply["payload"] = []
        if reply["status"] == "ok":
            reply["user_expressions"] = self._user_expressions(user_expressions or {})
        else:
            reply["user_expressions"] = {}
        return reply

    def run_cell(self, code: str, *, count: int, silent: bool = False) -> dict:
        """Run the cell's magics and code in order; the reply content (status, error fields)."""
        filename = f"In[{count}]"
        self.output.start_cell()
        try:
            for segment in split_cell(code):
                if segment.kind == "magic":
                    run_magic(self, segment.text, lineno=segment.line, col=segment.col, source=code)
                    continue
                session = self.jl_session
                result = session.execute(segment.padded(), filename, cell=True)
                if not silent:
                    self._publish_result(result, count)
            return {"status": "ok"}
        except JointLangError as err:
            if err.filename == "<cell>":
                err.filename = filename
            return self._error(type(err).__name__, err.message, err.render())
        except KeyboardInterrupt:
            err = JointLangError(
                "the cell was interrupted",
                hint="variables assigned before the interrupt keep their values",
            )
            return self._error("Interrupted", err.message, err.render())
        except Exception as exc:  # a bug in the package, not the student's doing
            self.log.error("internal error while running a cell", exc_info=True)
            detail = str(exc).strip().split("\n")[0][:200]
            text = (
                f"internal error: {type(exc).__name__}: {detail}\n"
                "hint: this is a bug in JointLang, not in your code; your variables and the arm are kept"
            )
            return self._error("InternalError", detail, text)
        finally:
            self.output.finish()

    def _error(self, ename: str, evalue: str, text: str) -> dict:
        self.output.finish()        # throttled output's tail comes before the error, not after it
        content = {"ename": ename, "evalue": evalue, "traceback": colour_traceback(text)}
        sys.stdout.flush()
        sys.stderr.flush()
        self.send_response(self.iopub_socket, "error", content)
        return {"status": "error", **content}

    def _publish_result(self, result: Any, count: int) -> None:
        value = getattr(result, "value", None)
        vtype = getattr(result, "type", None)
        if value is None or vtype is None or str(vtype) == "void":
            return
        from jointlang_kernel.lang.display import format_value, html_value

        data = {"text/plain": format_value(value, vtype)}
        html = html_value(value, vtype)
        if html:
            data["text/html"] = html
        sys.stdout.flush()
        sys.stderr.flush()
        self.send_response(
            self.iopub_socket,
            "execute_result",
            {"execution_count": count, "data": data, "metadata": {}},
        )

    def _user_expressions(self, expressions: dict) -> dict:
        """Variables by name (no code is run for a user expression)."""
        results = {}
        for key, expr in expressions.items():
            name = str(expr).strip()
            found = None
            if _IDENT.match(name) and self._session is not None:
                found = next((v for v in self._session.interpreter.variables() if v.name == name), None)
            if found is None:
                results[key] = {
                    "status": "error",
                    "ename": "NameError",
                    "evalue": f"'{name}' is not a variable",
                    "traceback": [],
                }
                continue
            from jointlang_kernel.lang.display import format_value

            results[key] = {
                "status": "ok",
                "data": {"text/plain": format_value(found.value, found.type)},
                "metadata": {},
            }
        return results

    async def do_history(self, hist_access_type, output, raw, session=0, start=0, stop=None, n=None,
                         pattern=None, unique=False):
        """IPython's history database, with the current session under its real number (not 0),
        so an entry from ``tail`` can be fetched again with ``range``."""
        reply = super().do_history(hist_access_type, output, raw, session=session, start=start, stop=stop,
                                   n=n, pattern=pattern, unique=unique)
        current = self.shell.history_manager.session_number
        reply["history"] = [(current if entry[0] == 0 else entry[0], *entry[1:]) for entry in reply["history"]]
        return reply

    def _session_or_none(self):
        """The session for completion and inspection; without it they still offer the
        keywords, magics and standard built-ins (and always answer, even when interrupted)."""
        try:
            return self.jl_session
        except (Exception, KeyboardInterrupt):
            self.log.warning("no JointLang session for completion or inspection", exc_info=True)
            return None

    async def do_complete(self, code, cursor_pos):
        from jointlang_kernel.kernel.completion import complete_reply

        cursor_pos = len(code) if cursor_pos is None else cursor_pos
        try:
            return complete_reply(code, cursor_pos, self._session_or_none())
        except Exception:
            self.log.error("completion failed", exc_info=True)
            return {"status": "ok", "matches": [], "cursor_start": cursor_pos, "cursor_end": cursor_pos, "metadata": {}}

    async def do_inspect(self, code, cursor_pos, detail_level=0, omit_sections=()):
        from jointlang_kernel.kernel.inspection import inspect_reply

        cursor_pos = len(code) if cursor_pos is None else cursor_pos
        try:
            return inspect_reply(code, cursor_pos, self._session_or_none(), MAGICS)
        except Exception:
            self.log.error("inspection failed", exc_info=True)
            return {"status": "ok", "found": False, "data": {}, "metadata": {}}

    async def do_is_complete(self, code):
        try:
            return is_complete(code)
        except Exception:
            self.log.error("is_complete failed", exc_info=True)
            return {"status": "unknown"}


def is_complete(code: str) -> dict:
    """``is_complete_reply`` content for the cell without its magic lines: incomplete while a
    brace, bracket, parenthesis, string or comment is open, invalid if no input can fix it."""
    from jointlang_kernel.lang.parser import completeness

    body = code_only(code)
    if not body.strip():
        return {"status": "complete"}
    status, indent = completeness(body)
    if status == "incomplete":
        return {"status": "incomplete", "indent": indent}
    return {"status": status}
