"""How a driver's joints and IMU map onto the paper's hips and base_link (docs/driver-contract.md).

Joints. The driver names hip i (paper order 1..6) ``joint_names[i]`` and measures it in its own
zero and direction:

    q_i = joint_signs[i] * position_i + joint_offsets[i]     (rad, the paper's q_i)
    dq_i = joint_signs[i] * velocity_i,   tau_i = joint_signs[i] * effort_i

so that tau_i dq_i = effort_i velocity_i (the same power). A sign is +1 or -1, so the inverse
has the same form: position_i = joint_signs[i] (q_i - joint_offsets[i]). The driver applies a
``hip_efforts`` command tau_i as effort_i = joint_signs[i] tau_i. The default (hip_1..hip_6, offset
0, sign +1) is the sim bridge's: its encoders report the paper's q_i in [0, 2 pi) already (the
MuJoCo hinge is at q = qpos + pi; huhr_sim_bridge.sim). Arrays here are indexed by hip, not by a
message's order: ``huhr_ros.msgs.joint_reading`` matches a JointState's joints by name.

IMU. The driver reports its IMU frame (``imu_frame_id``), whose orientation in base_link is the
unit quaternion ``imu_rotation`` = q_base_imu (x, y, z, w; REP-103 frames, Hamilton product).
Its orientation is that of the IMU frame in the world, and its angular velocity and specific
force are in the IMU frame (REP-145):

    q_world_imu = q_world_base * q_base_imu
    w_imu = R_base_imu^T w_base,   a_imu = R_base_imu^T a_base

The IMU sits at base_link's origin: a lever arm (the centripetal and tangential acceleration of
an offset IMU) is not modelled. Covariances are not rotated (the nodes read only REP-145's -1 in
element 0).

With the identity (the default) every function returns its inputs' values unchanged, with no
arithmetic at all, so that the default configuration computes exactly what it computed before.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from rcl_interfaces.msg import ParameterDescriptor

from huhr_core.errors import ParameterError

N_JOINTS = 6
ROTATION_TOLERANCE = 1e-6
"""How far the norm of ``imu_rotation`` may lie from 1 (it is then normalised)."""

JOINT_PARAMETERS = ("joint_names", "joint_offsets", "joint_signs")
IMU_PARAMETERS = ("imu_rotation", "imu_frame_id")
"""The parameters ``declare_driver_mapping`` declares with ``joints`` and with ``imu``."""


@dataclass(frozen=True)
class DriverMapping:
    """A driver's joint names, zero offsets and signs, and its IMU's mounting (see the module)."""

    joint_names: tuple[str, ...] = tuple(f"hip_{i}" for i in range(1, N_JOINTS + 1))
    """The driver's name of hip i, paper order 1..6."""
    joint_offsets: tuple[float, ...] = (0.0,) * N_JOINTS
    """rad: q_paper_i = joint_signs[i] * position_i + joint_offsets[i]."""
    joint_signs: tuple[float, ...] = (1.0,) * N_JOINTS
    """+1 or -1 each."""
    imu_rotation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    """x, y, z, w: the IMU frame's orientation in base_link (q_base_imu), a unit quaternion."""
    imu_frame_id: str = "base_link"
    """The frame_id the IMU's messages must carry."""

    @property
    def joints_identity(self) -> bool:
        """Whether positions, velocities and efforts are the paper's as they are (offsets 0, signs +1)."""
        return all(o == 0.0 for o in self.joint_offsets) and all(s == 1.0 for s in self.joint_signs)

    @property
    def imu_identity(self) -> bool:
        """Whether the IMU's axes are base_link's (no rotation)."""
        x, y, z, _ = self.imu_rotation
        return x == 0.0 and y == 0.0 and z == 0.0


DEFAULT_MAPPING = DriverMapping()


# --- joints ---

def _array(values: Any) -> np.ndarray:
    return np.asarray(values, dtype=np.float64).reshape(-1)


def paper_joints(m: DriverMapping, positions: Any, velocities: Any, efforts: Any
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, dq, tau) of the hips, in the paper's convention, from the driver's position, velocity and
    effort of hips 1..6 (each indexed by hip; an empty array stays empty)."""
    p, v, e = _array(positions), _array(velocities), _array(efforts)
    if m.joints_identity:
        return p, v, e
    signs, offsets = np.array(m.joint_signs), np.array(m.joint_offsets)
    return (signs * p + offsets if p.size else p), (signs * v if v.size else v), (signs * e if e.size else e)


def driver_joints(m: DriverMapping, q: Any, qd: Any, tau: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The driver's (position, velocity, effort) of hips 1..6 from the paper's (q, dq, tau): the
    inverse of :func:`paper_joints`. ``driver_joints(m, [], [], tau)[2]`` is the effort a driver
    applies for a hip_efforts command tau (an empty array stays empty)."""
    p, v, e = _array(q), _array(qd), _array(tau)
    if m.joints_identity:
        return p, v, e
    signs, offsets = np.array(m.joint_signs), np.array(m.joint_offsets)
    return (signs * (p - offsets) if p.size else p), (signs * v if v.size else v), (signs * e if e.size else e)


# --- IMU ---

def _multiply(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
    """The Hamilton product a * b of two quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def _matrix(q: Sequence[float]) -> np.ndarray:
    """The rotation matrix of a unit quaternion (x, y, z, w): R v turns a vector of the rotated frame into the reference frame."""
    x, y, z, w = q
    return np.array([
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
        [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
        [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
    ])


def _vector(r: np.ndarray, v: Any) -> np.ndarray | None:
    return None if v is None else r @ _array(v)


def base_imu(m: DriverMapping, orientation_xyzw: Any, angular_velocity: Any, linear_acceleration: Any
             ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """base_link's orientation in the world, and the angular velocity and specific force in
    base_link, from the IMU frame's as the driver reports them: q_world_base = q_world_imu *
    conj(q_base_imu), w_base = R_base_imu w_imu, a_base = R_base_imu a_imu. A vector given as None
    (not provided) stays None."""
    q = _array(orientation_xyzw)
    if m.imu_identity:
        return q, (None if angular_velocity is None else _array(angular_velocity)), (
            None if linear_acceleration is None else _array(linear_acceleration))
    x, y, z, w = m.imu_rotation
    r = _matrix(m.imu_rotation)
    return np.array(_multiply(q.tolist(), (-x, -y, -z, w))), _vector(r, angular_velocity), _vector(r, linear_acceleration)


def mounted_imu(m: DriverMapping, orientation_xyzw: Any, angular_velocity: Any, linear_acceleration: Any
                ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """What the mounted IMU reports, from base_link's orientation in the world and its angular
    velocity and specific force in base_link: the inverse of :func:`base_imu` (q_world_imu =
    q_world_base * q_base_imu, w_imu = R_base_imu^T w_base, a_imu = R_base_imu^T a_base)."""
    q = _array(orientation_xyzw)
    if m.imu_identity:
        return q, (None if angular_velocity is None else _array(angular_velocity)), (
            None if linear_acceleration is None else _array(linear_acceleration))
    rt = _matrix(m.imu_rotation).T
    return np.array(_multiply(q.tolist(), m.imu_rotation)), _vector(rt, angular_velocity), _vector(rt, linear_acceleration)


# --- ROS parameters ---

def _source(node: Any) -> str:
    return f"{node.get_fully_qualified_name()} (ROS parameters)"


def _declare(node: Any, name: str, default: Any, description: str, constraints: str) -> Any:
    """A read-only parameter of any type (checked by the caller, so that a wrong type gets the same words as a wrong value)."""
    d = ParameterDescriptor(name=name, read_only=True, dynamic_typing=True, description=description,
                            additional_constraints=constraints)
    return node.declare_parameter(name, default, d).value


def _numbers(value: Any) -> list[float] | None:
    """The values of a numeric array parameter as floats; None when it is not one (a bool array is not)."""
    if isinstance(value, (str, bytes, bool, int, float)) or value is None:
        return None
    try:
        items = list(value)
    except TypeError:
        return None
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in items):
        return None
    return [float(v) for v in items]


def _shown(value: Any) -> str:
    if isinstance(value, (str, bytes, bool, int, float)) or value is None:
        return repr(value)
    try:
        return repr(list(value))
    except TypeError:
        return repr(value)


def _joint_names(node: Any, value: Any) -> tuple[str, ...]:
    rule = f"must be {N_JOINTS} distinct, non-empty joint names (hip 1..6 in the paper's order)"
    names = None if isinstance(value, (str, bytes)) else list(value) if hasattr(value, "__iter__") else None
    if names is None or len(names) != N_JOINTS or not all(isinstance(n, str) and n for n in names):
        raise ParameterError(_source(node), "joint_names", f"{rule}, got {_shown(value)}")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ParameterError(_source(node), "joint_names", f"{rule}, got {twice[0]!r} more than once in {names!r}")
    return tuple(names)


def _joint_offsets(node: Any, value: Any) -> tuple[float, ...]:
    offsets = _numbers(value)
    if offsets is None or len(offsets) != N_JOINTS or not all(math.isfinite(o) for o in offsets):
        raise ParameterError(_source(node), "joint_offsets", f"must be {N_JOINTS} finite numbers (rad), got {_shown(value)}")
    return tuple(offsets)


def _joint_signs(node: Any, value: Any) -> tuple[float, ...]:
    signs = _numbers(value)
    if signs is None or len(signs) != N_JOINTS or not all(s in (1.0, -1.0) for s in signs):
        raise ParameterError(_source(node), "joint_signs", f"must be {N_JOINTS} values, each 1 or -1, got {_shown(value)}")
    return tuple(signs)


def _imu_rotation(node: Any, value: Any) -> tuple[float, float, float, float]:
    q = _numbers(value)
    rule = f"must be a unit quaternion [x, y, z, w] (norm within {ROTATION_TOLERANCE:g} of 1)"
    if q is None or len(q) != 4 or not all(math.isfinite(c) for c in q):
        raise ParameterError(_source(node), "imu_rotation", f"{rule}, got {_shown(value)}")
    norm = math.sqrt(sum(c * c for c in q))
    if abs(norm - 1.0) > ROTATION_TOLERANCE:
        raise ParameterError(_source(node), "imu_rotation", f"{rule}, got {_shown(value)} of norm {norm:.9g}")
    x, y, z, w = (c / norm for c in q) if norm != 1.0 else q
    return (x, y, z, w)


def _imu_frame_id(node: Any, value: Any) -> str:
    if not (isinstance(value, str) and value):
        raise ParameterError(_source(node), "imu_frame_id", f"must be a non-empty frame name, got {_shown(value)}")
    return value


def declare_driver_mapping(node: Any, *, joints: bool = True, imu: bool = True) -> DriverMapping:
    """Declare and validate the mapping parameters (read-only) of a node that reads the joints
    (``joints``: joint_names, joint_offsets, joint_signs) and/or the IMU (``imu``: imu_rotation,
    imu_frame_id); the others keep their defaults. ParameterError (one line naming the parameter
    and its rule) on a bad value."""
    d = DEFAULT_MAPPING
    names, offsets, signs = d.joint_names, d.joint_offsets, d.joint_signs
    rotation, frame = d.imu_rotation, d.imu_frame_id
    if joints:
        names = _joint_names(node, _declare(
            node, "joint_names", list(d.joint_names), "the driver's name of hip 1..6 (paper order); joint_states is matched by name",
            f"{N_JOINTS} distinct names"))
        offsets = _joint_offsets(node, _declare(
            node, "joint_offsets", list(d.joint_offsets), "zero offset of each hip: q_i = joint_signs[i] * position_i + "
            "joint_offsets[i] [rad]", f"{N_JOINTS} finite values"))
        signs = _joint_signs(node, _declare(
            node, "joint_signs", [int(s) for s in d.joint_signs], "direction of each hip (+1 or -1); its velocity and effort "
            "follow it", f"{N_JOINTS} values, each 1 or -1"))
    if imu:
        rotation = _imu_rotation(node, _declare(
            node, "imu_rotation", list(d.imu_rotation), "the IMU frame's orientation in base_link, quaternion x, y, z, w",
            f"a unit quaternion (norm within {ROTATION_TOLERANCE:g} of 1)"))
        frame = _imu_frame_id(node, _declare(
            node, "imu_frame_id", d.imu_frame_id, "the frame_id an imu message must carry (another is rejected)", "not empty"))
    return DriverMapping(joint_names=names, joint_offsets=offsets, joint_signs=signs, imu_rotation=rotation, imu_frame_id=frame)


def mapping_parameters(m: DriverMapping) -> dict[str, Any]:
    """The ROS parameters (name -> value) that give a node the mapping ``m``."""
    return {"joint_names": list(m.joint_names), "joint_offsets": [float(o) for o in m.joint_offsets],
            "joint_signs": [int(s) for s in m.joint_signs], "imu_rotation": [float(c) for c in m.imu_rotation],
            "imu_frame_id": m.imu_frame_id}


def describe(m: DriverMapping, *, joints: bool = True, imu: bool = True) -> str:
    """The parts of ``m`` that differ from the default, for a node's start-up log ('' when none do)."""
    d = DEFAULT_MAPPING
    parts = []
    if joints and m.joint_names != d.joint_names:
        parts.append(f"joint_names {list(m.joint_names)}")
    if joints and not m.joints_identity:
        parts.append(f"joint_offsets {list(m.joint_offsets)}, joint_signs {[int(s) for s in m.joint_signs]}")
    if imu and not m.imu_identity:
        parts.append(f"imu_rotation {list(m.imu_rotation)}")
    if imu and m.imu_frame_id != d.imu_frame_id:
        parts.append(f"imu_frame_id {m.imu_frame_id!r}")
    return "; ".join(parts)
