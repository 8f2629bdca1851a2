"""One Session: an Interpreter and the Robot it drives (views watch the robot as its observers).

``execute`` runs a program, lets a run it started continue to its end, and then
performs the Plot()/ExportM() requests: a request made during a run (or before
the program starts one) is for the run that ends next; one made after a run
ended is for that run; one with no run at all in this program is for the last
recorded run, and without any recording it becomes a warning.

Everything the session tells the student besides the program's own output and
its error goes to ``warn``, one line each, in gcc's form (``FILE:LINE:COL: warning: `` where
there is a place, else ``warning: ``): the notes on joints the acceleration limit
held back at the end of a run, polynomials too short to act, polynomials left
without StartTimer(), Plot()/ExportM() with nothing to show.  The CLI prints them
on stderr (when the program failed, the notes on its runs are ``note: `` lines of its error
instead, after the error's first line); in a graded notebook the course's nbgrader configuration drops such
stderr output, so a correct cell with a note still scores.

The queues stay trustworthy across cells: polynomials pushed by a cell that stops
with an error (or an interrupt) before its run starts are discarded, and the error
says so; polynomials left pending without StartTimer() are warned about once.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Callable

from jointlang_kernel.errors import JointLangError, JointLangRuntimeError
from jointlang_kernel.lang.interpreter import ExecResult, Interpreter, Limits
from jointlang_kernel.lang.runtime import warning_line
from jointlang_kernel.robot.arm import Arm
from jointlang_kernel.robot.builtins import robot_builtins
from jointlang_kernel.robot.events import RobotObserver
from jointlang_kernel.robot.mfile import resolve_export_path, write_m
from jointlang_kernel.robot.recording import Recording, held_back_note
from jointlang_kernel.robot.robot import Robot


def _stderr_warn(message: str) -> None:
    print(message, file=sys.stderr)


LIMIT_VARIABLES = {"JOINTLANG_MAX_ELEMENTS": "max_elements", "JOINTLANG_MAX_DEPTH": "max_depth",
                   "JOINTLANG_MEMORY_MB": "memory_mb"}


def limits_from_env(warn: Callable[[str], None] = _stderr_warn) -> Limits:
    """The language's resource limits, each overridable by an environment variable (docs/limits.md)."""
    values = {}
    for var, field in LIMIT_VARIABLES.items():
        raw = os.environ.get(var, "").strip()
        if not raw:
            continue
        try:
            value = int(raw.replace("_", ""))
        except ValueError:
            value = 0
        if value < 1:
            warn(f"warning: {var}={raw!r} is not a whole number of 1 or more; using the default "
                 f"{getattr(Limits(), field)}")
            continue
        values[field] = value
    return Limits(**values)


class _Request:
    """A Plot() or ExportM() call, performed when its run has ended."""

    def __init__(self, kind: str, path: Path | None, recording: Recording | None, site) -> None:
        self.kind, self.path, self.recording, self.site = kind, path, recording, site


class Session(RobotObserver):
    """The interpreter and the robot, run together (one per kernel or CLI run)."""

    def __init__(
        self,
        arm: str | Arm = "two_link_planar",
        *,
        write: Callable[[str], None] | None = None,
        display: Callable[[object], None] | None = None,
        workdir: str | Path | None = None,
        warn: Callable[[str], None] | None = None,
    ) -> None:
        self.robot = Robot(arm)
        self.display = display
        self.workdir = Path(workdir) if workdir is not None else Path.cwd()
        self.warn = warn or _stderr_warn
        self.run_origin = None  # (span, source, filename) of the StartTimer() call of the current run
        self._pending: list[_Request] = []
        self._ended: Recording | None = None  # the run that ended during the current execute()
        self._warned_places: set = set()      # (file, line, col, message) warned in the current execute()
        self._notes: list[str] = []           # the current execute()'s notes on its runs, shown at its end
        # the queues no failed cell may touch, the StopTimerAt() time with them, and the queues last
        # warned about; None until the arm is loaded (a shipped arm on first use): the queues were empty
        self._queued_before: tuple | None = None
        self._stop_before: float | None = None
        self._warned_unstarted: tuple | None = None
        if self.robot.loaded:
            self._forget_queues()
        self.robot.observers.append(self)
        self.interpreter = Interpreter(robot_builtins(self.robot, self), write=write, warn=self.warn,
                                       limits=limits_from_env(self.warn))

    # ---- robot observer ----------------------------------------------------------------------
    def arm_changed(self, robot: Robot) -> None:
        self._forget_queues()

    def run_ended(self, robot: Robot) -> None:
        self._ended = robot.recording
        self._forget_queues()
        for req in self._pending:
            if req.recording is None:
                req.recording = robot.recording
        if robot.recording is not None and robot.recording.end_reason in ("done", "stopped", "limit"):
            # told when execute() ends: after the error when there is one, so the error comes first
            self._notes.extend(held_back_note(robot.recording, held) for held in robot.recording.held_back())

    def _forget_queues(self) -> None:
        """The queues were emptied (a run ended, a new arm): nothing earlier is pending any more."""
        self._queued_before = self._warned_unstarted = self.robot.controller.snapshot()
        self._stop_before = self.robot.stop_time

    # ---- the ProgramHost of the interface built-ins ------------------------------------------
    def timer_started(self) -> None:
        self.run_origin = self.interpreter.call_site()

    def request_plot(self) -> None:
        self._pending.append(_Request("plot", None, self._current(), self.interpreter.call_site()))

    def request_export(self, path: str) -> None:
        self._pending.append(_Request("export", resolve_export_path(path, self.workdir), self._current(),
                                      self.interpreter.call_site()))

    def warn_at_call(self, message: str) -> None:
        """A warning located at the built-in call running now; once per place and program run
        (a loop does not repeat it)."""
        site = self.interpreter.call_site()
        place = None if site is None else (site[2], site[0].line, site[0].col, message)
        if place in self._warned_places:
            return
        self._warned_places.add(place)
        self._warn_at(site, message)

    def _warn_at(self, site, message: str) -> None:
        span, filename = (None, None) if site is None else (site[0], site[2])
        self.warn(warning_line(message, filename, span))

    def _current(self) -> Recording | None:
        """The recording a request made now is for (None: the run that ends next)."""
        return None if self.robot.running else self._ended

    # ---- running code ------------------------------------------------------------------------
    def execute(self, source: str, filename: str = "<cell>", *, cell: bool = False) -> ExecResult:
        """Run ``source``; finish its run; do its Plot/ExportM requests; keep the queues honest."""
        self._pending = []
        self._ended = None
        self._warned_places = set()
        self._notes = []
        robot = self.robot
        error: JointLangError | None = None
        result = ExecResult()
        try:
            result = self.interpreter.execute(source, filename, cell=cell)
        except KeyboardInterrupt:
            if not (robot.loaded and robot.running):
                discarded = self._discard_unstarted()
                if discarded and cell:
                    self.warn(f"warning: {self._discarded_text(discarded, 'was interrupted')}")
                self._tell_notes()
                raise
            error = robot.emergency_stop()
        except JointLangError as exc:
            error = exc
        if robot.loaded and robot.running:
            # the program is over (normally or by an error): the arm moves on to the end of its run
            try:
                robot.finish()
            except JointLangError as exc:
                if self.run_origin is not None:   # a trip after the program ended: point at StartTimer()
                    exc.located(*self.run_origin)
                if error is None:
                    error = exc
                else:
                    self._notes.append(f"after the error the arm moved on, and {exc.message}")
        try:
            self._perform()
        except JointLangError as exc:
            if error is None:
                error = exc
        if error is not None:
            discarded = self._discard_unstarted()
            if discarded and cell:
                self._notes.append(self._discarded_text(discarded, "stopped with this error"))
            error.notes, self._notes = (*error.notes, *self._notes), []
            raise error
        self._tell_notes()
        if robot.loaded:
            self._queued_before, self._stop_before = robot.controller.snapshot(), robot.stop_time
        self._warn_unstarted(cell)
        return result

    def _tell_notes(self) -> None:
        notes, self._notes = self._notes, []
        for note in notes:
            self.warn("warning: " + note)

    def _discard_unstarted(self) -> int:
        """Drop the polynomials (and a StopTimerAt() time) given since the queues were last known
        good; how many polynomials there were."""
        if not self.robot.loaded or self.robot.running:
            return 0
        controller = self.robot.controller
        self.robot.stop_time = self._stop_before
        before = 0 if self._queued_before is None else sum(len(q) for q in self._queued_before[0])
        discarded = controller.count() - before
        if discarded > 0:
            if self._queued_before is None:   # the arm was loaded during this program: its queues were empty
                controller.clear()
            else:
                controller.restore(self._queued_before)
        return max(discarded, 0)

    @staticmethod
    def _discarded_text(count: int, how: str) -> str:
        what = "the polynomial this cell pushed was" if count == 1 else f"the {count} polynomials this cell pushed were"
        return f"{what} discarded: it {how} before its run started (%queues lists what is still queued)"

    def _warn_unstarted(self, cell: bool) -> None:
        """Polynomials left without StartTimer(): warned once, when the queues have grown."""
        if not self.robot.loaded:
            return
        controller = self.robot.controller
        if self.robot.running or not controller.pending:
            return
        state = controller.snapshot()
        if state == self._warned_unstarted:
            return
        self._warned_unstarted = state
        if cell:
            remedies = "StartTimer() (in this cell or a later one) runs them, %queues clear discards them"
        else:
            remedies = "call StartTimer() after pushing them"
        self.warn("warning: polynomials were pushed but StartTimer() was never called, so the arm did not "
                  f"move: {remedies}")

    def _perform(self) -> None:
        pending, self._pending = self._pending, []
        for req in pending:
            rec = req.recording or self.robot.recording
            what = "Plot()" if req.kind == "plot" else "ExportM()"
            if rec is None:
                self._warn_at(req.site, f"{what} had nothing to show: no run was recorded (call StartTimer())")
                continue
            try:
                if req.kind == "plot":
                    from jointlang_kernel.robot.plots import run_figures  # matplotlib: only when plotting

                    for fig in run_figures(rec):
                        if self.display is not None:
                            self.display(fig)
                else:
                    write_m(rec, req.path, workdir=self.workdir)
            except JointLangError as exc:
                if req.site is not None:
                    exc.located(*req.site)
                raise

    def abandon_run(self) -> None:
        """After an internal error: a run left in progress is ended, and the queues are the last good ones."""
        self.robot.abort()
        self._discard_unstarted()

    # ---- arm and state -------------------------------------------------------------------------
    def load_arm(self, name_or_path: str | Path | Arm) -> Arm:
        return self.robot.load_arm(name_or_path if isinstance(name_or_path, Arm) else str(name_or_path))

    def queued(self) -> list[list]:
        """The polynomials waiting for the next StartTimer(), per joint (Segments, in order)."""
        return [list(q) for q in self.robot.controller.queues]

    def clear_queues(self) -> int:
        """Discard every queued polynomial (``%queues clear``); how many there were."""
        if self.robot.running:
            raise JointLangRuntimeError("the queues cannot be cleared while a run is in progress")
        count = self.robot.controller.count()
        self.robot.controller.clear()
        self.robot.stop_time = None
        self._forget_queues()
        return count

    def reset(self) -> None:
        """Forget every variable, function, queue and recording; the arm goes home."""
        self.interpreter.reset()
        self.robot.reset()
        self._pending = []
        self._ended = None
