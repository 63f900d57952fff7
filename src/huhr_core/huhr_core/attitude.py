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
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation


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
    return Rotation.from_euler("ZYX", [att.yaw, -att.pitch, att.roll]).as_quat()


def plane_heading(q_xyzw: ArrayLike, plane_pitch: float) -> float:
    """Heading of the body in a plane of pitch ``plane_pitch`` (module docstring), in (-pi, pi]."""
    return _heading_of(Rotation.from_quat(np.asarray(q_xyzw, dtype=float)).apply([1.0, 0.0, 0.0]), plane_pitch)


def _heading_of(forward: np.ndarray, plane_pitch: float) -> float:
    """plane_heading from the body's forward axis in world coordinates."""
    s, c = np.sin(plane_pitch), np.cos(plane_pitch)
    up_slope = np.array([c, 0.0, s])
    left = np.array([0.0, 1.0, 0.0])
    return float(np.arctan2(forward @ left, forward @ up_slope))


def plane_normal(plane_pitch: float) -> np.ndarray:
    """Outward unit normal (world, ENU) of a plane of pitch ``plane_pitch`` (module docstring)."""
    return np.array([-np.sin(plane_pitch), 0.0, np.cos(plane_pitch)])


@dataclass(frozen=True)
class BodyAttitude:
    """What the controller needs of the orientation, robust up to and on a vertical wall.

    pitch: theta = asin(x_b . up), nose-up positive (the paper's theta; exact at 90 deg).
    roll: phi = asin(y_b . n), the lean of the body's lateral axis out of the reference plane
        (on the floor, REP-103 / paper roll for small pitch).
    heading: psi in the reference plane (``plane_heading``).
    up_body: the world's up direction in the paper body frame (for (8)).
    """

    pitch: float
    roll: float
    heading: float
    up_body: np.ndarray
    rotation: Rotation

    @cached_property
    def _inverse(self) -> Rotation:
        return self.rotation.inv()

    def normal_in_body(self, plane_pitch: float) -> np.ndarray:
        """Outward normal of a plane in the paper body frame (column 2 of (5), from the full orientation)."""
        from huhr_core.frames import vector_to_paper

        return vector_to_paper(self._inverse.apply(plane_normal(plane_pitch)))


def body_attitude(q_xyzw: ArrayLike, reference_plane_pitch: float) -> BodyAttitude:
    """BodyAttitude of a base_link-in-ENU quaternion, relative to the plane of the given pitch."""
    from huhr_core.frames import vector_to_paper

    rot = Rotation.from_quat(np.asarray(q_xyzw, dtype=float))
    m = rot.as_matrix()  # columns: body x, y, z in world
    up = np.array([0.0, 0.0, 1.0])
    pitch = float(np.arcsin(np.clip(m[:, 0] @ up, -1.0, 1.0)))
    roll = float(np.arcsin(np.clip(m[:, 1] @ plane_normal(reference_plane_pitch), -1.0, 1.0)))
    # m[:, 0] is rot.apply(x) and m[2] is rot.inv().apply(up), bit for bit, without two more scipy calls
    heading = _heading_of(m[:, 0], reference_plane_pitch)
    return BodyAttitude(pitch, roll, heading, vector_to_paper(m[2, :].copy()), rot)
