"""One Session: an Interpreter, the Robot it drives, and the views watching it.

``execute`` runs a program, lets a run it started continue to its end, and then
performs the Plot()/ExportM() requests: a request made during a run (or before
the program starts one) is for the run that ends next; one made after a run
ended is for that run; one with no run at all in this program is for the last
recorded run, and without any recording it becomes a warning.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Callable

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.lang.interpreter import ExecResult, Interpreter, Limits
from jointlang_kernel.robot.arm import Arm
from jointlang_kernel.robot.builtins import robot_builtins
from jointlang_kernel.robot.mfile import resolve_export_path, write_m
from jointlang_kernel.robot.recording import Recording
from jointlang_kernel.robot.robot import Robot


def _stderr_warn(message: str) -> None:
    print(message, file=sys.stderr)


LIMIT_VARIABLES = {"JOINTLANG_MAX_ELEMENTS": "max_elements", "JOINTLANG_MAX_DEPTH": "max_depth"}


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
    def __init__(self, kind: str, path: Path | None, recording: Recording | None) -> None:
        self.kind, self.path, self.recording = kind, path, recording


class Session:
    """The interpreter, the robot and the views, run together (one per kernel or CLI run)."""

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
        self.views: list[object] = []
        self.run_origin = None  # (span, source, filename) of the StartTimer() call of the current run
        self._pending: list[_Request] = []
        self._ended: Recording | None = None  # the run that ended during the current execute()
        self.robot.observers.append(self)
        self.interpreter = Interpreter(robot_builtins(self.robot, self), write=write, warn=self.warn,
                                       limits=limits_from_env(self.warn))

    # ---- robot observer ----------------------------------------------------------------------
    def run_ended(self, robot: Robot) -> None:
        self._ended = robot.recording
        for req in self._pending:
            if req.recording is None:
                req.recording = robot.recording

    # ---- the Plot / ExportM built-ins ---------------------------------------------------------
    def request_plot(self) -> None:
        self._pending.append(_Request("plot", None, self._current()))

    def request_export(self, path: str) -> None:
        self._pending.append(_Request("export", resolve_export_path(path, self.workdir), self._current()))

    def _current(self) -> Recording | None:
        """The recording a request made now is for (None: the run that ends next)."""
        return None if self.robot.running else self._ended

    # ---- running code ------------------------------------------------------------------------
    def execute(self, source: str, filename: str = "<cell>", *, cell: bool = False) -> ExecResult:
        """Run ``source``; finish its run; do its Plot/ExportM requests; warn about unused polynomials."""
        self._pending = []
        self._ended = None
        robot = self.robot
        error: JointLangError | None = None
        result = ExecResult()
        try:
            result = self.interpreter.execute(source, filename, cell=cell)
        except KeyboardInterrupt:
            if not robot.running:
                raise
            error = robot.emergency_stop()
        except JointLangError as exc:
            error = exc
        if robot.running:
            # the program is over (normally or by an error): the arm moves on to the end of its run
            try:
                robot.finish()
            except JointLangError as exc:
                if self.run_origin is not None:   # a trip after the program ended: point at StartTimer()
                    exc.located(*self.run_origin)
                if error is None:
                    error = exc
                else:
                    self.warn(exc.render())
        try:
            self._perform()
        except JointLangError as exc:
            if error is None:
                error = exc
        if not robot.running and robot.controller.pending:
            self.warn("warning: polynomials were pushed but StartTimer() was never called, so the arm did "
                      "not move; they will run at the next StartTimer()")
        if error is not None:
            raise error
        return result

    def _perform(self) -> None:
        pending, self._pending = self._pending, []
        for req in pending:
            rec = req.recording or self.robot.recording
            if rec is None:
                what = "Plot()" if req.kind == "plot" else "ExportM()"
                self.warn(f"warning: {what} had nothing to show: no run was recorded (call StartTimer())")
                continue
            if req.kind == "plot":
                from jointlang_kernel.robot.plots import run_figures  # matplotlib: only when plotting

                for fig in run_figures(rec):
                    if self.display is not None:
                        self.display(fig)
            else:
                write_m(rec, req.path)

    # ---- arm and state -------------------------------------------------------------------------
    def load_arm(self, name_or_path: str | Path | Arm) -> Arm:
        return self.robot.load_arm(name_or_path if isinstance(name_or_path, Arm) else str(name_or_path))

    def add_view(self, view: object) -> None:
        """Attach a view (a robot observer) to this session's robot."""
        self.views.append(view)
        self.robot.observers.append(view)

    def reset(self) -> None:
        """Forget every variable, function, queue and recording; the arm goes home."""
        self.interpreter.reset()
        self.robot.reset()
        self._pending = []
        self._ended = None
