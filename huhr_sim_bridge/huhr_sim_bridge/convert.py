"""Pure conversions between the simulator's readings and ROS 2 messages, and the validation of
every incoming command.

Nothing here touches a node, a clock or MuJoCo: the functions take the reading dataclasses of
``huhr_sim_bridge.sim`` (or anything with the same field names) and a stamp, and return a
message; or they take a command message and return a :class:`Checked` value, which carries
either the array to apply or the reason the command was rejected.

Frames are REP-103 throughout (body ``base_link``: x forward, y left, z up, origin at the centre
of mass; world ``world``: ENU). The paper's body frame is converted in ``huhr_core.frames`` only;
nothing here uses it.

Driver mapping. :func:`driver_imu_msg` and :func:`driver_joint_state_msg` build the imu and
joint_states that a driver with another mapping (huhr_ros.mapping: joint names, zero offsets and
signs, the IMU's mounting rotation and frame_id) would publish for the same state; with the default
mapping they are :func:`imu_msg` and :func:`joint_state_msg`.

Time. The bridge counts control steps with an integer k and stamps step k with
``k * period_ns`` nanoseconds (:func:`period_ns`, :func:`time_from_ns`), so that stamps are exact
and a controller can echo them back for the lockstep match (:func:`stamp_to_ns`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Sequence

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState, Range

from huhr_core.depth import DEPTH_FRAME
from huhr_msgs.msg import LegContacts
from huhr_ros.mapping import DriverMapping, driver_joints, mounted_imu

BASE_FRAME = "base_link"
WORLD_FRAME = "world"
RANGE_FRAME = "range_sensor"
JOINT_NAMES = tuple(f"hip_{i}" for i in range(1, 7))
N_LEGS = 6
N_THRUSTERS = 8
WORLD_FRAME_ALIASES = ("", WORLD_FRAME)
"""header.frame_id values accepted for a disturbance wrench (empty means world)."""

_NS_PER_S = 1_000_000_000


# --- time ------------------------------------------------------------------------------------

def period_ns(period_s: float) -> int:
    """The control period in integer nanoseconds (rejects periods that are not a whole ns)."""
    if not (isinstance(period_s, (int, float)) and math.isfinite(period_s) and period_s > 0):
        raise ValueError(f"control period must be a finite number > 0 s, got {period_s!r}")
    ns = round(period_s * _NS_PER_S)
    if ns <= 0 or abs(ns - period_s * _NS_PER_S) > 1e-3:
        raise ValueError(f"control period {period_s!r} s is not a whole number of nanoseconds")
    return ns


def time_from_ns(ns: int) -> Time:
    """builtin_interfaces/Time from integer nanoseconds (>= 0)."""
    if ns < 0:
        raise ValueError(f"stamp must be >= 0 ns, got {ns}")
    sec, nanosec = divmod(int(ns), _NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def stamp_to_ns(stamp: Any) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time (or anything with sec and nanosec)."""
    return int(stamp.sec) * _NS_PER_S + int(stamp.nanosec)


def clock_msg(stamp: Time) -> Clock:
    return Clock(clock=stamp)


# --- quaternions -----------------------------------------------------------------------------

def rotation_matrix_xyzw(q_xyzw: Sequence[float]) -> np.ndarray:
    """Rotation matrix (3, 3) of a quaternion [x, y, z, w]; normalised first."""
    x, y, z, w = np.asarray(q_xyzw, dtype=float)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(n) or n == 0.0:
        raise ValueError(f"quaternion {list(q_xyzw)} cannot be normalised")
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _fill_quaternion(target: Any, q_xyzw: Sequence[float]) -> None:
    q = np.asarray(q_xyzw, dtype=float)
    if q.shape != (4,):
        raise ValueError(f"orientation must have 4 components (x, y, z, w), got shape {q.shape}")
    target.x, target.y, target.z, target.w = (float(v) for v in q)


def _fill_vector(target: Any, v: Sequence[float], what: str) -> None:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{what} must have 3 components, got shape {a.shape}")
    target.x, target.y, target.z = (float(c) for c in a)


def _cov9(c: Sequence[float], what: str) -> np.ndarray:
    a = np.asarray(c, dtype=np.float64).reshape(-1)
    if a.shape != (9,):
        raise ValueError(f"{what} must have 9 entries (3x3 row-major), got {a.size}")
    return a


# --- readings -> messages --------------------------------------------------------------------

def imu_msg(reading: Any, stamp: Time, frame_id: str = BASE_FRAME) -> Imu:
    """sensor_msgs/Imu from an ImuReading: orientation of base_link in world (xyzw), body angular
    velocity (rad/s) and body linear acceleration (m/s^2, specific force), with covariances."""
    msg = Imu()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    _fill_quaternion(msg.orientation, reading.orientation_xyzw)
    _fill_vector(msg.angular_velocity, reading.angular_velocity, "angular_velocity")
    _fill_vector(msg.linear_acceleration, reading.linear_acceleration, "linear_acceleration")
    msg.orientation_covariance = _cov9(reading.orientation_covariance, "orientation_covariance")
    msg.angular_velocity_covariance = _cov9(reading.angular_velocity_covariance, "angular_velocity_covariance")
    msg.linear_acceleration_covariance = _cov9(reading.linear_acceleration_covariance, "linear_acceleration_covariance")
    return msg


def joint_state_msg(reading: Any, stamp: Time, effort: Sequence[float] | None = None) -> JointState:
    """sensor_msgs/JointState from a JointReading (hip_1..hip_6: encoder position in [0, 2 pi),
    velocity). ``effort``, if given, is the hip torque applied over the last step (N m)."""
    names = [str(n) for n in reading.names]
    position = np.asarray(reading.position, dtype=float)
    velocity = np.asarray(reading.velocity, dtype=float)
    if not (len(names) == position.size == velocity.size):
        raise ValueError(f"joint reading has {len(names)} names, {position.size} positions, {velocity.size} velocities")
    msg = JointState()
    msg.header.stamp = stamp
    msg.name = names
    msg.position = position.tolist()
    msg.velocity = velocity.tolist()
    if effort is not None:
        e = np.asarray(effort, dtype=float)
        if e.size != len(names):
            raise ValueError(f"joint effort has {e.size} entries for {len(names)} joints")
        msg.effort = e.tolist()
    return msg


def driver_imu_msg(mapping: DriverMapping, reading: Any, stamp: Time) -> Imu:
    """sensor_msgs/Imu of an IMU mounted as ``mapping`` says (huhr_ros.mapping.mounted_imu): the
    IMU frame's orientation in world, angular velocity and specific force in the IMU frame, and
    ``header.frame_id`` = ``mapping.imu_frame_id``. The covariances are the reading's: the gyro and
    accelerometer noise is isotropic, so rotating it changes nothing, and the orientation noise is
    drawn about the world axes (huhr_sim_bridge.sim), which the mounting does not move."""
    orientation, angular_velocity, linear_acceleration = mounted_imu(
        mapping, reading.orientation_xyzw, reading.angular_velocity, reading.linear_acceleration)
    mounted = SimpleNamespace(
        orientation_xyzw=orientation, angular_velocity=angular_velocity, linear_acceleration=linear_acceleration,
        orientation_covariance=reading.orientation_covariance, angular_velocity_covariance=reading.angular_velocity_covariance,
        linear_acceleration_covariance=reading.linear_acceleration_covariance)
    return imu_msg(mounted, stamp, frame_id=mapping.imu_frame_id)


def driver_joint_state_msg(mapping: DriverMapping, reading: Any, stamp: Time, effort: Sequence[float] | None = None) -> JointState:
    """sensor_msgs/JointState of a driver with ``mapping``'s joint names, zero offsets and signs
    (huhr_ros.mapping.driver_joints) from a JointReading in the paper's convention (hips 1..6):
    position_i = sign_i (q_i - offset_i), velocity and the applied ``effort`` times sign_i."""
    tau = np.zeros(len(reading.names)) if effort is None else effort
    position, velocity, driver_effort = driver_joints(mapping, reading.position, reading.velocity, tau)
    driver = SimpleNamespace(names=tuple(mapping.joint_names), position=position, velocity=velocity)
    return joint_state_msg(driver, stamp, effort=None if effort is None else driver_effort)


def range_msg(reading: Any, stamp: Time, frame_id: str = RANGE_FRAME, variance: float = 0.0) -> Range:
    """sensor_msgs/Range (ULTRASOUND: a sonar) from a RangeReading. range is +inf when no wall is
    within max_range (REP-117)."""
    msg = Range()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.radiation_type = Range.ULTRASOUND
    msg.field_of_view = float(reading.field_of_view)
    msg.min_range = float(reading.min_range)
    msg.max_range = float(reading.max_range)
    msg.range = float(reading.range)
    msg.variance = float(variance)
    return msg


def depth_msg(reading: Any, stamp: Time, frame_id: str = DEPTH_FRAME) -> FluidPressure:
    """sensor_msgs/FluidPressure from a DepthReading: the absolute pressure (Pa) at the depth
    sensor and its variance (Pa^2)."""
    msg = FluidPressure()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.fluid_pressure = float(reading.pressure)
    msg.variance = float(reading.variance)
    return msg


def odometry_msg(truth: Any, stamp: Time, frame_id: str = WORLD_FRAME, child_frame_id: str = BASE_FRAME) -> Odometry:
    """nav_msgs/Odometry from the GroundTruth (EVALUATION ONLY).

    Pose: position of the CoM and orientation of base_link in world. Twist, as nav_msgs/Odometry
    requires, in the child frame base_link: the world velocity is rotated into the body. The
    covariances are zero: this is ground truth.
    """
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    p = msg.pose.pose
    _fill_vector(p.position, truth.position, "position")
    _fill_quaternion(p.orientation, truth.orientation_xyzw)
    r = rotation_matrix_xyzw(truth.orientation_xyzw)
    v_body = r.T @ np.asarray(truth.linear_velocity, dtype=float)
    _fill_vector(msg.twist.twist.linear, v_body, "linear_velocity")
    _fill_vector(msg.twist.twist.angular, truth.angular_velocity, "angular_velocity")
    return msg


def leg_contacts_msg(reading: Any, stamp: Time, frame_id: str = BASE_FRAME) -> LegContacts:
    """huhr_msgs/LegContacts from a LegContactReading (EVALUATION ONLY)."""
    msg = LegContacts()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.in_contact = [bool(b) for b in _fixed(reading.in_contact, N_LEGS, "in_contact")]
    msg.normal_force = np.asarray(_fixed(reading.normal_force, N_LEGS, "normal_force"), dtype=np.float64)
    msg.tangential_force = np.asarray(_fixed(reading.tangential_force, N_LEGS, "tangential_force"), dtype=np.float64)
    msg.slip_speed = np.asarray(_fixed(reading.slip_speed, N_LEGS, "slip_speed"), dtype=np.float64)
    return msg


def _fixed(values: Sequence[Any], n: int, what: str) -> list[Any]:
    out = list(np.asarray(values).reshape(-1))
    if len(out) != n:
        raise ValueError(f"{what} must have {n} entries, got {len(out)}")
    return out


def diagnostics_msg(
    stamp: Time,
    name: str,
    level: int,
    message: str,
    values: dict[str, Any],
    hardware_id: str = "huhr_sim",
) -> DiagnosticArray:
    """diagnostic_msgs/DiagnosticArray with one status; values are rendered with str() (floats
    with repr, so that they parse back exactly)."""
    status = DiagnosticStatus()
    status.level = bytes([int(level)])
    status.name = name
    status.message = message
    status.hardware_id = hardware_id
    status.values = [KeyValue(key=str(k), value=_render(v)) for k, v in values.items()]
    arr = DiagnosticArray()
    arr.header.stamp = stamp
    arr.status = [status]
    return arr


def _render(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def diagnostic_values(status: DiagnosticStatus) -> dict[str, str]:
    """The key/value pairs of a DiagnosticStatus as a dict (for consumers and tests)."""
    return {kv.key: kv.value for kv in status.values}


# --- command messages -> arrays (validation) --------------------------------------------------

@dataclass(frozen=True)
class Checked:
    """A validated command: ``value`` is the array to apply, or None with the ``reason``."""

    value: np.ndarray | None
    reason: str = ""

    @property
    def ok(self) -> bool:
        return self.value is not None


def _finite_array(values: Any, n: int, what: str) -> Checked:
    try:
        a = np.array(values, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        return Checked(None, f"{what}: not an array of numbers")
    if a.size != n:
        return Checked(None, f"{what}: expected {n} values, got {a.size}")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        i = int(bad[0])
        return Checked(None, f"{what}[{i}] = {a[i]!r} is not finite")
    return Checked(a)


def efforts_from_msg(msg: Any) -> Checked:
    """huhr_msgs/HipEfforts -> six hip torques (N m). Rejects a wrong length or a non-finite
    value; clamping to the motor limits is the simulator's job."""
    return _finite_array(msg.effort, N_LEGS, "hip_efforts.effort")


def thrust_from_msg(msg: Any) -> Checked:
    """huhr_msgs/ThrusterCommand -> eight thrusts T1..T8 (N). Rejects a wrong length or a
    non-finite value; clamping to the thrust limit is the simulator's job. Only ``thrust`` is
    applied: ``saturated``, ``requested`` and ``unallocated`` are the controller's report."""
    return _finite_array(msg.thrust, N_THRUSTERS, "thrust.thrust")


def disturbance_from_msg(msg: Any) -> Checked:
    """geometry_msgs/WrenchStamped -> [Fx, Fy, Fz, Mx, My, Mz] in world (N, N m), applied at the
    CoM. header.frame_id must be 'world' (or empty, read as world): a body-frame disturbance is
    rejected rather than silently misapplied."""
    frame = msg.header.frame_id
    if frame not in WORLD_FRAME_ALIASES:
        return Checked(None, f"disturbance: header.frame_id {frame!r} is not '{WORLD_FRAME}' (the wrench is in world)")
    f, m = msg.wrench.force, msg.wrench.torque
    return _finite_array([f.x, f.y, f.z, m.x, m.y, m.z], 6, "disturbance.wrench")
