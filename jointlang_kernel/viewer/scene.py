"""The 3D scene of an arm, built from its DH model with meshcat's ordinary API.

Layout (every path under :data:`ROOT`, whose transform scales the arm's length
unit so the whole arm fits in about one meshcat unit):

* ``frame{i}`` -- one node per DH frame (``frame0`` is the base frame); its
  transform is exactly ``arm.frames(q)[i]``, so a pose update is ``n`` transforms
  and nothing else.
* ``base`` -- a pedestal under the base frame; ``floor`` hints where the arm stands.
* ``frame{i-1}/joint{i}`` -- joint *i* on its axis (the z axis of frame i-1): a
  cylinder for a revolute joint, a sleeve box for a prismatic one.
* ``frame{i}/link{i}/a`` and ``.../d`` -- the link solid from frame i-1 to frame i
  along the DH common normal (``a``) and the previous z axis (``d``).  Both are
  rigid in frame i, so they move only through ``frame{i}``'s transform.
* ``frame{i}/ram{i}`` -- the sliding box of a prismatic joint, also rigid in frame i.
* ``frame{n}/hand`` -- the hand marker; ``frame{i}/axes`` -- optional frame axes.
* ``paper`` -- the sheet of the pen arm, in the base frame.
* ``trace`` -- trace dots (see :mod:`.trace`).
* ``workspace`` -- the table (``workspace/table``), each object and obstacle
  (``workspace/thing{id}``, moved by its transform alone, so the held one follows the
  hand with one transform per frame) and the camera with its field of view
  (``workspace/camera``); see :class:`WorkspaceScene`.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass

import numpy as np
import umsgpack
from meshcat import geometry as g

ROOT = "/meshcat/jointlang"

_NAMESPACE = uuid.UUID("5b1c1f0e-6f3a-4d1e-9c53-2f6a8d4f7a10")

LINK_COLORS = (0xF28C28, 0xE0662A, 0xF2B134, 0xD9542B, 0xF0A04B, 0xC9482A)
JOINT_COLOR = 0x3A3F4B
SLEEVE_COLOR = 0x7A8290
BASE_COLOR = 0x5C6370
HAND_COLOR = 0xD7263D
PAPER_COLOR = 0xFAFAF5
HAND_OPACITY = 0.3  # the hand and the joint at it are see-through: what they hold or draw stays in sight
CAMERA_FOV = 75.0   # degrees: meshcat's default camera
REACH_SAMPLES = 4096


def path_of(*parts: str) -> str:
    """The meshcat path of a scene node (``path_of("frame1", "link1")``)."""
    return "/".join((ROOT, *parts))


def frame_path(i: int) -> str:
    return path_of(f"frame{i}")


class PackedTransform:
    """A ``set_transform`` command whose matrix travels as float32 (half of meshcat's float64 list).

    The viewer's msgpack decoder turns extension type 0x17 into a ``Float32Array``,
    which ``Matrix4.fromArray`` reads like a list (column-major, as meshcat sends).
    """

    __slots__ = ("path", "matrix")

    def __init__(self, path: str, matrix: np.ndarray) -> None:
        self.path = path
        self.matrix = matrix

    def lower(self) -> dict:
        data = np.asarray(self.matrix, dtype=np.float32).T.tobytes()
        return {"type": "set_transform", "path": self.path, "matrix": umsgpack.Ext(0x17, data)}


class SetProperty:
    """A ``set_property`` command on an absolute path."""

    __slots__ = ("path", "key", "value")

    def __init__(self, path: str, key: str, value) -> None:
        self.path, self.key, self.value = path, key, value

    def lower(self) -> dict:
        return {"type": "set_property", "path": self.path, "property": self.key, "value": self.value}


class SetObject:
    """A ``set_object`` command on an absolute path (objects get uuids derived from the path)."""

    __slots__ = ("path", "object")

    def __init__(self, path: str, obj: g.Object) -> None:
        self.path, self.object = path, obj
        obj.uuid = str(uuid.uuid5(_NAMESPACE, path + "#object"))
        obj.geometry.uuid = str(uuid.uuid5(_NAMESPACE, path + "#geometry"))
        obj.material.uuid = str(uuid.uuid5(_NAMESPACE, path + "#material"))

    def lower(self) -> dict:
        return {"type": "set_object", "path": self.path, "object": self.object.lower()}


class Delete:
    __slots__ = ("path",)

    def __init__(self, path: str) -> None:
        self.path = path

    def lower(self) -> dict:
        return {"type": "delete", "path": self.path}


def translation(p) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = p
    return m


def rot_x(deg: float) -> np.ndarray:
    r = np.radians(deg)
    c, s = np.cos(r), np.sin(r)
    m = np.eye(4)
    m[1:3, 1:3] = [[c, -s], [s, c]]
    return m


def segment_transform(start, end) -> np.ndarray:
    """A transform putting a box centred on the origin with its z extent along start->end."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    axis = end - start
    length = float(np.linalg.norm(axis))
    z = axis / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2] = x, y, z
    m[:3, 3] = (start + end) / 2
    return m


def arm_size(arm) -> float:
    """A length that the arm's reach does not exceed (the scene's unit of size)."""
    size = 0.0
    for j in arm.joints:
        size += abs(j.a) + abs(j.d)
        if j.type == "prismatic":
            size += max(abs(j.range[0]), abs(j.range[1]))
    if arm.paper is not None:
        w, h = arm.paper.extent
        far = np.linalg.norm(np.asarray(arm.paper.origin)) + w + h
        size = max(size, 0.5 * far)
    return size if size > 1e-9 else 1.0


def _reach_poses(arm) -> np.ndarray:
    """Poses that span the joint ranges: a grid through each range's ends (and 0 where it lies
    inside, where a planar arm stretches out), then a seeded sample of the rest."""
    per_joint = max(2, int(REACH_SAMPLES ** (1.0 / max(arm.n, 1))))
    axes = []
    for j in arm.joints:
        values = np.linspace(j.range[0], j.range[1], per_joint)
        if j.range[0] < 0.0 < j.range[1]:
            values = np.append(values, 0.0)
        axes.append(values)
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, arm.n)[:REACH_SAMPLES]
    sample = np.random.default_rng(0).uniform(arm.lower(), arm.upper(), size=(REACH_SAMPLES, arm.n))
    return np.vstack([grid, sample])


_last_reach: tuple[object, tuple[float, float, float]] | None = None


def arm_reach(arm) -> tuple[float, float, float]:
    """(the farthest any joint or link end gets from the base's z axis, its lowest z, its highest z):
    the arm's work area, which the camera and the stored picture frame.  Kept for the arm asked
    last: an arm is frozen, and its frames at a few thousand poses are most of a first %view's
    scene and picture."""
    global _last_reach
    if _last_reach is None or _last_reach[0] is not arm:
        _last_reach = (arm, _reach_of(arm))
    return _last_reach[1]


def _reach_of(arm) -> tuple[float, float, float]:
    poses = _reach_poses(arm)
    frames = arm.frames_batch(poses)
    origins = frames[:, :, :3, 3]
    revolute = np.array([j.revolute for j in arm.joints])
    d = np.array([j.d for j in arm.joints]) + np.where(revolute, 0.0, poses)
    bends = origins[:, :-1] + d[:, :, None] * frames[:, :-1, :3, 2]
    points = np.concatenate([origins, bends], axis=1).reshape(-1, 3)
    return float(np.hypot(points[:, 0], points[:, 1]).max()), float(points[:, 2].min()), float(points[:, 2].max())


@dataclass(frozen=True)
class SceneOptions:
    """What to draw besides the arm itself."""

    axes: bool = False


class ArmScene:
    """The objects and per-pose transforms of one arm (see the module docstring for the layout)."""

    def __init__(self, arm, options: SceneOptions = SceneOptions()) -> None:
        self.arm = arm
        self.options = options
        self.size = arm_size(arm)
        self.scale = 1.0 / self.size
        self.thickness = 0.05 * self.size

    # -- the whole scene -------------------------------------------------------------
    def commands(self) -> list:
        """Every command that builds the scene in a fresh viewer (before any pose)."""
        arm, w = self.arm, self.thickness
        out: list = [Delete(ROOT)]
        camera, centre = self._camera()
        root = np.diag([self.scale] * 3 + [1.0])
        root[:3, 3] = -centre  # meshcat's orbit controls look at the world's origin: the work area's centre
        out.append(PackedTransform(ROOT, root))
        out += camera
        home_frames = arm.frames(arm.home())
        out.append(PackedTransform(frame_path(0), home_frames[0]))
        # the pedestal under the base frame
        base_h = 0.12 * self.size
        out.append(SetObject(path_of("frame0", "base"), g.Mesh(
            g.Cylinder(base_h, radius=2.2 * w), g.MeshLambertMaterial(color=BASE_COLOR))))
        out.append(PackedTransform(path_of("frame0", "base"), translation([0, 0, -base_h / 2 - 1.3 * w]) @ rot_x(90)))
        for i, joint in enumerate(arm.joints, start=1):
            out += self._joint(i, joint)
            out += self._link(i, joint)
        n = arm.n
        out.append(SetObject(path_of(f"frame{n}", "hand"), g.Mesh(
            g.Sphere(0.75 * w), g.MeshLambertMaterial(color=HAND_COLOR, opacity=HAND_OPACITY, transparent=True))))
        for i in range(n + 1):
            out.append(SetObject(path_of(f"frame{i}", "axes"), g.triad(0.22 * self.size)))
            out.append(SetProperty(path_of(f"frame{i}", "axes"), "visible", bool(self.options.axes)))
        if arm.paper is not None:
            out += self._paper(arm.paper)
        return out

    def _camera(self) -> tuple[list, np.ndarray]:
        """(the camera's commands, the work area's centre in scaled units): look at the work area --
        the sheet of a pen arm, else the arm's reach -- from the front, above and a little to the
        side, near enough that it fills the view."""
        eye = np.array([0.25, -0.9, 1.0])
        if self.arm.paper is not None:
            # the sheet and the base: looked at steeply, so the arm above the sheet hides little of it
            paper = self.arm.paper
            w, h = paper.extent
            o, u, v = (np.asarray(x, dtype=float) for x in (paper.origin, paper.u, paper.v))
            work = np.array([o, o + w * u, o + w * u + h * v, o + h * v, np.zeros(3)])
            eye = np.array([0.2, -0.55, 1.0])
        else:
            radius, low, high = arm_reach(self.arm)
            work = np.array([[-radius, -radius, low], [radius, radius, high]])
        work = work * self.scale
        centre = (work.min(axis=0) + work.max(axis=0)) / 2
        half = max(0.5 * float(np.linalg.norm(np.ptp(work, axis=0))), 0.05)
        # meshcat's camera sits under /Cameras/default/rotated, a frame turned so that
        # its y axis is the world's z: world (x, y, z) is rotated (x, z, -y).
        eye *= 1.05 * half / np.tan(np.radians(CAMERA_FOV / 2)) / np.linalg.norm(eye)
        return [
            PackedTransform("/Cameras/default", np.eye(4)),
            SetProperty("/Cameras/default/rotated/<object>", "position", [float(eye[0]), float(eye[2]), float(-eye[1])]),
            SetProperty("/Axes", "visible", False),
            PackedTransform("/Grid", translation([0, 0, self._floor() - centre[2]])),
        ], centre

    def _floor(self) -> float:
        lowest = -0.12 * self.size - 1.3 * self.thickness
        if self.arm.paper is not None:
            lowest = min(lowest, float(np.asarray(self.arm.paper.origin)[2]) - 0.02 * self.size)
        return lowest * self.scale

    def _joint(self, i: int, joint) -> list:
        w = self.thickness
        node = path_of(f"frame{i-1}", f"joint{i}")
        if joint.type == "prismatic":
            lo, hi = joint.d + joint.range[0], joint.d + joint.range[1]
            length = max(hi - lo, 1e-6 * self.size)
            m = g.Mesh(g.Box([1.7 * w, 1.7 * w, length]),
                       g.MeshLambertMaterial(color=SLEEVE_COLOR, opacity=0.45, transparent=True))
            return [SetObject(node, m), PackedTransform(node, rot_z_deg(joint.theta) @ translation([0, 0, (lo + hi) / 2]))]
        material = (g.MeshLambertMaterial(color=JOINT_COLOR, opacity=HAND_OPACITY, transparent=True)
                    if i == self.arm.n else g.MeshLambertMaterial(color=JOINT_COLOR))
        m = g.Mesh(g.Cylinder(2.6 * w, radius=1.05 * w), material)
        return [SetObject(node, m), PackedTransform(node, rot_x(90))]

    def _link(self, i: int, joint) -> list:
        """The solid from frame i-1 to frame i, rigid in frame i (see the module docstring)."""
        w, out = self.thickness, []
        color = LINK_COLORS[(i - 1) % len(LINK_COLORS)]
        # in frame i: the end of the common normal is the origin, its start q_pt = (-a, 0, 0),
        # and frame i-1's origin lies a distance d back along frame i-1's z axis from q_pt.
        q_pt = np.array([-joint.a, 0.0, 0.0])
        z_prev = rot_x(-joint.alpha)[:3, 2]
        if abs(joint.a) > 1e-9:
            node = path_of(f"frame{i}", f"link{i}", "a")
            out.append(SetObject(node, g.Mesh(g.Box([w, w, abs(joint.a)]), g.MeshLambertMaterial(color=color))))
            out.append(PackedTransform(node, segment_transform(q_pt, [0.0, 0.0, 0.0])))
        if joint.type == "prismatic":
            lo, hi = joint.range
            stroke = max(abs(joint.d + hi), abs(joint.d + lo), 1e-6 * self.size)
            node = path_of(f"frame{i}", f"ram{i}")
            material = (g.MeshLambertMaterial(color=color, opacity=HAND_OPACITY, transparent=True)
                        if i == self.arm.n else g.MeshLambertMaterial(color=color))  # the pen: its tip's ink shows
            out.append(SetObject(node, g.Mesh(g.Box([w, w, stroke]), material)))
            out.append(PackedTransform(node, segment_transform(q_pt, q_pt - stroke * z_prev)))
        elif abs(joint.d) > 1e-9:
            node = path_of(f"frame{i}", f"link{i}", "d")
            out.append(SetObject(node, g.Mesh(g.Box([w, w, abs(joint.d)]), g.MeshLambertMaterial(color=color))))
            out.append(PackedTransform(node, segment_transform(q_pt - joint.d * z_prev, q_pt)))
        return out

    def _paper(self, paper) -> list:
        w, h = paper.extent
        thick = 0.004 * self.size
        m = np.eye(4)
        m[:3, 0], m[:3, 1], m[:3, 2] = paper.u, paper.v, paper.normal
        centre = np.asarray(paper.origin) + 0.5 * w * np.asarray(paper.u) + 0.5 * h * np.asarray(paper.v)
        m[:3, 3] = centre - 0.5 * thick * np.asarray(paper.normal)
        node = path_of("frame0", "paper")
        return [
            SetObject(node, g.Mesh(g.Box([w, h, thick]), g.MeshLambertMaterial(color=PAPER_COLOR))),
            PackedTransform(node, m),
        ]

    # -- poses ------------------------------------------------------------------------
    def pose_commands(self, q) -> list[PackedTransform]:
        """The transforms that put the arm in pose ``q`` (frames 1..n; frame 0 never moves)."""
        frames = self.arm.frames(q)
        return [PackedTransform(frame_path(i), frames[i]) for i in range(1, len(frames))]

    def axes_commands(self, visible: bool) -> list[SetProperty]:
        return [SetProperty(path_of(f"frame{i}", "axes"), "visible", bool(visible)) for i in range(self.arm.n + 1)]


def rot_z_deg(deg: float) -> np.ndarray:
    r = np.radians(deg)
    c, s = np.cos(r), np.sin(r)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    return m


TABLE_COLOR = 0xC8C8C8
CAMERA_COLOR = 0x2B6CB0


def thing_transform(position, yaw: float, height: float) -> np.ndarray:
    """The transform of a thing's solid (centred on its origin) standing at ``position``, turned by ``yaw``."""
    return translation([position[0], position[1], position[2] + height / 2]) @ rot_z_deg(yaw)


class WorkspaceScene:
    """The table, the things on it and the camera's field of view, in the base frame.

    ``camera`` is the workspace camera (``robot/camera.py``): its position and the table points
    seen at the picture's corners draw the frustum.
    """

    def __init__(self, arm_scene: ArmScene, workspace, camera) -> None:
        self.arm_scene = arm_scene
        self.workspace = workspace
        self.camera = camera

    def commands(self) -> list:
        """Everything under ``workspace`` from scratch."""
        out: list = [Delete(path_of("workspace"))]
        cam = self.camera
        half = 1.5 * cam.reach
        thick = 0.01 * cam.reach
        out.append(SetObject(path_of("workspace", "table"), g.Mesh(
            g.Box([2 * half, 2 * half, thick]), g.MeshLambertMaterial(color=TABLE_COLOR, opacity=0.6, transparent=True))))
        out.append(PackedTransform(path_of("workspace", "table"), translation([0.0, 0.0, cam.table_z - thick / 2])))
        for thing in self.workspace.things:
            out += self.thing_commands(thing)
        eye = cam.position
        corners = []
        for u, v in ((0.5, 0.5), (cam.width + 0.5, 0.5), (cam.width + 0.5, cam.height + 0.5), (0.5, cam.height + 0.5)):
            ray = cam.rotation.T @ np.array([(u - cam.cu) / cam.focal, (v - cam.cv) / cam.focal, 1.0])
            to_table = (cam.table_z - eye[2]) / ray[2] if ray[2] < 0 else np.inf
            # a corner ray that misses the table (an oblique camera's horizon) is drawn 3 reaches long
            corners.append(eye + min(to_table, 3 * cam.reach / np.linalg.norm(ray)) * ray)
        points = []
        for i, corner in enumerate(corners):
            points += [eye, corner, corner, corners[(i + 1) % 4]]
        vertices = np.array(points, dtype=np.float32).T
        out.append(SetObject(path_of("workspace", "camera"), g.LineSegments(
            g.PointsGeometry(vertices), g.LineBasicMaterial(color=CAMERA_COLOR))))
        out.append(PackedTransform(path_of("workspace", "camera"), np.eye(4)))
        return out

    def thing_commands(self, thing) -> list:
        """The solid of one thing (colour and shape) and its transform."""
        color = (thing.color[0] << 16) | (thing.color[1] << 8) | thing.color[2]
        w, l, h = thing.size
        node = path_of("workspace", f"thing{thing.id}")
        if thing.shape == "cylinder":
            # meshcat's cylinder stands along its y axis: turned onto z inside a child node
            return [SetObject(path_of("workspace", f"thing{thing.id}", "solid"), g.Mesh(
                        g.Cylinder(h, radius=w), g.MeshLambertMaterial(color=color))),
                    PackedTransform(path_of("workspace", f"thing{thing.id}", "solid"), rot_x(90)),
                    PackedTransform(node, thing_transform(thing.position, thing.yaw, h))]
        return [SetObject(path_of("workspace", f"thing{thing.id}", "solid"), g.Mesh(
                    g.Box([w, l, h]), g.MeshLambertMaterial(color=color))),
                PackedTransform(node, thing_transform(thing.position, thing.yaw, h))]

    def pose_commands(self, positions) -> list[PackedTransform]:
        """Transforms of every thing from rows (x, y, z, yaw), by id (NaN rows: not yet placed)."""
        out = []
        for thing, row in zip(self.workspace.things, np.asarray(positions, dtype=float)):
            if np.isfinite(row).all():
                out.append(PackedTransform(path_of("workspace", f"thing{thing.id}"),
                                           thing_transform(row[:3], float(row[3]), thing.height)))
        return out
