"""Collisions: the arm's links (capsules) and the held object against obstacles, other objects and the table.

A link touches a thing when a point of its axis comes within the link's radius of the thing's
solid (the axis is sampled finely: every half radius, and at least every 1/200 of the reach).
The held object touches a thing when their footprints overlap and their height intervals overlap
(resting on the table or on top of each other is not touching).  The hand coming down onto the top
of the object it is about to grip (within the grip tolerance of its top centre, seen from above)
does not collide with it; the held object never collides with the arm that holds it.

The table (the plane z = table_z) is solid only for an arm whose file sets ``table_z``: an arm
standing on a table.  The shipped planar arms are drawn in the plane z = 0 of their base and set
no table, so their links may lie in it.  A link touches the table when its capsule goes below it,
and the held object when its bottom does.  Link 1 stands on the table: its column up the base's
z axis is never checked, nor (when joint 1 is revolute, turning it about that vertical axis) the
rest of it, which keeps its height whatever the joint does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import LimitSwitchError
from jointlang_kernel.robot.arm import Arm
from jointlang_kernel.robot.workspace import COLORS, Thing, Workspace

TOUCH = 1e-9   # overlaps smaller than this are contact, not collision
TABLE = 0      # the target id of the table (things count from 1)


class CollisionError(LimitSwitchError):
    """A link or the held object hit an obstacle, another object or the table; the run stopped."""


@dataclass(frozen=True)
class Hit:
    index: int        # which pose of the batch
    what: str         # "link 2 (elbow)" or "the held object 1 (red box, z -1 to 3)"
    target: str       # what it hit: "obstacle 3 (box, z 0 to 10)", "the table"
    target_id: int    # the thing's id, or TABLE
    point: tuple[float, float, float]   # where: the link's axis point in contact, or the held object's bottom centre


def _z(value: float) -> str:
    return f"{round(float(value), 3) + 0.0:g}"


def described(thing: Thing, bottom: float | None = None) -> str:
    """How a collision names a thing: by id, colour and shape, with the heights it takes up
    ("object 2 (green box, z 0 to 0.2)"); ``bottom``: where a held one's bottom is now."""
    z0 = thing.position[2] if bottom is None else float(bottom)
    colour = next((name for name, rgb in COLORS.items() if tuple(rgb) == tuple(thing.color)), None)
    shape = f"{colour} {thing.shape}" if colour and thing.movable else thing.shape
    kind = "object" if thing.movable else "obstacle"
    return f"{kind} {thing.id} ({shape}, z {_z(z0)} to {_z(z0 + thing.height)})"


def can_collide(arm: Arm, workspace: Workspace) -> bool:
    """Whether there is anything to hit: something on the table, or a table that is solid."""
    return bool(workspace.things) or arm.stands_on_table


def _axis_points(arm: Arm, frames: np.ndarray, reach: float):
    """Sample points (N, P, 3) along every link piece, with each point's link number (P,), radius (P,)
    and whether it belongs to the part of link 1 that stands on the table (P,)."""
    radii = arm.link_radii or (0.0,) * arm.n
    points, links, radius, stand = [], [], [], []
    for i in range(arm.n):
        start, end = frames[:, i, :3, 3], frames[:, i + 1, :3, 3]
        corner = end - arm.joints[i].a * frames[:, i + 1, :3, 0]
        step = max(radii[i] / 2, reach / 200)
        for piece, (a, b) in enumerate(((start, corner), (corner, end))):
            length = float(np.linalg.norm(b - a, axis=1).max())
            if length <= 1e-12:
                continue
            count = int(math.ceil(length / step)) + 1
            s = np.linspace(0.0, 1.0, count)
            points.append(a[:, None, :] + (b - a)[:, None, :] * s[None, :, None])
            links += [i + 1] * count
            radius += [radii[i]] * count
            stand += [i == 0 and (piece == 0 or arm.joints[0].type == "revolute")] * count
    if not points:
        return np.zeros((frames.shape[0], 0, 3)), np.zeros(0, int), np.zeros(0), np.zeros(0, bool)
    return np.concatenate(points, axis=1), np.array(links), np.array(radius), np.array(stand)


def _point(p: np.ndarray) -> tuple[float, float, float]:
    return tuple(float(x) + 0.0 for x in p)


def _local(points: np.ndarray, thing: Thing) -> np.ndarray:
    """Points in the thing's frame: origin at its bottom centre, x along its width."""
    c, s = math.cos(math.radians(thing.yaw)), math.sin(math.radians(thing.yaw))
    d = points - np.array(thing.position)
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1], d[..., 2]], axis=-1)


def distance(points: np.ndarray, thing: Thing) -> np.ndarray:
    """Distance from each point to the thing's solid (0 inside)."""
    p = _local(points, thing)
    h = thing.height
    dz = np.maximum(np.maximum(-p[..., 2], p[..., 2] - h), 0.0)
    if thing.shape == "box":
        w, l, _ = thing.size
        dx = np.maximum(np.abs(p[..., 0]) - w / 2, 0.0)
        dy = np.maximum(np.abs(p[..., 1]) - l / 2, 0.0)
        return np.sqrt(dx * dx + dy * dy + dz * dz)
    dr = np.maximum(np.hypot(p[..., 0], p[..., 1]) - thing.size[0], 0.0)
    return np.hypot(dr, dz)


def _footprints_overlap(held: Thing, centres: np.ndarray, yaws: np.ndarray, other: Thing) -> np.ndarray:
    """(N,) whether the held thing at each (centre, yaw) overlaps ``other``'s footprint by more than TOUCH."""
    oc = np.array(other.position[:2])
    if held.shape == "cylinder" and other.shape == "cylinder":
        return np.hypot(*(centres[:, :2] - oc).T) < held.size[0] + other.size[0] - TOUCH
    if held.shape == "cylinder" or other.shape == "cylinder":
        circle, rect = (held, other) if held.shape == "cylinder" else (other, held)
        if held.shape == "cylinder":
            c_xy, r_xy, r_yaw = centres[:, :2], np.broadcast_to(oc, centres[:, :2].shape), np.full(len(yaws), other.yaw)
        else:
            c_xy, r_xy, r_yaw = np.broadcast_to(oc, centres[:, :2].shape), centres[:, :2], yaws
        ang = np.radians(r_yaw)
        d = c_xy - r_xy
        lx = np.cos(ang) * d[:, 0] + np.sin(ang) * d[:, 1]
        ly = -np.sin(ang) * d[:, 0] + np.cos(ang) * d[:, 1]
        w, l, _ = rect.size
        gx = np.maximum(np.abs(lx) - w / 2, 0.0)
        gy = np.maximum(np.abs(ly) - l / 2, 0.0)
        inside = (np.abs(lx) < w / 2) & (np.abs(ly) < l / 2)
        return inside | (np.hypot(gx, gy) < circle.size[0] - TOUCH)
    # two rectangles: separating axis test over the four edge directions
    a_ang, b_ang = np.radians(yaws), math.radians(other.yaw)
    a_axes = [np.stack([np.cos(a_ang), np.sin(a_ang)], 1), np.stack([-np.sin(a_ang), np.cos(a_ang)], 1)]
    b_axes = [np.broadcast_to(np.array([math.cos(b_ang), math.sin(b_ang)]), a_axes[0].shape),
              np.broadcast_to(np.array([-math.sin(b_ang), math.cos(b_ang)]), a_axes[0].shape)]
    a_half, b_half = (held.size[0] / 2, held.size[1] / 2), (other.size[0] / 2, other.size[1] / 2)
    d = oc - centres[:, :2]
    overlap = np.ones(len(yaws), dtype=bool)
    for axis in a_axes + b_axes:
        def radius(axes, half):
            return (np.abs((axes[0] * axis).sum(1)) * half[0] + np.abs((axes[1] * axis).sum(1)) * half[1])
        gap = np.abs((d * axis).sum(1)) - radius(a_axes, a_half) - radius(b_axes, b_half)
        overlap &= gap < -TOUCH
    return overlap


def first_hit(arm: Arm, frames: np.ndarray, workspace: Workspace, reach: float,
              held_pose: tuple[np.ndarray, np.ndarray] | None = None, *, ignore=frozenset()) -> Hit | None:
    """The first pose of the batch ``frames`` (N, n+1, 4, 4) at which something collides, or None.

    ``ignore``: target ids (things, or TABLE) not to report, e.g. what the arm touches already.
    """
    if not can_collide(arm, workspace):
        return None
    count = frames.shape[0]
    first = count
    found: Hit | None = None
    points, links, radius, stand = _axis_points(arm, frames, reach)

    def link_hit(touching: np.ndarray, gap: np.ndarray, target: str, target_id: int) -> None:
        nonlocal first, found
        rows = np.flatnonzero(touching.any(axis=1))
        if rows.size and rows[0] < first:
            first = int(rows[0])
            columns = np.flatnonzero(touching[first])
            link = int(links[columns[0]])
            columns = columns[links[columns] == link]
            deepest = columns[np.argmin(gap[first, columns])]
            found = Hit(first, f"link {link} ({arm.joints[link - 1].name})", target, target_id,
                        _point(points[first, deepest]))

    hands = frames[:, -1, :3, 3]
    last_link = links == arm.n
    if points.shape[1]:
        for thing in workspace.things:
            if thing.id == workspace.held or thing.id in ignore:
                continue
            gap = distance(points, thing)
            touching = np.where(radius[None, :] > 0, gap < radius[None, :] - TOUCH, gap <= 0.0)
            if thing.movable:
                # the hand coming down onto the top centre it is about to grip
                top = thing.top_centre()
                over = np.hypot(hands[:, 0] - top[0], hands[:, 1] - top[1]) <= arm.grip_tolerance
                over &= hands[:, 2] >= top[2] - arm.grip_tolerance
                touching[np.ix_(over, last_link)] = False
            link_hit(touching, gap - radius[None, :], described(thing), thing.id)
        if arm.stands_on_table and TABLE not in ignore:
            depth = points[..., 2] - radius[None, :] - arm.table_z
            link_hit((depth < -TOUCH) & ~stand[None, :], depth, "the table", TABLE)
    if held_pose is not None and workspace.held:
        held = workspace.things[workspace.held - 1]
        bottoms, yaws = held_pose

        def held_hit(hit: np.ndarray, target: str, target_id: int) -> None:
            nonlocal first, found
            rows = np.flatnonzero(hit)
            if rows.size and rows[0] < first:
                first = int(rows[0])
                found = Hit(first, f"the held {described(held, bottoms[first, 2])}", target, target_id,
                            _point(bottoms[first]))

        for thing in workspace.things:
            if thing.id == held.id or thing.id in ignore:
                continue
            low = np.maximum(bottoms[:, 2], thing.position[2])
            high = np.minimum(bottoms[:, 2] + held.height, thing.position[2] + thing.height)
            held_hit((high - low > TOUCH) & _footprints_overlap(held, bottoms, yaws, thing), described(thing), thing.id)
        if arm.stands_on_table and TABLE not in ignore:
            held_hit(bottoms[:, 2] < arm.table_z - TOUCH, "the table", TABLE)
    return found


def touching(arm: Arm, frames: np.ndarray, workspace: Workspace, reach: float,
             held_pose: tuple[np.ndarray, np.ndarray] | None = None) -> set[int]:
    """The target ids (things, TABLE) that the arm at the one pose ``frames`` (1, n+1, 4, 4) touches."""
    found: set[int] = set()
    while (hit := first_hit(arm, frames, workspace, reach, held_pose, ignore=found)) is not None:
        found.add(hit.target_id)
    return found
