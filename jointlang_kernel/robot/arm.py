"""The Denavit-Hartenberg model of an arm and its forward kinematics.

Standard DH: the link transform of joint i is Rz(theta+q)·Tz(d)·Tx(a)·Rx(alpha)
for a revolute joint and Rz(theta)·Tz(d+q)·Tx(a)·Rx(alpha) for a prismatic one.
Angles are in degrees, lengths in the arm's unit.  Frames and the hand are
computed for one pose or for a whole batch of poses at once (the recording's
hand column is filled a chunk of ticks at a time).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from jointlang_kernel.deferred import numpy as np

REVOLUTE = "revolute"
PRISMATIC = "prismatic"


@dataclass(frozen=True)
class Joint:
    """One joint: its standard DH parameters, range, acceleration limit and home value."""

    name: str
    type: str
    theta: float
    d: float
    a: float
    alpha: float
    range: tuple[float, float]
    max_accel: float
    home: float

    @property
    def revolute(self) -> bool:
        return self.type == REVOLUTE

    def unit(self, length_unit: str) -> str:
        """The unit of the joint variable: degrees, or the arm's length unit."""
        return "deg" if self.revolute else length_unit

    def transform(self, q: float) -> np.ndarray:
        """The 4x4 link transform at joint value ``q``."""
        return _dh_batch(
            np.array([self.theta + (q if self.revolute else 0.0)]),
            np.array([self.d + (0.0 if self.revolute else q)]),
            np.array([self.a]),
            np.array([self.alpha]),
        )[0]


@dataclass(frozen=True)
class Paper:
    """A sheet of paper for the pen arm: a rectangle in the base frame.

    ``origin`` is one corner, ``u`` and ``v`` the unit in-plane axes along its
    edges (``v = normal x u``), ``extent`` the (width, height) along u and v,
    ``tolerance`` how close to the plane the pen must be to leave ink.
    """

    origin: np.ndarray
    normal: np.ndarray
    u: np.ndarray
    v: np.ndarray
    extent: tuple[float, float]
    tolerance: float

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Paper):
            return NotImplemented
        return (
            all(np.array_equal(getattr(self, f), getattr(other, f)) for f in ("origin", "normal", "u", "v"))
            and self.extent == other.extent
            and self.tolerance == other.tolerance
        )

    __hash__ = None  # type: ignore[assignment]

    def coordinates(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) base-frame points -> (N, 3) paper coordinates (along u, along v, height above)."""
        rel = np.asarray(points, dtype=float) - self.origin
        return np.stack([rel @ self.u, rel @ self.v, rel @ self.normal], axis=-1)

    def contact(self, points: np.ndarray) -> np.ndarray:
        """Whether each point touches the sheet: within tolerance of the plane and inside its extent."""
        c = self.coordinates(np.atleast_2d(points))
        w, h = self.extent
        eps = 1e-9
        return (
            (np.abs(c[:, 2]) <= self.tolerance + eps)
            & (c[:, 0] >= -eps) & (c[:, 0] <= w + eps)
            & (c[:, 1] >= -eps) & (c[:, 1] <= h + eps)
        )


@dataclass(frozen=True)
class Arm:
    """A serial arm: its joints, time step, unit, optional paper, and where it was loaded from."""

    name: str
    length_unit: str
    dt: float
    joints: tuple[Joint, ...]
    paper: Paper | None = None
    source: str = ""
    description: str = field(default="", compare=False)
    table_z: float = 0.0              # height of the table plane in the base frame
    stands_on_table: bool = False     # the arm file sets table_z: its links cannot pass through that table
    grip_tolerance: float = 2.0       # how near the hand must be to an object's top centre to grip it
    link_radii: tuple[float, ...] = ()  # capsule radius of each link for collisions (empty: all 0)

    @property
    def n(self) -> int:
        return len(self.joints)

    def home(self) -> np.ndarray:
        return np.array([j.home for j in self.joints], dtype=float)

    def lower(self) -> np.ndarray:
        return np.array([j.range[0] for j in self.joints], dtype=float)

    def upper(self) -> np.ndarray:
        return np.array([j.range[1] for j in self.joints], dtype=float)

    def max_accel(self) -> np.ndarray:
        return np.array([j.max_accel for j in self.joints], dtype=float)

    def frames(self, q) -> np.ndarray:
        """(n+1, 4, 4): the base frame (identity) then the frame of each joint at pose ``q``."""
        return self.frames_batch(np.asarray(q, dtype=float)[None, :])[0]

    def hand(self, q) -> np.ndarray:
        """(3,): the origin of the last frame at pose ``q``, in the base frame."""
        return self.frames(q)[-1, :3, 3]

    def frames_batch(self, qs: np.ndarray) -> np.ndarray:
        """(N, n+1, 4, 4) frames for N poses (rows of ``qs``), vectorised over poses."""
        qs = np.asarray(qs, dtype=float)
        if qs.ndim != 2 or qs.shape[1] != self.n:
            raise ValueError(f"expected poses of shape (N, {self.n}), got {qs.shape}")
        count = qs.shape[0]
        revolute = np.array([j.revolute for j in self.joints])
        theta = np.array([j.theta for j in self.joints]) + np.where(revolute, qs, 0.0)
        d = np.array([j.d for j in self.joints]) + np.where(revolute, 0.0, qs)
        a = np.broadcast_to(np.array([j.a for j in self.joints]), qs.shape)
        alpha = np.broadcast_to(np.array([j.alpha for j in self.joints]), qs.shape)
        links = _dh_batch(theta.ravel(), d.ravel(), a.ravel(), alpha.ravel()).reshape(count, self.n, 4, 4)
        out = np.empty((count, self.n + 1, 4, 4))
        out[:, 0] = np.eye(4)
        for i in range(self.n):
            out[:, i + 1] = out[:, i] @ links[:, i]
        return out

    def hands(self, qs: np.ndarray) -> np.ndarray:
        """(N, 3) hand positions for N poses."""
        return self.frames_batch(qs)[:, -1, :3, 3]


def _dh_batch(theta_deg, d, a, alpha_deg) -> np.ndarray:
    """(N, 4, 4) standard DH transforms Rz(theta)·Tz(d)·Tx(a)·Rx(alpha)."""
    th = np.radians(theta_deg)
    al = np.radians(alpha_deg)
    ct, st = _cos(th), _sin(th)
    ca, sa = _cos(al), _sin(al)
    out = np.zeros((th.shape[0], 4, 4))
    out[:, 0, 0] = ct
    out[:, 0, 1] = -st * ca
    out[:, 0, 2] = st * sa
    out[:, 0, 3] = a * ct
    out[:, 1, 0] = st
    out[:, 1, 1] = ct * ca
    out[:, 1, 2] = -ct * sa
    out[:, 1, 3] = a * st
    out[:, 2, 1] = sa
    out[:, 2, 2] = ca
    out[:, 2, 3] = d
    out[:, 3, 3] = 1.0
    return out


def _cos(x: np.ndarray) -> np.ndarray:
    """cos with exact zeros at odd multiples of 90 degrees (so a folded planar arm lands on the axis)."""
    c = np.cos(x)
    c[np.abs(c) < 1e-15] = 0.0
    return c


def _sin(x: np.ndarray) -> np.ndarray:
    s = np.sin(x)
    s[np.abs(s) < 1e-15] = 0.0
    return s
