"""Rigid transforms as immutable data, and the conversions between KnowRob's 4x4 ``RotationMatrix3D``
poses and PyBullet's (position, quaternion) pairs. Quaternions are (x, y, z, w), as PyBullet has them."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
"""A vector or matrix of floats: positions, rotation matrices, Jacobians, joint vectors."""

Vector3 = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]


@dataclass(frozen=True)
class Pose:
    """A pose in the world frame: metres and an (x, y, z, w) unit quaternion."""

    position: Vector3
    orientation: Quaternion = (0.0, 0.0, 0.0, 1.0)

    @property
    def yaw(self) -> float:
        x, y, z, w = self.orientation
        return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))

    def matrix(self) -> FloatArray:
        m = np.eye(4)
        m[:3, :3] = rotation_from_quaternion(self.orientation)
        m[:3, 3] = self.position
        return m

    @classmethod
    def from_matrix(cls, m: npt.ArrayLike) -> Pose:
        a = np.asarray(m, dtype=float)
        x, y, z = (float(v) for v in a[:3, 3])
        return cls((x, y, z), quaternion_from_rotation(a[:3, :3]))


def rotation_from_quaternion(q: Sequence[float]) -> FloatArray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def quaternion_from_rotation(rotation: npt.ArrayLike) -> Quaternion:
    """Shepperd's method; re-orthonormalises first because hand-written maps round their matrices."""
    u, _, vt = np.linalg.svd(np.asarray(rotation, dtype=float))
    r = u @ vt
    if np.linalg.det(r) < 0:
        r = u @ np.diag([1.0, 1.0, -1.0]) @ vt
    t = np.trace(r)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = ((r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s)
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
        q = (0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s)
    elif r[1, 1] > r[2, 2]:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
        q = ((r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s)
    else:
        s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
        q = ((r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s, (r[1, 0] - r[0, 1]) / s)
    n = math.sqrt(sum(c * c for c in q))
    qx, qy, qz, qw = (float(c / n) for c in q)
    return qx, qy, qz, qw


def wrap_angle(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi
