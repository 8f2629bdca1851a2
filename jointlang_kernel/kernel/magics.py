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

import os
import shlex
from dataclasses import dataclass
from typing import Any, Callable, Protocol

from jointlang_kernel.errors import JointLangError, Span

__all__ = ["Magic", "MagicHost", "MAGICS", "run_magic", "parse_speed", "lsmagic_text", "help_text"]


class MagicHost(Protocol):
    """What a magic handler may use."""

    jl_session: Any                 # the JointLang Session (the kernel's `session` is the messaging one)
    speed: float | None             # the %speed factor, None = full speed

    def display(self, obj: Any) -> None: ...
    def write(self, text: str) -> None: ...
    def warn(self, text: str) -> None: ...
    def view_shown(self) -> None: ...          # a live view is on screen: pace runs
    def speed_changed(self, factor: float | None) -> None: ...   # the view's speed control moved
    def apply_pacing(self) -> None: ...


@dataclass(frozen=True)
class Magic:
    name: str
    usage: str
    doc: str
    handler: Callable[[MagicHost, str], None]


MAGICS: dict[str, Magic] = {}


def magic(usage: str, doc: str) -> Callable:
    def register(func: Callable[[MagicHost, str], None]) -> Callable[[MagicHost, str], None]:
        name = usage.split()[0].lstrip("%")
        MAGICS[name] = Magic(name, usage, doc, func)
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
    from jointlang_kernel.robot.models import available_arms

    words = _words("arm", args)
    if not words:
        arm = host.jl_session.robot.arm
        host.write(f"arm: {arm.name} ({len(arm.joints)} joints); shipped arms: {', '.join(available_arms())}\n")
        return
    if len(words) > 1:
        raise _usage_error("arm", "%arm takes one arm name or file path")
    arm = host.jl_session.load_arm(words[0])
    host.apply_pacing()
    kinds = ", ".join(j.type for j in arm.joints)
    host.write(f"arm '{arm.name}' loaded: {len(arm.joints)} joints ({kinds}), at home\n")


@magic("%view", "Show the 3D view of the arm with joint sliders; runs are then paced at the %speed factor.")
def _view(host: MagicHost, args: str) -> None:
    if args.strip():
        raise _usage_error("view", "%view takes no arguments")
    from jointlang_kernel import viewer

    host.display(viewer.view_panel(host.jl_session, speed=host.speed, on_speed=host.speed_changed))
    host.view_shown()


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


@magic("%trace on|off", "Draw (on) or stop drawing (off) the path of the hand in the view and the recording.")
def _trace(host: MagicHost, args: str) -> None:
    words = _words("trace", args)
    if len(words) != 1 or words[0].lower() not in ("on", "off"):
        raise _usage_error("trace", "%trace takes 'on' or 'off'")
    host.jl_session.robot.set_trace(words[0].lower() == "on")


def parse_speed(text: str) -> float | None:
    """``'max'`` -> None (full speed); a positive number -> that factor."""
    text = text.strip().lower()
    if text == "max":
        return None
    try:
        value = float(text)
    except ValueError:
        raise _usage_error("speed", f"%speed takes a positive number or 'max', not '{text}'") from None
    if not value > 0 or value == float("inf"):
        raise _usage_error("speed", f"%speed takes a positive number or 'max', not '{text}'")
    return value


@magic("%speed FACTOR|max", "Pace runs shown in a live view at FACTOR times real time, or as fast as possible (max).")
def _speed(host: MagicHost, args: str) -> None:
    words = _words("speed", args)
    if not words:
        host.write(f"speed: {'max' if host.speed is None else f'{host.speed:g}x'}\n")
        return
    if len(words) != 1:
        raise _usage_error("speed", "%speed takes one value")
    host.speed = parse_speed(words[0])
    host.apply_pacing()
    if os.environ.get("JOINTLANG_SPEED", "").strip().lower() == "max" and host.speed is not None:
        host.warn("warning: JOINTLANG_SPEED=max is set, so runs are not paced\n")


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


@magic("%export m|html FILE", "Write the last run as a MATLAB/Octave script (m) or a self-contained replay page (html).")
def _export(host: MagicHost, args: str) -> None:
    words = _words("export", args)
    if len(words) != 2 or words[0].lower() not in ("m", "html"):
        raise _usage_error("export", "%export takes 'm' or 'html' and a file name")
    kind, path = words[0].lower(), words[1]
    session = host.jl_session
    if kind == "m":
        from jointlang_kernel.robot.mfile import resolve_export_path, write_m

        written = write_m(_last_recording(host, "%export m"), resolve_export_path(path, session.workdir))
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


@magic("%reset", "Forget every variable and function, clear the joint queues and the recording; the arm goes home.")
def _reset(host: MagicHost, args: str) -> None:
    if args.strip():
        raise _usage_error("reset", "%reset takes no arguments")
    host.jl_session.reset()
    host.apply_pacing()
    host.write("session reset\n")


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
    """Run one magic line; errors carry the line's location in the cell."""
    stripped = line.strip()
    parts = stripped[1:].split(None, 1)
    name, args = parts[0], (parts[1] if len(parts) > 1 else "")
    span = Span(lineno, col, lineno, col + len(stripped))
    entry = MAGICS.get(name)
    if entry is None:
        raise JointLangError(
            f"unknown magic '%{name}'",
            span,
            hint="the magics are: " + ", ".join(f"%{m}" for m in MAGICS),
            source=source,
            filename="<cell>",
        )
    try:
        entry.handler(host, args)
    except JointLangError as err:
        raise err.located(span, source, "<cell>") from None
