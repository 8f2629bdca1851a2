"""The camera over the workspace: a pinhole projection and a deterministic ray-cast renderer.

Pixel (u, v) is column u and row v, both 1-based, the centre of the pixel at whole numbers, so
[u; v; 1] ~ P·[x; y; z; 1] with P = K·[R | -R·c], K = [f 0 cu; 0 f cv; 0 0 1],
cu = (width + 1)/2, cv = (height + 1)/2, f = (height/2)/tan(fov/2).

Rendering casts one ray per pixel centre and keeps, per pixel, the nearest hit of the table, the
boxes and cylinders and the arm's links (capsules).  Each primitive is intersected only inside its
projected bounding box, with element-wise float64 arithmetic (no reductions, no matrix products
on the pixel grid), and every pixel takes an integer colour from a palette (top faces at full
colour, side faces at 4/5), so the picture is the same number for number on every machine.
"""

from __future__ import annotations

import functools
import math

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.robot.arm import Arm
from jointlang_kernel.robot.workspace import (ARM_COLOR, BACKGROUND_COLOR, TABLE_COLOR, CameraSettings, Thing,
                                              Workspace, quantised)

#: MATLAB's rgb2gray weights: the gray image is round(0.2989 R + 0.5870 G + 0.1140 B).
GRAY_WEIGHTS = (0.298936021293775, 0.587043074451121, 0.114020904255103)
DISPLAY_LINK_RADIUS = 0.02   # of the reach: how thick a link with radius 0 is drawn


def reach(arm: Arm) -> float:
    """How far the arm reaches from its base axis (the sum of its link lengths and offsets)."""
    total = sum(abs(j.a) for j in arm.joints)
    return total if total > 0 else max(1.0, sum(abs(j.d) for j in arm.joints))


class Camera:
    """One camera: its pose, intrinsics and the unit ray of every pixel centre."""

    def __init__(self, settings: CameraSettings, r: float, table_z: float) -> None:
        self.table_z = float(table_z)
        self.reach = r
        self.width, self.height = settings.width, settings.height
        half = math.radians(settings.fov) / 2
        tan_half = quantised(math.tan(half))
        target = np.array(settings.target if settings.target is not None else (0.0, 0.0, self.table_z))
        if settings.position is not None:
            position = np.array(settings.position)
        else:
            # straight above the base, high enough that the image height covers 2.2 reaches
            position = np.array([0.0, 0.0, self.table_z + quantised(1.1 * r / tan_half)])
        forward = target - position
        norm = math.sqrt(forward[0] ** 2 + forward[1] ** 2 + forward[2] ** 2)
        if norm == 0:
            raise JointLangRuntimeError("the camera's position and target are the same point")
        forward = forward / norm
        up = np.array(settings.up, dtype=float)
        up = up - (up[0] * forward[0] + up[1] * forward[1] + up[2] * forward[2]) * forward
        up_norm = math.sqrt(up[0] ** 2 + up[1] ** 2 + up[2] ** 2)
        if up_norm < 1e-9:
            raise JointLangRuntimeError("the camera's up direction is along its line of sight",
                                        hint="give an 'up' vector that is not parallel to target - position")
        down = -up / up_norm                      # image rows grow along it
        right = np.cross(down, forward)           # image columns grow along it
        self.position = position
        self.rotation = np.vstack([right, down, forward])   # world -> camera
        self.focal = quantised(self.height / 2 / tan_half)
        self.cu, self.cv = (self.width + 1) / 2, (self.height + 1) / 2
        k = np.array([[self.focal, 0, self.cu], [0, self.focal, self.cv], [0, 0, 1.0]])
        self.matrix = k @ np.hstack([self.rotation, -(self.rotation @ position)[:, None]])
        self._rays()
        self._table()

    def _rays(self) -> None:
        u = (np.arange(1, self.width + 1, dtype=float) - self.cu) / self.focal
        v = (np.arange(1, self.height + 1, dtype=float) - self.cv) / self.focal
        uu, vv = np.meshgrid(u, v)
        rx, ry, rz = self.rotation[0], self.rotation[1], self.rotation[2]
        d = [rx[i] * uu + ry[i] * vv + rz[i] for i in range(3)]
        length = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        self.rays = [c / length for c in d]       # unit directions, one (H, W) array per axis

    def project(self, points) -> np.ndarray:
        """(N, 2) pixel coordinates [u, v] of world points (N, 3)."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        h = self.matrix @ np.vstack([p.T, np.ones(len(p))])
        return (h[:2] / h[2]).T

    def pixel_to_table(self, u: float, v: float) -> np.ndarray:
        """The table point seen at pixel (u, v)."""
        if not (math.isfinite(u) and math.isfinite(v)):
            raise JointLangRuntimeError("the pixel coordinates must be finite numbers")
        d = self.rotation.T @ np.array([(u - self.cu) / self.focal, (v - self.cv) / self.focal, 1.0])
        if abs(d[2]) < 1e-12 or (self.table_z - self.position[2]) / d[2] <= 0:
            raise JointLangRuntimeError(f"pixel ({u:g}, {v:g}) does not look at the table: its ray never reaches it")
        t = (self.table_z - self.position[2]) / d[2]
        point = self.position + t * d
        point[2] = self.table_z
        return point

    # ---- rendering --------------------------------------------------------------------------
    def _window(self, corners: np.ndarray) -> tuple[slice, slice] | None:
        """The pixel rows and columns the points' projection can cover (None: off the picture)."""
        cam = (self.rotation @ (corners - self.position).T)
        if (cam[2] <= 1e-9).any():
            return slice(0, self.height), slice(0, self.width)   # partly behind the camera: test everything
        uv = self.project(corners)
        u0, u1 = int(math.floor(uv[:, 0].min())) - 2, int(math.ceil(uv[:, 0].max())) + 2
        v0, v1 = int(math.floor(uv[:, 1].min())) - 2, int(math.ceil(uv[:, 1].max())) + 2
        c0, c1 = max(0, u0 - 1), min(self.width, u1)
        r0, r1 = max(0, v0 - 1), min(self.height, v1)
        if c0 >= c1 or r0 >= r1:
            return None
        return slice(r0, r1), slice(c0, c1)

    def render(self, workspace: Workspace, arm: Arm, frames: np.ndarray) -> np.ndarray:
        """(H, W, 3) uint8 RGB picture of the table, the workspace's things and the arm at ``frames``."""
        palette = [BACKGROUND_COLOR, TABLE_COLOR]
        depth, ids = self._table_depth.copy(), self._table_ids.copy()

        def draw(window, t, face_ids) -> None:
            rows, cols = window
            zone, label = depth[rows, cols], ids[rows, cols]   # views: writing them writes the buffers
            nearer = t < zone
            zone[nearer] = t[nearer]
            label[nearer] = face_ids[nearer] if isinstance(face_ids, np.ndarray) else face_ids

        for thing in workspace.things:
            top = len(palette)
            palette += [thing.color, tuple(c * 4 // 5 for c in thing.color)]
            window = self._window(_corners(thing))
            if window is None:
                continue
            o, d = self._local(window, np.array(thing.position), thing.yaw)
            if thing.shape == "box":
                t, is_top = _box(o, d, thing.size)
            else:
                t, is_top = _cylinder(o, d, thing.size[0], thing.size[2])
            draw(window, t, np.where(is_top, top, top + 1).astype(np.int32))
        arm_id = len(palette)
        palette.append(ARM_COLOR)
        for a, b, radius in link_capsules(arm, frames):
            radius = radius if radius > 0 else DISPLAY_LINK_RADIUS * self.reach
            lo, hi = np.minimum(a, b) - radius, np.maximum(a, b) + radius
            box = np.array([[x, y, w] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for w in (lo[2], hi[2])])
            window = self._window(box)
            if window is None:
                continue
            t = self._capsule(window, a, b, radius)
            draw(window, t, arm_id)
        return np.take(np.array(palette, dtype=np.uint8), ids, axis=0)

    def _table(self) -> None:
        """The picture of the bare table (palette 1) on the background (palette 0), computed once."""
        half = 1.5 * self.reach
        z = self.table_z
        self._table_depth = np.full((self.height, self.width), np.inf)
        self._table_ids = np.zeros((self.height, self.width), dtype=np.int32)
        corners = np.array([[sx * half, sy * half, z] for sx in (-1, 1) for sy in (-1, 1)])
        window = self._window(corners)
        if window is not None:
            o, d = self._local(window, np.array([0.0, 0.0, z]), 0.0)
            t = _plane(o, d, half)
            rows, cols = window
            self._table_depth[rows, cols] = t
            self._table_ids[rows, cols] = np.where(np.isfinite(t), 1, 0)

    def _local(self, window, origin: np.ndarray, yaw: float):
        """The camera's position and the window's rays in a frame at ``origin`` turned by ``yaw`` degrees."""
        rows, cols = window
        c, s = quantised(math.cos(math.radians(yaw))), quantised(math.sin(math.radians(yaw)))
        dx, dy, dz = (r[rows, cols] for r in self.rays)
        ox, oy, oz = (self.position - origin).tolist()
        return (c * ox + s * oy, -s * ox + c * oy, oz), (c * dx + s * dy, -s * dx + c * dy, dz)

    def _capsule(self, window, a: np.ndarray, b: np.ndarray, radius: float) -> np.ndarray:
        rows, cols = window
        dx, dy, dz = (r[rows, cols] for r in self.rays)
        ba = (b - a).tolist()
        oa = (self.position - a).tolist()
        ob = (self.position - b).tolist()
        baba = ba[0] * ba[0] + ba[1] * ba[1] + ba[2] * ba[2]
        baoa = ba[0] * oa[0] + ba[1] * oa[1] + ba[2] * oa[2]
        oaoa = oa[0] * oa[0] + oa[1] * oa[1] + oa[2] * oa[2]
        bard = ba[0] * dx + ba[1] * dy + ba[2] * dz
        rdoa = dx * oa[0] + dy * oa[1] + dz * oa[2]
        t = np.full(dx.shape, np.inf)
        with np.errstate(all="ignore"):
            if baba > 0:
                qa = baba - bard * bard
                qb = baba * rdoa - baoa * bard
                qc = baba * oaoa - baoa * baoa - radius * radius * baba
                h = qb * qb - qa * qc
                side = (-qb - np.sqrt(h)) / qa
                y = baoa + side * bard
                ok = (h >= 0) & (qa > 0) & (y > 0) & (y < baba) & (side > 0)
                t[ok] = side[ok]
            for oc in (oa, ob):   # the two end spheres
                b2 = dx * oc[0] + dy * oc[1] + dz * oc[2]
                c2 = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - radius * radius
                h2 = b2 * b2 - c2
                hit = -b2 - np.sqrt(h2)
                ok = (h2 >= 0) & (hit > 0) & (hit < t)
                t[ok] = hit[ok]
        return t


def _slab(o: float, d: np.ndarray, lo: float, hi: float):
    """Entry and exit ray parameters of the slab lo <= o + t·d <= hi."""
    with np.errstate(all="ignore"):
        t1, t2 = (lo - o) / d, (hi - o) / d
    enter, leave = np.minimum(t1, t2), np.maximum(t1, t2)
    flat = d == 0
    if flat.any():
        inside = lo <= o <= hi
        enter[flat] = -np.inf if inside else np.inf
        leave[flat] = np.inf if inside else -np.inf
    return enter, leave


def _plane(o, d, half: float) -> np.ndarray:
    """Hits of the table square |x|, |y| <= half at local z = 0."""
    with np.errstate(all="ignore"):
        t = -o[2] / d[2]
    x, y = o[0] + t * d[0], o[1] + t * d[1]
    ok = (t > 0) & (np.abs(x) <= half) & (np.abs(y) <= half)
    return np.where(ok, t, np.inf)


def _box(o, d, size):
    w, l, h = size
    ex, lx = _slab(o[0], d[0], -w / 2, w / 2)
    ey, ly = _slab(o[1], d[1], -l / 2, l / 2)
    ez, lz = _slab(o[2], d[2], 0.0, h)
    enter = np.maximum(np.maximum(ex, ey), ez)
    leave = np.minimum(np.minimum(lx, ly), lz)
    ok = (enter <= leave) & (enter > 0)
    return np.where(ok, enter, np.inf), ez >= np.maximum(ex, ey)


def _cylinder(o, d, r: float, h: float):
    qa = d[0] * d[0] + d[1] * d[1]
    qb = o[0] * d[0] + o[1] * d[1]
    qc = o[0] * o[0] + o[1] * o[1] - r * r
    with np.errstate(all="ignore"):
        disc = qb * qb - qa * qc
        root = np.sqrt(disc)
        es, ls = (-qb - root) / qa, (-qb + root) / qa
    vertical = qa == 0
    if vertical.any():
        es[vertical] = -np.inf if qc <= 0 else np.inf
        ls[vertical] = np.inf if qc <= 0 else -np.inf
    miss = ~(disc >= 0) & ~vertical
    es[miss], ls[miss] = np.inf, -np.inf
    ez, lz = _slab(o[2], d[2], 0.0, h)
    enter, leave = np.maximum(es, ez), np.minimum(ls, lz)
    ok = (enter <= leave) & (enter > 0)
    return np.where(ok, enter, np.inf), ez >= es


def _corners(thing: Thing) -> np.ndarray:
    x, y, z = thing.position
    w, l, h = thing.size
    if thing.shape == "cylinder":
        w = l = 2 * w
    c, s = math.cos(math.radians(thing.yaw)), math.sin(math.radians(thing.yaw))
    pts = []
    for sx in (-0.5, 0.5):
        for sy in (-0.5, 0.5):
            for sz in (0.0, h):
                px, py = sx * w, sy * l
                pts.append([x + c * px - s * py, y + s * px + c * py, z + sz])
    return np.array(pts)


def link_capsules(arm: Arm, frames: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """The arm's links as capsule axes: link i runs from frame i-1 along its z by d (the joint's offset,
    plus q for a prismatic joint), then along x by a to frame i; each piece with the link's radius."""
    radii = arm.link_radii or (0.0,) * arm.n
    pieces = []
    for i in range(arm.n):
        start, end = frames[i][:3, 3], frames[i + 1][:3, 3]
        # the corner between the d and the a part: frame i's origin moved back along its x by a
        corner = end - arm.joints[i].a * frames[i + 1][:3, 0]
        for a, b in ((start, corner), (corner, end)):
            if float(np.abs(b - a).max()) > 1e-12:
                pieces.append((a.copy(), b.copy(), float(radii[i])))
    return pieces


def camera_for(settings: CameraSettings, arm: Arm) -> Camera:
    """The camera of these settings over this arm (its rays are computed once per setting)."""
    return _camera(settings, reach(arm), float(arm.table_z))


def camera_of(workspace: Workspace, arm: Arm) -> Camera:
    """The workspace's camera over this arm (the one the picture, the 3D view and the page show)."""
    return camera_for(workspace.camera, arm)


def picture_now(workspace: Workspace, arm: Arm, q) -> np.ndarray:
    """What the camera sees now: the table, the things and the arm at pose ``q``, (rows, cols, 3) uint8."""
    return camera_of(workspace, arm).render(workspace, arm, arm.frames(q))


@functools.lru_cache(maxsize=8)
def _camera(settings: CameraSettings, r: float, table_z: float) -> Camera:
    return Camera(settings, r, table_z)


def gray(rgb: np.ndarray) -> np.ndarray:
    """MATLAB's rgb2gray of a uint8 picture, as a float64 matrix of whole numbers 0-255."""
    r, g, b = (rgb[..., i].astype(np.int64) for i in range(3))
    # exact integer arithmetic: the weights scaled by 10^15 and rounded half up
    wr, wg, wb = (round(w * 10 ** 15) for w in GRAY_WEIGHTS)
    total = r * wr + g * wg + b * wb
    return ((total + 5 * 10 ** 14) // 10 ** 15).astype(float)
