"""The kernel's line magics (``%arm``, ``%view``, ``%pose`` ...), as octave_kernel and
metakernel users expect them: one ``%name args`` per line, anywhere a statement
could start.

Each magic is a :class:`Magic` with a usage line and a one-sentence doc (what
``%lsmagic`` and ``%help`` show) and a handler ``handler(host, args)``. The host is
the kernel (or a test double) and provides what a magic needs: the session,
``display(obj)``, ``write(text)`` for stdout, ``warn(text)`` for stderr, and the
``%speed`` setting. Every mistake a student can make is a :class:`JointLangError`
with a hint; :func:`run_magic` adds the cell location.
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from typing import Any, Callable, Protocol

from jointlang_kernel.errors import JointLangError, Span
from jointlang_kernel.pacing import ENV_VAR, FULL_SPEED, MAX_SPEED, MIN_SPEED, SPEED_USAGE, Pacing, parse_speed

__all__ = ["Magic", "MagicHost", "MAGICS", "run_magic", "lsmagic_text", "help_text", "queues_text"]


class MagicHost(Protocol):
    """What a magic handler may use."""

    jl_session: Any                 # the JointLang Session (the kernel's `session` is the messaging one)
    pacing: Pacing                  # %speed, JOINTLANG_SPEED and the live view -> robot.pace

    def display(self, obj: Any) -> None: ...
    def write(self, text: str) -> None: ...
    def warn(self, text: str) -> None: ...


@dataclass(frozen=True)
class Magic:
    name: str
    usage: str
    doc: str
    handler: Callable[[MagicHost, str], None]
    choices: tuple[str, ...] = ()   # the words its first argument may be (completion offers them)


MAGICS: dict[str, Magic] = {}


def magic(usage: str, doc: str, choices: tuple[str, ...] = ()) -> Callable:
    def register(func: Callable[[MagicHost, str], None]) -> Callable[[MagicHost, str], None]:
        name = usage.split()[0].lstrip("%")
        MAGICS[name] = Magic(name, usage, doc, func, choices)
        return func

    return register


def _usage_error(name: str, problem: str) -> JointLangError:
    return JointLangError(f"{problem}", hint=f"usage: {MAGICS[name].usage}")


def _words(name: str, args: str) -> list[str]:
    try:
        return shlex.split(args)
    except ValueError:
        raise _usage_error(name, f"%{name}: the arguments have an unclosed quote") from None


def _numbers(name: str, words: list[str]) -> list[float]:
    values = []
    for word in words:
        try:
            values.append(float(word))
        except ValueError:
            raise _usage_error(name, f"%{name}: '{word}' is not a number") from None
    return values


# ---------------------------------------------------------------------------- magics


@magic("%arm NAME|PATH", "Load an arm model (a shipped name or a .toml file) and put the arm at home.")
def _arm(host: MagicHost, args: str) -> None:
    from jointlang_kernel.robot.models import available_arms, shadowed_file

    words = _words("arm", args)
    if not words:
        arm = host.jl_session.robot.arm
        host.write(f"arm: {arm.name} ({len(arm.joints)} joints); shipped arms: {', '.join(available_arms())}\n")
        return
    if len(words) > 1:
        raise _usage_error("arm", "%arm takes one arm name or file path")
    arm = host.jl_session.load_arm(words[0])
    kinds = ", ".join(j.type for j in arm.joints)
    host.write(f"arm '{arm.name}' loaded: {len(arm.joints)} joints ({kinds}), at home\n")
    local = shadowed_file(words[0], host.jl_session.workdir)
    if local is not None:
        host.write(f"note: '{words[0]}' is the shipped arm, not the file '{local}' in this folder; "
                   f"to load that file write %arm ./{local}\n")


@magic("%view", "Show the 3D view of the arm with joint sliders; runs are then paced at the %speed factor.")
def _view(host: MagicHost, args: str) -> None:
    if args.strip():
        raise _usage_error("view", "%view takes no arguments")
    from jointlang_kernel import viewer

    session = host.jl_session
    box = viewer.view_panel(session, pacing=host.pacing)
    host.display(box)
    host.pacing.view_shown(session.robot)
    box.panel.wait_until_shown()


@magic("%dh", "Show the DH parameter editor for the current arm.")
def _dh(host: MagicHost, args: str) -> None:
    if args.strip():
        raise _usage_error("dh", "%dh takes no arguments")
    from jointlang_kernel import viewer

    host.display(viewer.dh_editor(host.jl_session))


@magic("%pose q1 q2 ...", "Set every joint (degrees, or length units for prismatic joints) outside a run.")
def _pose(host: MagicHost, args: str) -> None:
    values = _numbers("pose", _words("pose", args))
    robot = host.jl_session.robot
    n = len(robot.arm.joints)
    if len(values) != n:
        raise _usage_error("pose", f"%pose needs {n} joint value{'s' if n != 1 else ''} for '{robot.arm.name}', got {len(values)}")
    robot.set_pose(values)
    host.write("pose: " + "  ".join(f"{j.name}={v:g}" for j, v in zip(robot.arm.joints, values)) + "\n")


@magic("%trace on|off|keep",
       "Draw (on) or stop drawing (off) the path of the hand in the view and the recording; each run draws a "
       "fresh trace, keep also keeps the dots of earlier runs.", choices=("on", "off", "keep"))
def _trace(host: MagicHost, args: str) -> None:
    words = _words("trace", args)
    choice = words[0].lower() if len(words) == 1 else ""
    if choice not in MAGICS["trace"].choices:
        raise _usage_error("trace", "%trace takes 'on', 'off' or 'keep'")
    robot = host.jl_session.robot
    robot.keep_traces = choice == "keep"
    robot.set_trace(choice != "off")  # the views and panels hear of both settings


@magic(SPEED_USAGE, f"Pace runs shown in a live view at FACTOR times real time ({MIN_SPEED:g} to "
                   f"{MAX_SPEED:g}), or as fast as possible ({FULL_SPEED}).", choices=(FULL_SPEED,))
def _speed(host: MagicHost, args: str) -> None:
    words = _words("speed", args)
    pacing = host.pacing
    if not words:
        host.write(f"speed: {pacing.label}\n")
        return
    if len(words) != 1:
        raise _usage_error("speed", "%speed takes one value")
    pacing.set_factor(parse_speed(words[0]), host.jl_session.robot)
    if pacing.forced_max and pacing.factor is not None:
        host.warn(f"warning: {ENV_VAR}=max is set, so runs are not paced\n")


def _last_recording(host: MagicHost, what: str):
    recording = host.jl_session.robot.recording
    if recording is None or len(recording) == 0:
        raise JointLangError(f"{what} has nothing to show: no run was recorded yet",
                             hint="push polynomials and call StartTimer() first")
    return recording


@magic("%plot", "Plot every joint's position, velocity and acceleration and the hand trace of the last run.")
def _plot(host: MagicHost, args: str) -> None:
    if args.strip():
        raise _usage_error("plot", "%plot takes no arguments")
    from jointlang_kernel.robot.plots import run_figures

    for figure in run_figures(_last_recording(host, "%plot")):
        host.display(figure)


@magic("%export m|html FILE", "Write the last run as a MATLAB/Octave script (m) or a self-contained replay page (html).",
       choices=("m", "html"))
def _export(host: MagicHost, args: str) -> None:
    words = _words("export", args)
    if len(words) != 2 or words[0].lower() not in MAGICS["export"].choices:
        raise _usage_error("export", "%export takes 'm' or 'html' and a file name")
    kind, path = words[0].lower(), words[1]
    session = host.jl_session
    if kind == "m":
        from jointlang_kernel.robot.mfile import resolve_export_path, write_m

        written = write_m(_last_recording(host, "%export m"), resolve_export_path(path, session.workdir),
                          workdir=session.workdir)
    else:
        from jointlang_kernel import viewer

        written = viewer.export_html(session, path)
    host.write(f"wrote {_shown_path(written, session.workdir) if written is not None else path}\n")


def _shown_path(path, workdir) -> str:
    """A written file as the student named it: relative to the working directory when inside it
    (stored notebook outputs must not carry this machine's absolute paths)."""
    from pathlib import Path

    path = Path(path)
    try:
        return path.resolve().relative_to(Path(workdir).resolve()).as_posix()
    except ValueError:
        return str(path)


@magic("%queues [clear]",
       "List the velocity polynomials waiting for the next StartTimer(), per joint; 'clear' discards them.")
def _queues(host: MagicHost, args: str) -> None:
    words = _words("queues", args)
    session = host.jl_session
    if words == ["clear"]:
        count = session.clear_queues()
        host.write(f"discarded {count} polynomial{'s' if count != 1 else ''}; the queues are empty\n"
                   if count else "the queues were already empty\n")
        return
    if words:
        raise _usage_error("queues", "%queues takes nothing or 'clear'")
    host.write(queues_text(session) + "\n")


def queues_text(session: Any) -> str:
    """What ``%queues`` shows: each joint's pending polynomials with their times and coefficients."""
    robot = session.robot
    queued = session.queued()
    lines = []
    for i, (joint, segments) in enumerate(zip(robot.arm.joints, queued)):
        if not segments:
            continue
        total = sum(seg.duration for seg in segments)
        lines.append(f"joint {i + 1} ({joint.name}): {len(segments)} polynomial{'s' if len(segments) != 1 else ''}, "
                     f"{total:g} s in all")
        for seg in segments:
            coeffs = ", ".join(f"{c:.6g}" for c in seg.coeffs)
            lines.append(f"  t = {seg.start:g} to {seg.end:g} s ({seg.duration:g} s): c = [{coeffs}]")
    if not lines:
        lines.append("no polynomials are queued")
    else:
        lines.append("(times are from the next StartTimer(); c is lowest order first; %queues clear discards them)")
    if robot.stop_time is not None:
        lines.append(f"StopTimerAt({robot.stop_time:g}) is set for the next run")
    return "\n".join(lines)


@magic("%whos", "List the variables with their type and value.")
def _whos(host: MagicHost, args: str) -> None:
    from jointlang_kernel.lang.display import format_value

    variables = host.jl_session.interpreter.variables()
    if not variables:
        host.write("no variables\n")
        return
    rows = []
    for var in variables:
        text = format_value(var.value, var.type).strip()
        shape = getattr(var.value, "shape", None)
        if shape is not None and len(shape) == 2:
            summary = f"{shape[0]}x{shape[1]}"
            if "\n" not in text and len(text) <= 40:
                summary += f"  {text}"
        else:
            summary = text.replace("\n", " ")
        if len(summary) > 60:
            summary = summary[:57] + "..."
        rows.append((var.name, _type_name(var.type), summary))
    width_name = max(4, *(len(r[0]) for r in rows))
    width_type = max(4, *(len(r[1]) for r in rows))
    lines = [f"{'Name':<{width_name}}  {'Type':<{width_type}}  Value"]
    lines += [f"{n:<{width_name}}  {t:<{width_type}}  {v}" for n, t, v in rows]
    host.write("\n".join(lines) + "\n")


@magic("%reset", "Forget every variable and function, clear the joint queues, the recording and the table; the arm goes home.")
def _reset(host: MagicHost, args: str) -> None:
    if args.strip():
        raise _usage_error("reset", "%reset takes no arguments")
    host.jl_session.reset()
    host.write("session reset\n")


@magic("%scene PATH", "Load a scene file (TOML: objects, obstacles, camera) onto the table, replacing what is there.")
def _scene(host: MagicHost, args: str) -> None:
    from pathlib import Path

    words = _words("scene", args)
    if len(words) != 1:
        raise _usage_error("scene", "%scene takes one scene file path")
    session = host.jl_session
    path = Path(words[0]).expanduser()
    session.robot.load_scene(path if path.is_absolute() else Path(session.workdir) / path, shown=words[0])
    things = session.robot.workspace.things
    movable = sum(t.movable for t in things)
    host.write(f"scene '{words[0]}' loaded: {movable} object(s), {len(things) - movable} obstacle(s)\n")


@magic("%camera", "Show what the camera sees now (the picture GetCameraImage() takes, in colour) beside the "
                  "live 3D view, or under the cell when there is none.")
def _camera(host: MagicHost, args: str) -> None:
    if args.strip():
        raise _usage_error("camera", "%camera takes no arguments")
    from jointlang_kernel import viewer

    host.display(viewer.show_camera(host.jl_session))


@magic("%help [name]", "Show the signature and doc of a built-in, magic or function, or list what there is.")
def _help(host: MagicHost, args: str) -> None:
    words = _words("help", args)
    if len(words) > 1:
        raise _usage_error("help", "%help takes at most one name")
    host.write(help_text(host.jl_session, words[0] if words else None) + "\n")


@magic("%lsmagic", "List the magics.")
def _lsmagic(host: MagicHost, args: str) -> None:
    host.write(lsmagic_text() + "\n")


# ---------------------------------------------------------------------------- text


def _type_name(t: Any) -> str:
    return str(getattr(t, "value", None) or getattr(t, "name", t)).lower()


def lsmagic_text() -> str:
    width = max(len(m.usage) for m in MAGICS.values())
    return "\n".join(f"{m.usage:<{width}}  {m.doc}" for m in MAGICS.values())


def help_text(session: Any, name: str | None) -> str:
    """``%help`` text: an overview without a name, else what that name is."""
    from jointlang_kernel.kernel import inspection

    if name is None:
        builtins = sorted(inspection.all_builtins(session))
        return (
            "Magics (one per line, e.g. %arm two_link_planar):\n" + lsmagic_text()
            + "\n\nBuilt-in functions (%help NAME for one; Shift-Tab in a cell):\n"
            + _columns(builtins)
        )
    text = inspection.describe(name, session, MAGICS)
    if text is None:
        raise JointLangError(
            f"'{name}' is not a built-in, magic, function or keyword",
            hint="%help with no name lists the magics and built-ins",
        )
    return text


def _columns(names: list[str], width: int = 78) -> str:
    if not names:
        return ""
    cell = max(len(n) for n in names) + 2
    per_line = max(1, width // cell)
    return "\n".join(
        "".join(f"{n:<{cell}}" for n in names[i:i + per_line]).rstrip() for i in range(0, len(names), per_line)
    )


def run_magic(host: MagicHost, line: str, *, lineno: int = 1, col: int = 1, source: str | None = None) -> None:
    """Run one magic line; its errors point into the cell, with the caret under the argument at fault."""
    stripped = line.strip()
    parts = stripped[1:].split(None, 1)
    name, args = parts[0], (parts[1] if len(parts) > 1 else "")
    entry = MAGICS.get(name)
    if entry is None:
        raise JointLangError(
            f"unknown magic '%{name}'",
            Span(lineno, col, lineno, col + 1 + len(name)),
            hint="the magics are: " + ", ".join(f"%{m}" for m in MAGICS),
            source=source,
            filename="<cell>",
        )
    try:
        entry.handler(host, args)
    except JointLangError as err:
        raise _at_cell(err, stripped, name, args, lineno, col, source) from None


QUOTES = "\"'"


def _at_cell(err: JointLangError, stripped: str, name: str, args: str, lineno: int, col: int,
             source: str | None) -> JointLangError:
    """Place a magic's error in the cell: under the word the message quotes, else under all the
    arguments, else under the magic's name.  A location elsewhere (an arm file) joins the message."""
    args_col = col + len(stripped) - len(args)
    span = Span(lineno, col, lineno, col + 1 + len(name))
    if args:
        span = Span(lineno, args_col, lineno, args_col + len(args))
        for word in re.finditer(r"\S+", args):
            if f"'{word.group().strip(QUOTES)}'" in err.message:
                span = Span(lineno, args_col + word.start(), lineno, args_col + word.end())
                break
    elsewhere = err.filename not in (None, "<cell>") and err.filename.strip() not in args
    if elsewhere:
        where = err.filename + (f":{err.span.line}:{err.span.col}" if err.span is not None else "")
        err.message = f"{where}: {err.message}"
        err.args = (err.message,)
    err.span, err.source, err.filename = span, source, "<cell>"
    return err
