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
and would re-implement display and history.) The cell processing -- magics, output,
figures, results, errors -- is :class:`~jointlang_kernel.kernel.runner.CellRunner`'s, shared
with the IPython extension; this module only puts its outcome into Jupyter messages. The
session (lark, numpy, the interpreter, the robot) is built on a background thread started by
the entry point before ipykernel is imported, so the two sets of imports run side by side.

Every error a student can cause reaches the front end as the ``JointLangError``'s
``render()`` text; an unexpected exception inside the package is logged and shown
as one "internal error" line, and the session (variables, arm, recording) is kept.
"""

from __future__ import annotations

import logging
import re
from typing import Any

from ipykernel.ipkernel import IPythonKernel

from jointlang_kernel import __version__
from jointlang_kernel.kernel.cells import code_only
from jointlang_kernel.kernel.magics import MAGICS
from jointlang_kernel.kernel.runner import process_runner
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

_IDENT = re.compile(r"^[A-Za-z_]\w*$")


# Seconds after the kernel starts (its session is built by then) to import the viewer's libraries.
VIEWER_IMPORT_DELAY = 1.0


def _skip_debug_records_no_handler_takes(log: logging.Logger) -> None:
    """traitlets leaves the application's logger at DEBUG and lets its handlers drop what is below
    the ``--log-level``; ipykernel logs every message it handles at debug level, so each cell made
    and dropped records (about a twentieth of a trivial cell's kernel CPU).  The logger's own level
    is raised to its most verbose handler's: nothing that was written is lost."""
    if log.handlers and not log.propagate:
        log.setLevel(max(log.level, min(handler.level for handler in log.handlers)))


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
        self.cells = process_runner()   # the session (being built already), the magics' host, the cell processing
        self.cells.log = self.log

    def start(self) -> None:
        super().start()
        _skip_debug_records_no_handler_takes(self.log)
        self.io_loop.call_later(VIEWER_IMPORT_DELAY, self._import_the_viewer)

    def _import_the_viewer(self, tries: int = 30) -> None:
        """Import the 3D view's libraries (ipywidgets, anywidget, meshcat: about 0.2 s of CPU, most of
        a first %view's) while the kernel waits for its next request, so that a %view -- which a
        whole class often runs at the same moment -- costs only its own work.  On the main thread,
        between requests (a request that comes meanwhile waits for the import, at most that long),
        once the session's build thread is done, so that no two threads import at once."""
        if self.cells.session_if_built() is None:
            if tries > 1:   # a session that never builds (its error is the first cell's) stops the asking
                self.io_loop.call_later(VIEWER_IMPORT_DELAY, self._import_the_viewer, tries - 1)
            return
        try:
            import jointlang_kernel.viewer.panel  # noqa: F401
            import jointlang_kernel.viewer.publish  # noqa: F401
        except Exception:   # %view says what is missing (e.g. meshcat) when it is asked for
            self.log.debug("importing the viewer ahead of %view failed", exc_info=True)

    # ------------------------------------------------------------------ session

    @property
    def jl_session(self):
        """The one session of this kernel (the caller waits while it is being built)."""
        return self.cells.jl_session

    @property
    def _session(self):
        return self.cells.session_if_built()

    @_session.setter
    def _session(self, session) -> None:
        self.cells._session = session

    @property
    def pacing(self) -> Pacing:
        return self.cells.pacing

    @pacing.setter
    def pacing(self, pacing: Pacing) -> None:
        self.cells.pacing = pacing

    @property
    def output(self):
        return self.cells.output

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
        """Run the cell through the shared cell runner; the reply content (status, error fields)."""
        def show_result(data: dict) -> None:
            self.send_response(self.iopub_socket, "execute_result",
                               {"execution_count": count, "data": data, "metadata": {}})

        failed = self.cells.run_cell(code, f"In[{count}]", silent=silent, show_result=show_result)
        if failed is None:
            return {"status": "ok"}
        content = {"ename": failed.ename, "evalue": failed.evalue, "traceback": colour_traceback(failed.text)}
        self.send_response(self.iopub_socket, "error", content)
        return {"status": "error", **content}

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
