"""The kinematic description of HUHR from a Params: hip joints and sensor frames in base_link.

Nothing here is a number of its own: positions and directions come from huhr_core.geometry
(converted to REP-103 by huhr_core.frames), and the layout agrees with the MJCF of
huhr_sim_bridge.mjcf, which the tests check:

- hip joint ``hip_i`` (i = 1..6): parent ``base_link``, child ``leg_i``, at the hip position,
  about base_link +y (the MJCF's hinge axis);
- frames ``imu`` (at the origin, base_link's axes), ``range_sensor`` (at the origin, z forward),
  ``depth_sensor`` (at ``sensors.depth_sensor_position``, base_link's axes) and ``thruster_1`` ..
  ``thruster_8`` (z along the thrust direction of T1..T8), all children of base_link, where the
  MJCF has its sites ``imu``, ``range_sensor``, ``depth_sensor`` and ``T1`` .. ``T8``. Each
  frame's rotation is the one MuJoCo builds from the site's ``zaxis``: the minimal rotation
  taking +z to it (about z x zaxis), 180 degrees about x when zaxis is -z.

Joint value: the paper's hip angle q, as sensor_msgs/JointState carries it. The MJCF builds each
leg body in the q = pi pose (qpos = q - pi); ``leg_arc`` is the leg's arc in the q = 0 pose, the
MJCF's arc rotated by -pi about the hinge axis, so that a joint at value q poses the leg as the
simulator does at qpos = q - pi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from huhr_core import frames
from huhr_core.depth import DEPTH_FRAME
from huhr_core.geometry import arc_points, hip_positions, thruster_layout
from huhr_core.params import Params

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

BASE_LINK = "base_link"
HIP_AXIS: Vec3 = (0.0, 1.0, 0.0)
"""Every hip's hinge axis in base_link (+y, the MJCF's ``hip`` class)."""
RANGE_SENSOR_ZAXIS: Vec3 = (1.0, 0.0, 0.0)
"""The range sensor looks forward along base_link +x (the MJCF's ``range_sensor`` site)."""
LEG_BUILD_ANGLE = math.pi
"""The hip angle q at which the MJCF builds the leg bodies (qpos = q - LEG_BUILD_ANGLE)."""


@dataclass(frozen=True)
class Frame:
    """A fixed frame: its origin ``xyz`` (m) and rotation ``quat_xyzw`` in the ``parent`` frame."""

    name: str
    parent: str
    xyz: Vec3
    quat_xyzw: Quat


@dataclass(frozen=True)
class Joint:
    """A revolute hip: origin ``xyz`` (m) in the parent, unit ``axis``, limits in N m and rad/s."""

    name: str
    parent: str
    child: str
    xyz: Vec3
    axis: Vec3
    effort_limit: float
    velocity_limit: float


def _vec3(v: ArrayLike) -> Vec3:
    x, y, z = (float(c) for c in np.asarray(v, dtype=float))
    return (x, y, z)


def quat_z_to(zaxis: ArrayLike) -> Quat:
    """(x, y, z, w): the minimal rotation taking +z to ``zaxis``, as MuJoCo's compiler builds a
    frame from a ``zaxis`` (normalised; about x by pi when it is -z; identity when it is +z)."""
    v = np.asarray(zaxis, dtype=float)
    v = v / np.linalg.norm(v)
    axis = np.cross([0.0, 0.0, 1.0], v)
    s = float(np.linalg.norm(axis))
    axis = axis / s if s >= 1e-10 else np.array([1.0, 0.0, 0.0])
    half = 0.5 * math.atan2(s, float(v[2]))
    x, y, z = (float(c) for c in axis * math.sin(half))
    return (x, y, z, math.cos(half))


def rotation_matrix(quat_xyzw: Quat) -> NDArray[np.float64]:
    """The 3x3 rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = quat_xyzw
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def axis_rotation(axis: ArrayLike, angle: float) -> NDArray[np.float64]:
    """The 3x3 rotation by ``angle`` (rad) about the unit ``axis`` (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    rot: NDArray[np.float64] = np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)
    return rot


def hip_joints(p: Params) -> tuple[Joint, ...]:
    """hip_1 .. hip_6: base_link to leg_1 .. leg_6 at the hips, about HIP_AXIS, with the hip motor's limits."""
    motor = p.hip_motor
    return tuple(
        Joint(f"hip_{i + 1}", BASE_LINK, f"leg_{i + 1}", _vec3(hip), HIP_AXIS, motor.effort_limit, motor.velocity_limit)
        for i, hip in enumerate(frames.vector_to_ros(hip_positions(p)))
    )


def sensor_frames(p: Params) -> tuple[Frame, ...]:
    """imu, range_sensor, depth_sensor, thruster_1 .. thruster_8 in base_link (z along each thrust direction)."""
    origin = (0.0, 0.0, 0.0)
    identity = (0.0, 0.0, 0.0, 1.0)
    out = [Frame("imu", BASE_LINK, origin, identity), Frame("range_sensor", BASE_LINK, origin, quat_z_to(RANGE_SENSOR_ZAXIS)),
           Frame(DEPTH_FRAME, BASE_LINK, _vec3(p.sensors.depth_sensor_position), identity)]
    layout = thruster_layout(p)
    for j, (pos, d) in enumerate(zip(frames.vector_to_ros(layout.positions), frames.vector_to_ros(layout.directions))):
        out.append(Frame(f"thruster_{j + 1}", BASE_LINK, _vec3(pos), quat_z_to(d)))
    return tuple(out)


def leg_arc(p: Params) -> NDArray[np.float64]:
    """(segments + 1, 3) points of a C-leg's arc in its link frame at joint value q = 0: the MJCF's
    arc (built at q = pi) rotated by -pi about the hinge axis. Hip at the origin."""
    rot = axis_rotation(HIP_AXIS, -LEG_BUILD_ANGLE)
    points: NDArray[np.float64] = arc_points(p.legs.radius, p.legs.segments) @ rot.T
    return points

