"""The one conversion between the dynamics core's frames and REP 103 (ROS-free).

Core frame (Corke's, as in the paper): world x, y, z down (NED-like);
body x forward, y right, z down (FRD). Interface frame (REP 103): world ENU,
z up; body FLU (x forward, y left, z up).

Both the world and the body frame of the interface are the core's rotated by
pi about x, R_x(pi) = diag(1, -1, -1), so

- positions, velocities, accelerations, body rates, forces, torques:
  (x, y, z) -> (x, -y, -z)   (an involution: the inverse is the same map);
- attitude: R_enu = R_x(pi) R_core R_x(pi), and for ZYX Euler angles
  R_x(pi) R_z(psi) R_y(theta) R_x(phi) R_x(pi) = R_z(-psi) R_y(-theta) R_x(phi),
  so (phi, theta, psi) -> (phi, -theta, -psi) (also an involution).

Rotor order is Corke's: 1 front (+x), 2 on core +y (FLU right), 3 back,
4 on core -y (FLU left).

Scalar math only (``math``), so that the simulation step stays numpy-free.
Quaternions are (x, y, z, w) as in ``geometry_msgs/Quaternion``.
"""

from __future__ import annotations

import math
from typing import Sequence, Tuple

__all__ = [
    "rotate_world_to_body",
    "vector_core_to_enu", "vector_enu_to_core",
    "euler_core_to_enu", "euler_enu_to_core",
    "quaternion_from_euler_zyx", "euler_zyx_from_quaternion",
    "orientation_enu_xyzw_from_core_euler", "core_euler_from_orientation_enu_xyzw",
]

Vec3 = Tuple[float, float, float]
Quat = Tuple[float, float, float, float]


def vector_core_to_enu(v: Sequence[float]) -> Vec3:
    """Core (z-down world or FRD body) 3-vector -> ENU world or FLU body 3-vector."""
    return (float(v[0]), -float(v[1]), -float(v[2]))


def vector_enu_to_core(v: Sequence[float]) -> Vec3:
    """ENU world or FLU body 3-vector -> core (z-down world or FRD body) 3-vector."""
    return (float(v[0]), -float(v[1]), -float(v[2]))


def euler_core_to_enu(phi: float, theta: float, psi: float) -> Vec3:
    """Core ZYX Euler angles [rad] -> REP 103 (ENU/FLU) roll, pitch, yaw [rad]."""
    return (phi, -theta, -psi)


def euler_enu_to_core(roll: float, pitch: float, yaw: float) -> Vec3:
    """REP 103 roll, pitch, yaw [rad] -> core ZYX Euler angles (phi, theta, psi) [rad]."""
    return (roll, -pitch, -yaw)


def quaternion_from_euler_zyx(roll: float, pitch: float, yaw: float) -> Quat:
    """Unit quaternion (x, y, z, w) of R = R_z(yaw) R_y(pitch) R_x(roll), angles in rad."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def euler_zyx_from_quaternion(q: Sequence[float]) -> Vec3:
    """ZYX (roll, pitch, yaw) [rad] of a quaternion (x, y, z, w); normalised first.

    Pitch is in [-pi/2, pi/2]; at pitch = +-pi/2 roll and yaw are not unique.
    Raises ValueError for a zero or non-finite quaternion.
    """
    x, y, z, w = (float(c) for c in q)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not (math.isfinite(n) and n > 0.0):
        raise ValueError(f"quaternion {tuple(q)!r} has no orientation (norm {n!r})")
    x, y, z, w = x / n, y / n, z / n, w / n
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = max(-1.0, min(1.0, 2.0 * (w * y - z * x)))
    pitch = math.asin(s)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return (roll, pitch, yaw)


def orientation_enu_xyzw_from_core_euler(phi: float, theta: float, psi: float) -> Quat:
    """Orientation of the FLU body in the ENU world, quaternion (x, y, z, w),
    from the core's ZYX Euler angles (phi, theta, psi) [rad]."""
    return quaternion_from_euler_zyx(phi, -theta, -psi)


def core_euler_from_orientation_enu_xyzw(q: Sequence[float]) -> Vec3:
    """Core ZYX Euler angles (phi, theta, psi) [rad] from an ENU/FLU quaternion (x, y, z, w)."""
    roll, pitch, yaw = euler_zyx_from_quaternion(q)
    return (roll, -pitch, -yaw)


def rotate_world_to_body(v: Sequence[float], q: Sequence[float]) -> Vec3:
    """Express world vector ``v`` in the body frame of unit quaternion ``q`` = (x, y, z, w).

    v_body = R(q)^T v, computed as the rotation by the conjugate quaternion.
    """
    x, y, z, w = q
    vx, vy, vz = v
    tx = 2.0 * (-y * vz + z * vy)  # t = 2 (q* x v) with q* = (-x, -y, -z)
    ty = 2.0 * (-z * vx + x * vz)
    tz = 2.0 * (-x * vy + y * vx)
    return (vx + w * tx + (-y * tz + z * ty),
            vy + w * ty + (-z * tx + x * tz),
            vz + w * tz + (-x * ty + y * tx))
