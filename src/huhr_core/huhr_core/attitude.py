"""Attitude in the paper's terms, from a REP-103 orientation, and the heading in a plane.

The IMU reports the orientation of base_link in an ENU world frame as a quaternion. The paper's
equations want roll phi, pitch theta (nose up positive, theta = theta_bar on a plane of pitch
theta_bar) and yaw psi. These are ZYX Euler angles of base_link with theta = -pitch (REP-103
pitch is nose-down positive); see huhr_core.frames.

On a vertical wall ZYX yaw is singular, so steering (19) uses the heading in the plane the robot
stands on (notes section 6): the angle of the body's forward axis, projected onto the plane,
measured from the plane's up-slope direction, counter-clockwise about the plane's outward
normal. Planes follow one another along world +x, so a plane of pitch theta_bar has
    up-slope  u = (cos theta_bar, 0, sin theta_bar),
    normal    n = (-sin theta_bar, 0, cos theta_bar),
    left      l = n x u = (0, 1, 0).
On the floor (theta_bar = 0) this heading is the ordinary yaw from +x (toward the next wall);
on a vertical wall, 0 means straight up.

A terrain turned about world z (huhr_core.terrain, ``turn``) has its travel axis at yaw ``turn``:
the orientation is first expressed in the terrain's frame, R_t = R_z(-turn) R, and everything
above holds in it (the pitch, which does not depend on the turn, included). So the heading on the
floor is measured from the axis toward the turned wall: psi_d = 0 faces it square.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from huhr_core.frames import vector_to_paper


@dataclass(frozen=True)
class Attitude:
    """Roll phi, pitch theta and yaw psi in the paper's convention, rad."""

    roll: float
    pitch: float
    yaw: float


def attitude_from_quaternion(q_xyzw: ArrayLike) -> Attitude:
    """Paper attitude (phi, theta, psi) from a base_link-in-ENU quaternion (x, y, z, w)."""
    yaw, pitch_ros, roll = Rotation.from_quat(np.asarray(q_xyzw, dtype=float)).as_euler("ZYX")
    return Attitude(roll=float(roll), pitch=float(-pitch_ros), yaw=float(yaw))


def quaternion_from_attitude(att: Attitude) -> np.ndarray:
    """Inverse of attitude_from_quaternion: a base_link-in-ENU quaternion (x, y, z, w)."""
    q_xyzw: np.ndarray = Rotation.from_euler("ZYX", [att.yaw, -att.pitch, att.roll]).as_quat()
    return q_xyzw


def plane_heading(q_xyzw: ArrayLike, plane_pitch: float) -> float:
    """Heading of the body in a plane of pitch ``plane_pitch`` (module docstring), in (-pi, pi]."""
    return _heading_of(Rotation.from_quat(np.asarray(q_xyzw, dtype=float)).apply([1.0, 0.0, 0.0]), plane_pitch)


def _heading_of(forward: np.ndarray, plane_pitch: float) -> float:
    """plane_heading from the body's forward axis in world coordinates: atan2(f . l, f . u)."""
    return math.atan2(float(forward[1]), float(forward[0]) * math.cos(plane_pitch) + float(forward[2]) * math.sin(plane_pitch))


def heading_rate(matrix: np.ndarray, omega_body: ArrayLike, plane_pitch: float) -> float:
    """d psi / dt of ``plane_heading`` for a body turning at ``omega_body`` (rad/s, base_link, as an
    IMU's angular_velocity), with ``matrix`` the world-from-body rotation: the exact derivative of
    atan2(f . l, f . u) for df/dt = omega x f; omega . n when the forward axis f lies in the plane.

    The cross product is written out over floats (the same operations as ``np.cross``, bit for
    bit, at a tenth of its cost)."""
    m = np.asarray(matrix, dtype=float)
    wx, wy, wz = (m @ np.asarray(omega_body, dtype=float)).tolist()
    fx, fy, fz = m[:, 0].tolist()
    c, s = math.cos(plane_pitch), math.sin(plane_pitch)
    fu, fl = fx * c + fz * s, fy
    dfx, dfy, dfz = wy * fz - wz * fy, wz * fx - wx * fz, wx * fy - wy * fx  # df = omega x f
    dfu, dfl = dfx * c + dfz * s, dfy
    den = fu * fu + fl * fl
    return (dfl * fu - dfu * fl) / den if den > 1e-12 else 0.0


def rotation_matrix(q_xyzw: ArrayLike) -> np.ndarray:
    """World-from-body rotation matrix of a quaternion (x, y, z, w), normalised first.

    The same numbers as ``Rotation.from_quat(q).as_matrix()`` to within 1e-15
    (test_attitude pins it); written out because one scipy ``Rotation`` costs about 30 us to
    build, a sixth of a controller tick's budget. Euler angles still come from scipy.
    """
    x, y, z, w = np.asarray(q_xyzw, dtype=float).reshape(4).tolist()
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not (norm > 0.0 and math.isfinite(norm)):
        raise ValueError(f"quaternion must be finite and non-zero, got {(x, y, z, w)!r}")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return np.array([
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
        [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
        [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
    ])


def plane_normal(plane_pitch: float) -> np.ndarray:
    """Outward unit normal (world, ENU) of a plane of pitch ``plane_pitch`` (module docstring)."""
    return np.array([-np.sin(plane_pitch), 0.0, np.cos(plane_pitch)])


@dataclass(frozen=True)
class BodyAttitude:
    """What the controller needs of the orientation, robust up to and on a vertical wall.

    pitch: theta = asin(x_b . up), nose-up positive (the paper's theta; exact at 90 deg); where a
        plane past 90 deg is in play, pi - asin(x_b . up) once the body's z axis points down
        (under an overhang), so that theta runs on continuously to 180 deg.
    roll: phi = asin(y_b . n), the lean of the body's lateral axis out of the reference plane
        (on the floor, REP-103 / paper roll for small pitch).
    heading: psi in the reference plane (``plane_heading``).
    up_body: the world's up direction in the paper body frame (for (8)).
    """

    pitch: float
    roll: float
    heading: float
    up_body: np.ndarray
    matrix: np.ndarray  # world-from-body rotation (columns: base_link x, y, z in ENU)

    def normal_in_body(self, plane_pitch: float) -> np.ndarray:
        """Outward normal of a plane in the paper body frame (column 2 of (5), from the full orientation)."""
        return vector_to_paper(self.matrix.T @ plane_normal(plane_pitch))


def body_attitude(q_xyzw: ArrayLike, reference_plane_pitch: float, turn: float = 0.0, past_vertical: bool = False) -> BodyAttitude:
    """BodyAttitude of a base_link-in-ENU quaternion, relative to the plane of the given pitch, in
    the frame of a terrain turned by ``turn`` about world z (module docstring); ``past_vertical``:
    see attitude_from_matrix."""
    m = rotation_matrix(q_xyzw)
    if turn:
        c, s = math.cos(turn), math.sin(turn)
        m = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]) @ m  # R_z(-turn) R
    return attitude_from_matrix(m, reference_plane_pitch, past_vertical)


def attitude_from_matrix(m: np.ndarray, reference_plane_pitch: float, past_vertical: bool = False) -> BodyAttitude:
    """BodyAttitude of a world-from-body rotation matrix (``rotation_matrix``), relative to the
    plane of the given pitch: a node that needs the attitude in two planes (the level pitch, then
    the plane it stands on) builds the matrix once. ``past_vertical``: a plane of pitch beyond 90
    degrees is in play (the one the robot is on, or goes to: huhr_core.mode's ``past_vertical``),
    so the pitch runs on past 90 degrees once z_b points down (BodyAttitude.pitch). Without one the
    pitch is asin(x_b . up): on a wall at a heading psi in the plane the body's small leans turn z_b
    up and down, and the continuation would jump between 90 - psi and 90 + psi degrees."""
    (m00, m01, _), (m10, _, _), (m20, m21, m22) = m.tolist()  # columns: body x, y, z in world
    c, s = math.cos(reference_plane_pitch), math.sin(reference_plane_pitch)
    pitch = math.asin(min(1.0, max(-1.0, m20)))  # x_b . up
    if past_vertical and m22 < 0.0:  # z_b . up < 0: pitched past 90 degrees (under an overhang), pi - asin(x_b . up)
        pitch = math.copysign(math.pi, pitch) - pitch
    roll = math.asin(min(1.0, max(-1.0, -m01 * s + m21 * c)))  # y_b . n with n = (-sin, 0, cos) of the reference plane
    heading = math.atan2(m10, m00 * c + m20 * s)  # _heading_of(x_b)
    return BodyAttitude(pitch, roll, heading, vector_to_paper(m[2, :].copy()), m)  # m[2] = up in base_link
