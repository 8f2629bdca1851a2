"""``%dh``: the table of DH parameters, ranges and accelerations (the paper's Figure 3).

Every cell is editable.  Apply validates the table, marks the cells that are
wrong (red, with the reason beside the table) and, when all is well, loads the
edited arm into the session -- the robot's observers, the live views among
them, rebuild the arm.  Save writes the arm as TOML into the working
directory, under a name of its own (``two_link_planar_edited.toml``, never a
shipped arm's name, which ``%arm`` would load instead) and with a description
that says what was edited.  Mistakes are marked in the table; they never raise
a traceback.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import ipywidgets as W

from ..errors import JointLangError
from ..files import write_file
from ..robot.models import arm_from_dict, arm_to_toml, available_arms, shipped_arm
from .browser_input import guard_messages
from .markup import text as html_text

COLUMNS = [
    ("name", "name", "110px"),
    ("type", "type", "100px"),
    ("theta", "\u03b8 (deg)", "64px"),
    ("d", "d", "64px"),
    ("a", "a", "64px"),
    ("alpha", "\u03b1 (deg)", "64px"),
    ("min", "min", "64px"),
    ("max", "max", "64px"),
    ("max_accel", "max accel", "70px"),
    ("home", "home", "64px"),
]
NUMERIC = ("theta", "d", "a", "alpha", "min", "max", "max_accel", "home")
# The largest magnitude a cell may hold: lengths beyond it (a planet-sized link) only overflow the
# view's scaling, angles beyond it are no angle a student means.
MAX_MAGNITUDE = 1e6
MAX_NAME_LENGTH = 60
BAD_CLASS = "jointlang-bad-cell"
STYLE = f"""<style>
.{BAD_CLASS} input, .{BAD_CLASS} select {{ background: #ffe3e3 !important; border-color: #d32f2f !important; }}
.jointlang-dh-head {{ font-weight: 600; font-size: 12px; color: #333; }}
</style>"""


def _text(x: float) -> str:
    return repr(float(x)) if not float(x).is_integer() else f"{float(x):.1f}"


EDITED_SUFFIX = "_edited"
MAX_LISTED_CHANGES = 6
_JOINT_FIELDS = ("name", "type", "theta", "d", "a", "alpha", "range", "max_accel", "home")


def proposed_name(arm_name: str, workdir: Path | None = None) -> str:
    """The arm name Save proposes: the arm's own, unless that is a shipped arm's (then
    ``<name>_edited``, numbered when such a file is already in the working directory)."""
    shipped = set(available_arms())
    if arm_name not in shipped:
        return arm_name
    name, number = f"{arm_name}{EDITED_SUFFIX}", 2
    while name in shipped or (workdir is not None and (Path(workdir) / f"{name}.toml").exists()):
        name, number = f"{arm_name}{EDITED_SUFFIX}_{number}", number + 1
    return name


def _shown(value) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(_shown(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def edit_changes(origin, arm) -> list[str]:
    """What the table changed in ``origin``, one short phrase per change (``elbow a 35 -> 20``)."""
    changes = []
    for i, (old, new) in enumerate(zip(origin.joints, arm.joints)):
        label = f"joint {i + 1} ({old.name})"
        for key in _JOINT_FIELDS:
            before, after = getattr(old, key), getattr(new, key)
            if before != after:
                changes.append(f"{label} {key} {_shown(before)} -> {_shown(after)}")
    for i in range(len(origin.joints), len(arm.joints)):
        changes.append(f"joint {i + 1} ({arm.joints[i].name}) added")
    for i in range(len(arm.joints), len(origin.joints)):
        changes.append(f"joint {i + 1} ({origin.joints[i].name}) removed")
    return changes


def edit_description(origin, arm) -> str:
    """The description of an edited arm: which arm it came from and what changed (the shipped
    description would describe an arm this no longer is)."""
    changes = edit_changes(origin, arm)
    if not changes:
        return origin.description
    listed = changes[:MAX_LISTED_CHANGES]
    more = len(changes) - len(listed)
    return (f"{origin.name} edited with %dh: " + "; ".join(listed)
            + (f"; and {more} more change{'s' if more != 1 else ''}" if more else ""))


@dataclass
class TableCheck:
    """The outcome of reading the table: the arm data, or the bad cells and why."""

    data: dict | None
    bad: dict[tuple[int, str], str] = field(default_factory=dict)


def read_table(rows: list[dict[str, str]], base: dict) -> TableCheck:
    """Turn the table's text cells into an arm table for ``arm_from_dict``, marking bad cells."""
    bad: dict[tuple[int, str], str] = {}
    joints = []
    for i, row in enumerate(rows):
        values: dict[str, float] = {}
        for key in NUMERIC:
            text = row[key].strip()
            try:
                value = float(text)
            except ValueError:
                bad[(i, key)] = f"joint {i + 1}: '{text}' is not a number"
                continue
            if not math.isfinite(value):
                bad[(i, key)] = f"joint {i + 1}: {key} must be finite"
                continue
            if abs(value) > MAX_MAGNITUDE:
                bad[(i, key)] = f"joint {i + 1}: {key} = {value:g} is too large (at most {MAX_MAGNITUDE:g} in size)"
                continue
            values[key] = value
        if not row["name"].strip():
            bad[(i, "name")] = f"joint {i + 1}: the name is empty"
        elif len(row["name"].strip()) > MAX_NAME_LENGTH:
            bad[(i, "name")] = f"joint {i + 1}: the name is longer than {MAX_NAME_LENGTH} characters"
        if "min" in values and "max" in values and values["min"] > values["max"]:
            bad[(i, "min")] = bad[(i, "max")] = f"joint {i + 1}: min is greater than max"
        if "max_accel" in values and not values["max_accel"] > 0:
            bad[(i, "max_accel")] = f"joint {i + 1}: max accel must be positive"
        if {"min", "max", "home"} <= values.keys() and not values["min"] <= values["home"] <= values["max"]:
            bad[(i, "home")] = f"joint {i + 1}: home is outside [min, max]"
        if bad:
            continue
        joints.append({
            "name": row["name"].strip(), "type": row["type"],
            "theta": values["theta"], "d": values["d"], "a": values["a"], "alpha": values["alpha"],
            "range": [values["min"], values["max"]], "max_accel": values["max_accel"], "home": values["home"],
        })
    if bad:
        return TableCheck(None, bad)
    data = dict(base)
    data["joints"] = joints
    return TableCheck(data)


_JOINT_RE = re.compile(r"joint (\d+)")
_FIELD_RE = re.compile(r"field '(\w+)'(?: (min|max))?")


def cells_of_error(message: str) -> list[tuple[int, str]]:
    """The table cells an ``ArmModelError`` message is about (``joint 2 ...: field 'range' max``)."""
    joint = _JOINT_RE.search(message)
    if not joint:
        return []
    i = int(joint.group(1)) - 1
    found = _FIELD_RE.search(message)
    if not found:
        return [(i, "name")]
    name, part = found.group(1), found.group(2)
    if name == "range":
        return [(i, part)] if part else [(i, "min"), (i, "max")]
    return [(i, name)] if name in {c[0] for c in COLUMNS} else [(i, "name")]


class DHEditor:
    """The widgets of one ``%dh`` table."""

    def __init__(self, session) -> None:
        self.session = session
        self.status = W.HTML("", _dom_classes=("jointlang-dh-status",))
        self.apply_button = W.Button(description="Apply", icon="check", button_style="primary",
                                     tooltip="rebuild the arm (and its views) from the table")
        self.save_button = W.Button(description="Save", icon="save", tooltip="write the arm as TOML into the working directory")
        self.revert_button = W.Button(description="Revert", icon="undo", tooltip="show the current arm again")
        self.add_button = W.Button(description="Add joint", icon="plus", tooltip="add a joint after the last one")
        self.remove_button = W.Button(description="Remove joint", icon="minus", tooltip="remove the last joint")
        self.file_name = W.Text(description="file", layout=W.Layout(width="260px"))
        self.arm_name = W.Text(description="arm name", layout=W.Layout(width="260px"))
        self.grid = W.GridBox(layout=W.Layout(grid_template_columns=" ".join(c[2] for c in COLUMNS), grid_gap="2px 4px"))
        self.cells: list[dict[str, W.Widget]] = []
        self.apply_button.on_click(lambda _b: self._safely(self.apply))
        self.save_button.on_click(lambda _b: self._safely(self.save))
        self.revert_button.on_click(lambda _b: self._safely(self.load_from_arm))
        self.add_button.on_click(lambda _b: self._safely(self.add_joint))
        self.remove_button.on_click(lambda _b: self._safely(self.remove_joint))
        self.root = W.VBox([
            W.HTML(STYLE),
            W.HBox([self.arm_name, self.file_name]),
            self.grid,
            W.HBox([self.apply_button, self.save_button, self.revert_button, self.add_button, self.remove_button]),
            self.status,
        ])
        self.root.add_class("jointlang-dh-editor")
        self.load_from_arm()
        for widget in (self.apply_button, self.save_button, self.revert_button, self.add_button,
                       self.remove_button, self.file_name, self.arm_name):
            guard_messages(widget, self._refuse)

    def _refuse(self, err: JointLangError) -> None:
        """A message from the browser that was refused: said under the table."""
        hint = f"<br><i>hint: {html_text(err.hint)}</i>" if err.hint else ""
        self.status.value = f"<div style='color:#b00020'>{html_text(err.message)}{hint}</div>"

    # -- table <-> arm ----------------------------------------------------------------
    def load_from_arm(self) -> None:
        """Show the session's current arm (discarding edits not applied)."""
        arm = self.session.robot.arm
        self.origin = arm
        self.proposal = proposed_name(arm.name, self.session.workdir)
        self.arm_name.value = self.proposal
        self.file_name.value = f"{self.proposal}.toml"
        self.cells = [self._row(j.name, j.type, j.theta, j.d, j.a, j.alpha, j.range[0], j.range[1], j.max_accel, j.home)
                      for j in arm.joints]
        self._layout()
        self.mark({})

    def add_joint(self) -> None:
        """A new revolute joint (a 10-unit link, +-180 deg) after the last one, to be edited."""
        self.cells.append(self._row(f"joint{len(self.cells) + 1}", "revolute", 0, 0, 10, 0, -180, 180, 180, 0))
        self._layout()

    def remove_joint(self) -> None:
        if len(self.cells) <= 1:
            raise JointLangError("an arm needs at least one joint")
        self.cells.pop()
        self._layout()

    def _row(self, name, kind, theta, d, a, alpha, lo, hi, accel, home) -> dict[str, W.Widget]:
        row: dict[str, W.Widget] = {
            "name": W.Text(name),
            "type": W.Dropdown(options=["revolute", "prismatic"], value=kind),
            "theta": W.Text(_text(theta)), "d": W.Text(_text(d)), "a": W.Text(_text(a)),
            "alpha": W.Text(_text(alpha)), "min": W.Text(_text(lo)), "max": W.Text(_text(hi)),
            "max_accel": W.Text(_text(accel)), "home": W.Text(_text(home)),
        }
        for widget in row.values():
            widget.layout = W.Layout(width="auto")
            guard_messages(widget, self._refuse)
        return row

    def _layout(self) -> None:
        header = [W.HTML(f"<span class='jointlang-dh-head'>{html_text(label)}</span>") for _k, label, _w in COLUMNS]
        self.grid.children = tuple(header + [row[key] for row in self.cells for key, _l, _w in COLUMNS])

    def rows(self) -> list[dict[str, str]]:
        return [{key: str(widget.value) for key, widget in row.items()} for row in self.cells]

    def base(self) -> dict:
        """The arm's fields that the table does not show (unit, dt, paper, table, gripper, link radii)."""
        arm = self.session.robot.arm
        data = {"name": self.arm_name.value.strip() or self.proposal, "length_unit": arm.length_unit, "dt": arm.dt,
                "grip_tolerance": arm.grip_tolerance}
        if arm.stands_on_table:
            data["table_z"] = arm.table_z
        if arm.link_radii:
            data["link_radii"] = list(arm.link_radii)
        if arm.paper is not None:
            p = arm.paper
            data["paper"] = {
                "origin": [float(x) for x in p.origin], "normal": [float(x) for x in p.normal],
                "u": [float(x) for x in p.u], "extent": [float(x) for x in p.extent], "tolerance": float(p.tolerance),
            }
        return data

    def mark(self, bad: dict[tuple[int, str], str]) -> None:
        """Colour the bad cells and list the reasons under the table."""
        for i, row in enumerate(self.cells):
            for key, widget in row.items():
                if (i, key) in bad:
                    widget.add_class(BAD_CLASS)
                    widget.tooltip = bad[(i, key)]
                else:
                    widget.remove_class(BAD_CLASS)
                    widget.tooltip = None
        if bad:
            reasons = sorted(set(bad.values()))
            self.status.value = "<div style='color:#b00020'>" + "<br>".join(html_text(r) for r in reasons) + "</div>"
        else:
            self.status.value = ""

    def edited_arm(self):
        """The arm the table describes, or None after marking what is wrong."""
        if len(self.arm_name.value.strip()) > MAX_NAME_LENGTH:
            self.status.value = (f"<div style='color:#b00020'>the arm name is longer than {MAX_NAME_LENGTH} "
                                 "characters</div>")
            return None
        check = read_table(self.rows(), self.base())
        if check.data is None:
            self.mark(check.bad)
            return None
        radii = check.data.get("link_radii")
        if radii:       # a joint added or removed: its link gets the last link's radius, or loses its own
            n = len(check.data["joints"])
            check.data["link_radii"] = (radii + [radii[-1]] * n)[:n]
        try:
            arm = arm_from_dict(check.data, filename="%dh")
        except JointLangError as err:
            cells = cells_of_error(err.message)
            self.mark({cell: err.message for cell in cells} if cells else {})
            if not cells:
                self.status.value = f"<div style='color:#b00020'>{html_text(err.message)}</div>"
            return None
        self.mark({})
        return dataclasses.replace(arm, description=edit_description(self.origin, arm))

    # -- buttons ----------------------------------------------------------------------
    def apply(self) -> None:
        arm = self.edited_arm()
        if arm is None:
            return
        if arm.name == self.proposal and not edit_changes(self.origin, arm):
            arm = self.origin  # nothing edited: the arm keeps its own name
        set_arm(self.session, arm)
        self.status.value = f"<div style='color:#1b5e20'>applied: '{html_text(arm.name)}' rebuilt</div>"

    def save(self) -> Path | None:
        arm = self.edited_arm()
        if arm is None:
            return None
        name = self.file_name.value.strip() or f"{proposed_name(arm.name)}.toml"
        if "/" in name or "\\" in name or name in (".", ".."):
            self.status.value = "<div style='color:#b00020'>give a plain file name like 'my_arm.toml'</div>"
            return None
        if not name.endswith(".toml"):
            name += ".toml"
        workdir = self.session.workdir
        try:
            target = write_file(name, arm_to_toml(arm), workdir, what="%dh Save")
        except JointLangError as err:
            self.status.value = f"<div style='color:#b00020'>{html_text(err.message)}</div>"
            return None
        load = name if shipped_arm(name) is None else f"./{name}"   # a shipped arm's name loads the shipped arm
        self.status.value = (f"<div style='color:#1b5e20'>saved {html_text(name)}; load it with "
                             f"<code>%arm {html_text(load)}</code></div>")
        return target

    def _safely(self, action) -> None:
        try:
            action()
        except JointLangError as err:
            hint = f"<br><i>hint: {html_text(err.hint)}</i>" if err.hint else ""
            self.status.value = f"<div style='color:#b00020'>{html_text(err.message)}{hint}</div>"
        except Exception as exc:  # a bug in the package; still no traceback for the student
            self.status.value = (f"<div style='color:#b00020'>internal error: {html_text(type(exc).__name__)}: "
                                 f"{html_text(str(exc))} (a bug in JointLang, not in your arm)</div>")


def set_arm(session, arm) -> None:
    """Load an edited ``Arm`` object into the session's robot (its observers rebuild, the session's too)."""
    session.robot.load_arm(arm)


def dh_editor(session) -> W.Box:
    """The ``%dh`` editor for ``session``."""
    editor = DHEditor(session)
    editor.root.editor = editor
    return editor.root
