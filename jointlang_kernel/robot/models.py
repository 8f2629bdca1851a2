"""Arm model files (``arms/*.toml``): loading, validation, listing and writing.

A file holds ``name``, ``length_unit``, optional ``dt`` (seconds, default 0.1)
and ``description``, one ``[[joints]]`` table per joint and an optional
``[paper]`` table.  Per joint the four standard DH numbers ``theta``, ``d``,
``a``, ``alpha`` are required (angles in degrees, lengths in ``length_unit``);
the rest have defaults, as in the paper's model window:

========== =================================== ===================================
field      revolute default                    prismatic default
========== =================================== ===================================
type       ``"revolute"``
name       ``"joint<i>"``                      ``"joint<i>"``
range      ``[-180, 180]`` degrees             ``[0, 100]`` length units
max_accel  ``180`` deg/s^2                     ``100`` units/s^2
home       ``0`` (clipped into the range)      the lower end of the range
========== =================================== ===================================

``[paper]`` has ``origin`` (a corner, 3 numbers), ``normal`` (3), ``u`` (3, the
first in-plane edge, perpendicular to ``normal``), ``extent`` ([width, height]
along ``u`` and ``normal x u``) and ``tolerance`` (pen contact distance).
Every problem is an :class:`ArmModelError` naming the file, the joint and the field.
"""

from __future__ import annotations

import os
from pathlib import Path

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import ArmModelError
from jointlang_kernel.files import parse_toml, read_text, sane_number
from jointlang_kernel.resources import arms_dir
from jointlang_kernel.robot.arm import PRISMATIC, REVOLUTE, Arm, Joint, Paper

DEFAULT_DT = 0.1
MIN_DT = 0.001  # seconds; a finer tick makes a run of a few seconds millions of steps
MAX_JOINTS = 32  # a joint count beyond any teaching arm; 10,000 would exhaust memory in the first run
DEFAULTS = {
    REVOLUTE: {"range": (-180.0, 180.0), "max_accel": 180.0},
    PRISMATIC: {"range": (0.0, 100.0), "max_accel": 100.0},
}
TOP_KEYS = {"name", "length_unit", "dt", "description", "joints", "paper", "table_z", "grip_tolerance", "link_radii"}
DEFAULT_GRIP_TOLERANCE = 2.0
JOINT_KEYS = {"name", "type", "theta", "d", "a", "alpha", "range", "max_accel", "home"}
PAPER_KEYS = {"origin", "normal", "u", "extent", "tolerance"}


def available_arms() -> list[str]:
    """Names of the shipped arm models, sorted."""
    return sorted(p.stem for p in arms_dir().glob("*.toml"))


def shipped_arm(text: str) -> Path | None:
    """The shipped arm file that ``text`` names, if it is a bare name (``two_link_planar`` or
    ``two_link_planar.toml``, no folder).  A shipped name always wins over a file of the working
    folder, so a submission cannot ship a ``two_link_planar`` of its own; a file is loaded by a path
    with a folder (``./two_link_planar.toml``, ``arms/x.toml``) or by a name no shipped arm has."""
    if "/" in text or "\\" in text:
        return None
    path = arms_dir() / (text if text.endswith(".toml") else f"{text}.toml")
    return path if path.is_file() else None


def shadowed_file(name: str, folder: str | Path) -> Path | None:
    """The file in ``folder`` that the shipped arm ``name`` was loaded instead of, if there is one."""
    if shipped_arm(name) is None:
        return None
    stem = name[:-5] if name.endswith(".toml") else name
    for candidate in dict.fromkeys((name, stem, f"{stem}.toml")):
        if os.path.lexists(Path(folder) / candidate):
            return Path(candidate)
    return None


def load_arm(name_or_path: str | Path) -> Arm:
    """Load a shipped arm by name (``two_link_planar``) or an arm file by path (by the read rule)."""
    text = str(name_or_path)
    path = shipped_arm(text) or Path(text)
    if path == Path(text) and not (text.endswith(".toml") or "/" in text or "\\" in text):
        hint = "the shipped arms are: " + ", ".join(available_arms())
        if os.path.lexists(text) or os.path.lexists(f"{text}.toml"):
            local = text if os.path.lexists(text) else f"{text}.toml"
            hint = f"a bare name is a shipped arm; to load the file '{local}' write './{local}'"
        raise ArmModelError(f"there is no arm called '{text}'", filename=text, hint=hint)
    return parse_arm(read_text(path, what="arm file", error=ArmModelError, shown=text), filename=str(path))


def parse_arm(source: str, filename: str = "<arm>") -> Arm:
    """Parse and validate the text of an arm file."""
    return arm_from_dict(parse_toml(source, filename, ArmModelError), filename=filename)


def arm_from_dict(data: dict, filename: str = "<arm>") -> Arm:
    """Validate an already-parsed arm table (the DH editor edits these)."""
    where = filename

    def fail(message: str, hint: str | None = None) -> ArmModelError:
        return ArmModelError(message, hint=hint, filename=where)

    _no_unknown(data, TOP_KEYS, fail, "key")
    for key in ("name", "length_unit"):
        if key not in data:
            raise fail(f"missing field '{key}'")
        if not isinstance(data[key], str) or not data[key].strip():
            raise fail(f"field '{key}' must be a non-empty string")
    dt = _number(data.get("dt", DEFAULT_DT), lambda m: fail(f"field 'dt' {m}"))
    if not dt > 0:
        raise fail(f"field 'dt' must be positive, got {dt:g}")
    if dt < MIN_DT:
        raise fail(f"field 'dt' must be at least {MIN_DT:g} s, got {dt:g}",
                   hint="a smaller tick would make every second of a run take millions of simulation steps")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise fail("field 'description' must be a string")
    tables = data.get("joints")
    if not isinstance(tables, list) or not tables:
        raise fail("missing field 'joints'", hint="add one [[joints]] table per joint")
    if len(tables) > MAX_JOINTS:
        raise fail(f"field 'joints' has {len(tables)} joints, more than the limit of {MAX_JOINTS}",
                   hint="the simulator, the plots and the view are made for arms of a few joints")
    joints = tuple(_joint(t, i + 1, where) for i, t in enumerate(tables))
    paper = _paper(data["paper"], where) if "paper" in data else None
    table_z = _number(data.get("table_z", 0.0), lambda m: fail(f"field 'table_z' {m}"))
    grip = _number(data.get("grip_tolerance", DEFAULT_GRIP_TOLERANCE), lambda m: fail(f"field 'grip_tolerance' {m}"))
    if grip < 0:
        raise fail(f"field 'grip_tolerance' must be 0 or more, got {grip:g}")
    radii = _link_radii(data.get("link_radii", 0.0), len(joints), fail)
    return Arm(
        name=data["name"],
        length_unit=data["length_unit"],
        dt=dt,
        joints=joints,
        paper=paper,
        source=filename,
        description=description,
        table_z=table_z,
        stands_on_table="table_z" in data,
        grip_tolerance=grip,
        link_radii=radii,
    )


def _link_radii(value, count: int, fail) -> tuple[float, ...]:
    """``link_radii``: one number for every link, or a list with one per joint (link i ends at frame i)."""
    values = value if isinstance(value, list) else [value] * count
    if len(values) != count:
        raise fail(f"field 'link_radii' must have one radius per joint ({count}), got {len(values)}")
    radii = tuple(_number(v, lambda m: fail(f"field 'link_radii' {m}")) for v in values)
    if any(r < 0 for r in radii):
        raise fail("field 'link_radii' must not be negative")
    return radii


def _number(value, fail) -> float:
    """A finite number of at most MAX_MAGNITUDE in size (a link of 1e308 would put the hand at Inf)."""
    problem = sane_number(value)
    if problem is not None:
        raise fail(problem)
    return float(value)


def _no_unknown(table: dict, allowed, fail, what: str = "field") -> None:
    """A misspelt key is an error naming it and listing the allowed ones (never silently ignored)."""
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise fail(f"unknown {what} '{unknown[0]}'", hint=f"allowed {what}s: " + ", ".join(sorted(allowed)))


def _joint(table, index: int, where: str) -> Joint:
    label = f"joint {index}"
    if isinstance(table, dict) and isinstance(table.get("name"), str):
        label += f" ('{table['name']}')"

    def fail(message: str, hint: str | None = None) -> ArmModelError:
        return ArmModelError(f"{label}: {message}", hint=hint, filename=where)

    if not isinstance(table, dict):
        raise fail("must be a table")
    _no_unknown(table, JOINT_KEYS, fail)
    kind = table.get("type", REVOLUTE)
    if kind not in (REVOLUTE, PRISMATIC):
        raise fail(f"field 'type' must be \"revolute\" or \"prismatic\", got {kind!r}")
    name = table.get("name", f"joint{index}")
    if not isinstance(name, str) or not name.strip():
        raise fail("field 'name' must be a non-empty string")
    dh = {}
    for key in ("theta", "d", "a", "alpha"):
        if key not in table:
            raise fail(f"missing field '{key}'", hint="every joint needs the four DH numbers theta, d, a, alpha")
        dh[key] = _number(table[key], lambda m, k=key: fail(f"field '{k}' {m}"))
    lo, hi = DEFAULTS[kind]["range"]
    if "range" in table:
        rng = table["range"]
        if not isinstance(rng, list) or len(rng) != 2:
            raise fail(f"field 'range' must be [min, max], got {rng!r}")
        lo = _number(rng[0], lambda m: fail(f"field 'range' min {m}"))
        hi = _number(rng[1], lambda m: fail(f"field 'range' max {m}"))
        if lo > hi:
            raise fail(f"field 'range' has min > max ({lo:g} > {hi:g})")
    accel = DEFAULTS[kind]["max_accel"]
    if "max_accel" in table:
        accel = _number(table["max_accel"], lambda m: fail(f"field 'max_accel' {m}"))
        if not accel > 0:
            raise fail(f"field 'max_accel' must be positive, got {accel:g}")
    if "home" in table:
        home = _number(table["home"], lambda m: fail(f"field 'home' {m}"))
        if not lo <= home <= hi:
            raise fail(f"field 'home' ({home:g}) is outside the range [{lo:g}, {hi:g}]")
    else:
        home = min(max(0.0, lo), hi) if kind == REVOLUTE else lo
    return Joint(name=name, type=kind, range=(lo, hi), max_accel=accel, home=home, **dh)


def _vector(value, size: int, fail) -> np.ndarray:
    if not isinstance(value, list) or len(value) != size:
        raise fail(f"must be a list of {size} numbers, got {value!r}")
    return np.array([_number(x, fail) for x in value], dtype=float)


def _paper(table, where: str) -> Paper:
    def fail(message: str, hint: str | None = None) -> ArmModelError:
        return ArmModelError(f"paper: {message}", hint=hint, filename=where)

    if not isinstance(table, dict):
        raise fail("must be a table")
    _no_unknown(table, PAPER_KEYS, fail)
    for key in sorted(PAPER_KEYS):
        if key not in table:
            raise fail(f"missing field '{key}'")
    origin = _vector(table["origin"], 3, lambda m: fail(f"field 'origin' {m}"))
    normal = _vector(table["normal"], 3, lambda m: fail(f"field 'normal' {m}"))
    u = _vector(table["u"], 3, lambda m: fail(f"field 'u' {m}"))
    extent = _vector(table["extent"], 2, lambda m: fail(f"field 'extent' {m}"))
    tolerance = _number(table["tolerance"], lambda m: fail(f"field 'tolerance' {m}"))
    if np.linalg.norm(normal) == 0:
        raise fail("field 'normal' must not be the zero vector")
    if np.linalg.norm(u) == 0:
        raise fail("field 'u' must not be the zero vector")
    normal = normal / np.linalg.norm(normal)
    u = u / np.linalg.norm(u)
    if abs(float(normal @ u)) > 1e-9:
        raise fail("field 'u' must be perpendicular to 'normal'")
    if not (extent > 0).all():
        raise fail("field 'extent' must be two positive numbers")
    if not tolerance >= 0:
        raise fail("field 'tolerance' must not be negative")
    return Paper(
        origin=origin, normal=normal, u=u, v=np.cross(normal, u),
        extent=(float(extent[0]), float(extent[1])), tolerance=tolerance,
    )


def _fmt(x: float) -> str:
    """A TOML float that reads back to exactly the same value."""
    return repr(float(x))


def arm_to_toml(arm: Arm) -> str:
    """The TOML text of ``arm``; ``parse_arm(arm_to_toml(arm))`` equals ``arm`` (except ``source``)."""
    lines = [f"name = {_quote(arm.name)}", f"length_unit = {_quote(arm.length_unit)}", f"dt = {_fmt(arm.dt)}"]
    if arm.description:
        lines.append(f"description = {_quote(arm.description)}")
    if arm.stands_on_table or arm.table_z != 0.0:
        lines.append(f"table_z = {_fmt(arm.table_z)}")
    if arm.grip_tolerance != DEFAULT_GRIP_TOLERANCE:
        lines.append(f"grip_tolerance = {_fmt(arm.grip_tolerance)}")
    if any(arm.link_radii):
        lines.append("link_radii = [" + ", ".join(_fmt(r) for r in arm.link_radii) + "]")
    for j in arm.joints:
        lines += [
            "",
            "[[joints]]",
            f"name = {_quote(j.name)}",
            f"type = {_quote(j.type)}",
            f"theta = {_fmt(j.theta)}",
            f"d = {_fmt(j.d)}",
            f"a = {_fmt(j.a)}",
            f"alpha = {_fmt(j.alpha)}",
            f"range = [{_fmt(j.range[0])}, {_fmt(j.range[1])}]",
            f"max_accel = {_fmt(j.max_accel)}",
            f"home = {_fmt(j.home)}",
        ]
    if arm.paper is not None:
        p = arm.paper
        vec = lambda v: "[" + ", ".join(_fmt(x) for x in v) + "]"  # noqa: E731
        lines += [
            "",
            "[paper]",
            f"origin = {vec(p.origin)}",
            f"normal = {vec(p.normal)}",
            f"u = {vec(p.u)}",
            f"extent = {vec(p.extent)}",
            f"tolerance = {_fmt(p.tolerance)}",
        ]
    return "\n".join(lines) + "\n"


def _quote(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'
