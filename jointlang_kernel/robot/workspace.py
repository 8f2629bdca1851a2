"""The workspace on the table: movable objects, fixed obstacles, the camera settings, the gripper.

Every object stands upright on the table (or is carried upright by the hand): a box of width
``w`` (along its own x), length ``l`` (its y) and height ``h`` turned by ``yaw`` degrees about
the vertical, or a cylinder of radius ``r``.  Its *position* is the centre of its bottom face.
Ids count 1, 2, ... over movable objects and obstacles together, in order of placement.

Scene files (TOML) ship an assignment's workspace::

    [[objects]]          # box: x, y, w, l, h, yaw (default 0), color;  cylinder: x, y, r, h, color
    shape = "box"
    x = 30.0 ...
    [[obstacles]]        # x, y, w, l, h, yaw
    [camera]             # position (3), target (3), up (3), fov (degrees, vertical), width, height

Every problem is a :class:`JointLangError` naming the file and the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import JointLangError, JointLangRuntimeError
from jointlang_kernel.files import MAX_MAGNITUDE, load_toml, sane_number

#: RGB of each colour name a program may use (integers: the camera's pixels are exact).
COLORS: dict[str, tuple[int, int, int]] = {
    "red": (220, 40, 40),
    "green": (40, 170, 60),
    "blue": (40, 80, 220),
    "yellow": (230, 200, 40),
    "orange": (240, 130, 30),
    "black": (20, 20, 20),
    "white": (250, 250, 250),
    "gray": (128, 128, 128),
    "grey": (128, 128, 128),
}
OBSTACLE_COLOR = (90, 90, 90)
TABLE_COLOR = (200, 200, 200)
ARM_COLOR = (150, 150, 160)
BACKGROUND_COLOR = (40, 40, 40)


def quantised(x: float) -> float:
    """A value from a transcendental function, rounded to 12 decimals so every machine's libm agrees."""
    return round(float(x), 12) + 0.0


@dataclass(frozen=True)
class Thing:
    """One object or obstacle: its shape, size, pose (bottom centre, yaw) and colour."""

    id: int
    shape: str            # "box" | "cylinder"
    size: tuple[float, float, float]   # box (w, l, h); cylinder (r, r, h)
    position: tuple[float, float, float]
    yaw: float            # degrees
    color: tuple[int, int, int]
    movable: bool

    @property
    def height(self) -> float:
        return self.size[2]

    def top_centre(self) -> np.ndarray:
        x, y, z = self.position
        return np.array([x, y, z + self.height])

    def kind(self) -> str:
        return ("object" if self.movable else "obstacle") + f" {self.id} ({self.shape})"


@dataclass(frozen=True)
class CameraSettings:
    """Where the camera is and what it sees; ``None`` fields follow the arm (above the table, covering its reach)."""

    position: tuple[float, float, float] | None = None
    target: tuple[float, float, float] | None = None
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov: float = 60.0     # vertical field of view, degrees
    width: int = 320
    height: int = 240


class Workspace:
    """The objects on the table and what the gripper holds; the robot asks it about collisions."""

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        self.things: list[Thing] = []
        self.camera = CameraSettings()
        self.held: int = 0                       # id of the object in the gripper, or 0
        self.held_offset: np.ndarray | None = None   # the held object's bottom centre in the hand frame
        # (carried upright: the yaw follows the hand's heading, as for a hand with a vertical axis)
        self.held_yaw_offset = 0.0               # its yaw minus the hand's heading, degrees
        self.closed = False
        self.version = 0                         # bumped on every change (views and the camera cache follow it)

    def _changed(self) -> None:
        self.version += 1

    # ---- placing --------------------------------------------------------------------------
    def place(self, shape: str, x, y, size, yaw, color, movable: bool, table_z: float) -> int:
        for name, value in (("x", x), ("y", y), ("yaw", yaw)):
            if not math.isfinite(value):
                raise JointLangRuntimeError(f"{name} must be a finite number, got {value!r}")
        for name, value in zip(("width", "length", "height") if shape == "box" else ("radius", "radius", "height"), size):
            if not math.isfinite(value) or value <= 0:
                raise JointLangRuntimeError(f"the {name} of a {shape} must be positive, got {value:g}")
        thing = Thing(len(self.things) + 1, shape, tuple(float(s) for s in size), (float(x), float(y), float(table_z)),
                      float(yaw), color, movable)
        self.things.append(thing)
        self._changed()
        return thing.id

    def get(self, ident: int) -> Thing:
        if not 1 <= ident <= len(self.things):
            count = len(self.things)
            raise JointLangRuntimeError(
                f"there is no object {ident}: " + (f"the objects are 1 to {count}" if count else "nothing has been placed"),
                hint="PlaceBox(), PlaceCylinder() and PlaceObstacle() return the ids, from 1")
        return self.things[ident - 1]

    def move(self, ident: int, position, yaw: float) -> None:
        thing = self.things[ident - 1]
        self.things[ident - 1] = replace(thing, position=tuple(float(p) for p in position), yaw=float(yaw))
        self._changed()

    # ---- the gripper ------------------------------------------------------------------------
    def grip(self, close: bool, hand_frame: np.ndarray, tolerance: float, table_z: float) -> None:
        """Close: take the movable object whose top centre is within ``tolerance`` of the hand (the nearest).
        Open: set the held object down on the table straight below where it is."""
        self.closed = bool(close)
        if close:
            if self.held:
                return
            hand = hand_frame[:3, 3]
            best, best_distance = 0, math.inf
            for thing in self.things:
                if thing.movable:
                    distance = float(np.linalg.norm(thing.top_centre() - hand))
                    if distance <= tolerance + 1e-9 and distance < best_distance:
                        best, best_distance = thing.id, distance
            if best:
                thing = self.things[best - 1]
                inverse = np.linalg.inv(hand_frame)
                self.held = best
                self.held_offset = (inverse @ np.append(thing.position, 1.0))[:3]
                self.held_yaw_offset = thing.yaw - heading(hand_frame)
                self._changed()
        elif self.held:
            thing = self.things[self.held - 1]
            x, y, _ = thing.position
            self.held, self.held_offset = 0, None
            self.move(thing.id, (x, y, table_z), thing.yaw)

    def carried_pose(self, hand_frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Bottom centres (N, 3) and yaws (N,) of the held object for hand frames (N, 4, 4)."""
        bottom = hand_frames[:, :3, :3] @ self.held_offset + hand_frames[:, :3, 3]
        yaws = headings(hand_frames) + self.held_yaw_offset
        return bottom, yaws

    def follow(self, hand_frame: np.ndarray) -> None:
        """Move the held object rigidly with the hand (a trajectory's last tick, SetJointAngle, a slider)."""
        if self.held:
            bottom, yaws = self.carried_pose(hand_frame[None])
            self.move(self.held, bottom[0], float(yaws[0]))

    def positions(self) -> np.ndarray:
        """(M, 4): every thing's bottom centre and yaw, in id order."""
        if not self.things:
            return np.zeros((0, 4))
        return np.array([[*t.position, t.yaw] for t in self.things])

    # ---- scene files ----------------------------------------------------------------------
    def load_scene(self, path: str | Path, table_z: float, shown: str | None = None) -> None:
        """Replace the scene by the one in a TOML file (objects first, then obstacles, in file order)."""
        name = str(path) if shown is None else shown
        data = load_toml(path, what="scene file", shown=name)   # the read rule: a regular file, a few MB
        fresh = Workspace()
        _load_into(fresh, data, name, table_z)
        self.clear()
        self.things, self.camera = fresh.things, fresh.camera
        self._changed()


def heading(frame: np.ndarray) -> float:
    """The yaw (degrees) of a frame's x axis in the table plane."""
    return float(headings(frame[None])[0])


def headings(frames: np.ndarray) -> np.ndarray:
    return np.degrees(np.arctan2(frames[:, 1, 0], frames[:, 0, 0]))


def color_rgb(name: str) -> tuple[int, int, int]:
    key = str(name).strip().lower()
    if key not in COLORS:
        raise JointLangRuntimeError(f"unknown colour '{name}'",
                                    hint="the colours are: " + ", ".join(c for c in COLORS if c != "grey"))
    return COLORS[key]


OBJECT_KEYS = {"box": {"shape", "x", "y", "w", "l", "h", "yaw", "color"},
               "cylinder": {"shape", "x", "y", "r", "h", "color"}}
OBSTACLE_KEYS = {"x", "y", "w", "l", "h", "yaw"}
CAMERA_KEYS = {"position", "target", "up", "fov", "width", "height"}
SCENE_KEYS = {"objects", "obstacles", "camera"}
MAX_SCENE_ITEMS = 256   # objects and obstacles of a scene file; 40,000 made a 2 s run take 30 s


def _load_into(ws: Workspace, data: dict, name: str, table_z: float) -> None:
    def fail(where: str, message: str, hint: str | None = None) -> JointLangError:
        return JointLangError(f"{where}: {message}" if where else message, hint=hint, filename=name)

    def unknown(table: dict, allowed: set, where: str) -> None:
        extra = sorted(set(table) - allowed)
        if extra:
            raise fail(where, f"unknown field '{extra[0]}'", hint="allowed fields: " + ", ".join(sorted(allowed)))

    def number(table: dict, key: str, where: str, default=None) -> float:
        if key not in table:
            if default is None:
                raise fail(where, f"missing field '{key}'")
            return default
        value = table[key]
        problem = sane_number(value)
        if problem is not None:
            raise fail(where, f"field '{key}' {problem}")
        return float(value)

    def vector(table: dict, key: str, where: str):
        value = table[key]
        if not isinstance(value, list) or len(value) != 3 or any(sane_number(v) for v in value):
            raise fail(where, f"field '{key}' must be 3 numbers of at most {MAX_MAGNITUDE:g} in size, got {value!r}")
        return tuple(float(v) for v in value)

    def tables(key: str) -> list:
        value = data.get(key, [])
        if not isinstance(value, list) or not all(isinstance(t, dict) for t in value):
            raise fail("", f"'{key}' must be a list of tables", hint=f"write each one as [[{key}]]")
        return value

    unknown(data, SCENE_KEYS, "")
    items = len(tables("objects")) + len(tables("obstacles"))
    if items > MAX_SCENE_ITEMS:
        raise fail("", f"the scene has {items} objects and obstacles, more than the limit of {MAX_SCENE_ITEMS}",
                   hint="every tick checks each link against each of them")

    def place(where: str, call) -> None:
        try:
            call()
        except JointLangRuntimeError as err:
            raise fail(where, err.message, hint=err.hint) from None

    for i, t in enumerate(tables("objects"), 1):
        where = f"objects[{i}]"
        shape = t.get("shape", "box")
        if shape not in OBJECT_KEYS:
            raise fail(where, f"field 'shape' must be \"box\" or \"cylinder\", got {shape!r}")
        unknown(t, OBJECT_KEYS[shape], where)
        color = t.get("color", "red")
        if not isinstance(color, str):
            raise fail(where, f"field 'color' must be a colour name, got {color!r}")
        x, y, h = number(t, "x", where), number(t, "y", where), number(t, "h", where)
        if shape == "box":
            size = (number(t, "w", where), number(t, "l", where), h)
            yaw = number(t, "yaw", where, 0.0)
        else:
            r = number(t, "r", where)
            size, yaw = (r, r, h), 0.0
        place(where, lambda: ws.place(shape, x, y, size, yaw, color_rgb(color), True, table_z))
    for i, t in enumerate(tables("obstacles"), 1):
        where = f"obstacles[{i}]"
        unknown(t, OBSTACLE_KEYS, where)
        x, y = number(t, "x", where), number(t, "y", where)
        size = (number(t, "w", where), number(t, "l", where), number(t, "h", where))
        yaw = number(t, "yaw", where, 0.0)
        place(where, lambda: ws.place("box", x, y, size, yaw, OBSTACLE_COLOR, False, table_z))
    if "camera" in data:
        cam = data["camera"]
        if not isinstance(cam, dict):
            raise fail("", "'camera' must be a table", hint="write it as [camera]")
        unknown(cam, CAMERA_KEYS, "camera")
        settings = CameraSettings()
        for key in ("position", "target", "up"):
            if key in cam:
                settings = replace(settings, **{key: vector(cam, key, "camera")})
        fov = number(cam, "fov", "camera", settings.fov)
        if not 1.0 <= fov <= 170.0:
            raise fail("camera", f"field 'fov' must be between 1 and 170 degrees, got {fov:g}")
        size = {}
        for key, default in (("width", settings.width), ("height", settings.height)):
            value = cam.get(key, default)
            if isinstance(value, bool) or not isinstance(value, int) or not 8 <= value <= 2000:
                raise fail("camera", f"field '{key}' must be a whole number of pixels from 8 to 2000, got {value!r}")
            size[key] = value
        ws.camera = replace(settings, fov=fov, **size)
