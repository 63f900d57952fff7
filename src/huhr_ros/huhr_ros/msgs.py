"""Checked conversions between the HUHR topics and huhr_core's arrays.

Each reader returns ``(value, "")`` or ``(None, reason)``: a malformed or non-finite input is
rejected with the reason, never passed on. Each ``fill_*`` writes a huhr_core result into a
message. Frames: messages are REP-103 (base_link, ENU world); huhr_core.frames converts. The
driver's inputs (``imu``, ``joint_states``) are read through a ``huhr_ros.mapping.DriverMapping``:
its joint names, offsets and signs, and its IMU's frame_id and mounting rotation.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence
from typing import Any

import numpy as np
from builtin_interfaces.msg import Time

from huhr_core.depth import DEPTH_FRAME
from huhr_core.frames import wrench_to_ros
from huhr_core.mode import CLIMB, PITCH_MATCH, SWIM, TRANSITION, ModeOutput
from huhr_ros.mapping import DEFAULT_MAPPING, DriverMapping, base_imu, paper_joints

NS_PER_S = 1_000_000_000
JOINT_NAMES = DEFAULT_MAPPING.joint_names
N_LEGS = 6
N_THRUSTERS = 8
BASE_FRAME = "base_link"


# --- time ---

def stamp_ns(stamp: Any) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def time_from_ns(ns: int) -> Time:
    """builtin_interfaces/Time of integer nanoseconds."""
    sec, nanosec = divmod(int(ns), NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def set_stamp(msg: Any, ns: int) -> Any:
    """``msg.header.stamp`` set to integer nanoseconds in place (no new Time); returns msg."""
    stamp = msg.header.stamp
    stamp.sec, stamp.nanosec = divmod(int(ns), NS_PER_S)
    return msg


def cdr_stamp_ns(data: bytes) -> int | None:
    """Integer nanoseconds of the builtin_interfaces/Time that leads a serialised message (its
    std_msgs/Header, or a rosgraph_msgs/Clock), read from the CDR bytes without deserialising the
    message; None when the bytes are too short to hold one."""
    if len(data) < 12:
        return None
    sec, nanosec = struct.unpack_from("<iI" if data[1] & 1 else ">iI", data, 4)  # after the 4-byte encapsulation header
    return sec * NS_PER_S + nanosec


def seconds(ns: int) -> float:
    """The stamp in seconds as huhr_core takes it: ns / 1e9 (one rounding, the same in every node)."""
    return ns / NS_PER_S


# --- inputs ---

def _finite(values: Any, n: int, what: str) -> tuple[np.ndarray | None, str]:
    try:
        a = np.array(values, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        return None, f"{what}: not an array of numbers"
    if a.size != n:
        return None, f"{what}: expected {n} values, got {a.size}"
    finite = np.isfinite(a)
    if not finite.all():
        bad = int(np.flatnonzero(~finite)[0])
        return None, f"{what}[{bad}] = {float(a[bad])!r} is not finite"
    return a, ""


def _imu_quaternion(msg: Any, mapping: DriverMapping) -> tuple[np.ndarray | None, str]:
    """The IMU frame's orientation (x, y, z, w) as the driver reports it, checked, with its frame_id."""
    frame = msg.header.frame_id
    if frame != mapping.imu_frame_id:
        return None, f"imu: header.frame_id {frame!r} is not imu_frame_id {mapping.imu_frame_id!r} (the frame the mounting rotation is for)"
    if msg.orientation_covariance[0] == -1.0:
        return None, "imu: orientation_covariance[0] = -1 (no orientation estimate)"
    o = msg.orientation
    q, reason = _finite([o.x, o.y, o.z, o.w], 4, "imu.orientation")
    if q is None:
        return None, reason
    n = float(np.linalg.norm(q))
    if not 0.5 < n < 1.5:
        return None, f"imu.orientation: norm {n:g} is not a unit quaternion"
    return q, ""


def imu_orientation(msg: Any, mapping: DriverMapping = DEFAULT_MAPPING) -> tuple[np.ndarray | None, str]:
    """The base_link-in-ENU quaternion (x, y, z, w) of a sensor_msgs/Imu whose frame_id is
    ``mapping.imu_frame_id`` (huhr_ros.mapping.base_imu)."""
    q, reason = _imu_quaternion(msg, mapping)
    if q is None or mapping.imu_identity:
        return q, reason
    return base_imu(mapping, q, None, None)[0], ""


def imu_motion(msg: Any, mapping: DriverMapping = DEFAULT_MAPPING
               ) -> tuple[tuple[np.ndarray, np.ndarray | None] | None, str]:
    """The quaternion of ``imu_orientation`` and the gyro's angular_velocity (rad/s, base_link);
    the gyro is None when angular_velocity_covariance[0] = -1 (REP-145: not provided)."""
    q, reason = _imu_quaternion(msg, mapping)
    if q is None:
        return None, reason
    omega = None
    if msg.angular_velocity_covariance[0] != -1.0:
        w = msg.angular_velocity
        omega, reason = _finite([w.x, w.y, w.z], 3, "imu.angular_velocity")
        if omega is None:
            return None, reason
    if mapping.imu_identity:
        return (q, omega), ""
    q, omega, _ = base_imu(mapping, q, omega, None)
    return (q, omega), ""


ABSURD_VELOCITY_FACTOR = 5.0
"""A hip velocity beyond this many times ``hip_motor.velocity_limit`` is a sensor fault, not a reading."""


def joint_reading(msg: Any, mapping: DriverMapping = DEFAULT_MAPPING, max_velocity: float = math.inf
                  ) -> tuple[tuple[np.ndarray, np.ndarray] | None, str]:
    """(q, dq) of the hips from a sensor_msgs/JointState, in leg order, matched by the joint names
    of ``mapping`` (in any order; other joints are ignored), in the paper's convention
    (huhr_ros.mapping.paper_joints: offsets and signs).

    An empty velocity array reads as zeros (JointState allows it). A velocity beyond
    ``max_velocity`` (rad/s) is rejected: no motor turns that fast (1e6 rad/s is a fault)."""
    names = mapping.joint_names
    index = {str(n): i for i, n in enumerate(msg.name)}
    missing = [n for n in names if n not in index]
    if missing:
        return None, f"joint_states: no joint named {missing[0]}"
    if len(msg.position) != len(msg.name) or (len(msg.velocity) not in (0, len(msg.name))):
        return None, f"joint_states: {len(msg.name)} names, {len(msg.position)} positions, {len(msg.velocity)} velocities"
    order = [index[n] for n in names]
    q, reason = _finite([msg.position[i] for i in order], len(names), "joint_states.position")
    if q is None:
        return None, reason
    if len(msg.velocity):
        dq, reason = _finite([msg.velocity[i] for i in order], len(names), "joint_states.velocity")
        if dq is None:
            return None, reason
        fast = np.flatnonzero(np.abs(dq) > max_velocity)
        if fast.size:
            return None, f"joint_states.velocity of {names[int(fast[0])]} = {dq[fast[0]]:g} rad/s is beyond {max_velocity:g}"
    else:
        dq = np.zeros(len(names))
    if mapping.joints_identity:
        return (q, dq), ""
    q, dq, _ = paper_joints(mapping, q, dq, ())
    return (q, dq), ""


def range_distance(msg: Any) -> tuple[float | None, str]:
    """d of (21) from a sensor_msgs/Range. REP-117: +inf is 'nothing within max_range' (kept, no
    c1); -inf is 'closer than min_range' (read as min_range); NaN and a finite range below zero
    are rejected."""
    r = float(msg.range)
    if math.isnan(r):
        return None, "wall_distance.range is NaN"
    if math.isfinite(r) and r < 0.0:
        return None, f"wall_distance.range = {r:g} m is below zero"
    if r == -math.inf:
        lo = float(msg.min_range)
        return (lo if math.isfinite(lo) and lo >= 0 else 0.0), ""
    return r, ""


def depth_pressure(msg: Any, frame_id: str = DEPTH_FRAME) -> tuple[float | None, str]:
    """The absolute pressure (Pa) of a sensor_msgs/FluidPressure from the depth sensor: its
    header.frame_id must be ``frame_id`` (the frame whose offset turns it into base_link's height,
    huhr_core.depth), its fluid_pressure finite and above zero (an absolute pressure), its
    variance finite and not below zero (0: unknown, as sensor_msgs defines it)."""
    frame = msg.header.frame_id
    if frame != frame_id:
        return None, f"depth: header.frame_id {frame!r} is not {frame_id!r} (the frame the sensor offset is for)"
    p = float(msg.fluid_pressure)
    if not math.isfinite(p):
        return None, f"depth.fluid_pressure = {p!r} is not finite"
    if p <= 0.0:
        return None, f"depth.fluid_pressure = {p:g} Pa is not above zero (an absolute pressure)"
    v = float(msg.variance)
    if not (math.isfinite(v) and v >= 0.0):
        return None, f"depth.variance = {v!r} is not a finite value >= 0"
    return p, ""


def mode_output(msg: Any, t: float, pitches: Sequence[float]) -> tuple[ModeOutput | None, str]:
    """The ModeOutput a huhr_msgs/GaitMode carries, with the plane being left (``from_pitch``)
    taken from the scenario's plane pitches: plane wall_index - 1 in a transition, else the
    current one (in SWIM the target plane's, as huhr_core.mode gives it). Rejected if it does not
    fit the scenario."""
    mode, k = int(msg.mode), int(msg.wall_index)
    if mode not in (CLIMB, TRANSITION, SWIM):
        return None, f"gait_mode.mode = {mode} is none of CLIMB (0), TRANSITION (1), SWIM (2)"
    if not (k < len(pitches) and (mode == CLIMB or k >= 1)):
        return None, f"gait_mode.wall_index = {k} does not fit the scenario's {len(pitches)} planes in mode {mode}"
    legs, reason = _finite(msg.leg_wall_pitch, N_LEGS, "gait_mode.leg_wall_pitch")
    if legs is None:
        return None, reason
    wall = float(msg.wall_pitch)
    if not (math.isfinite(wall) and abs(wall - pitches[k]) <= PITCH_MATCH):
        return None, f"gait_mode.wall_pitch = {wall!r} is not the scenario's plane {k} pitch {pitches[k]!r}"
    from_pitch = float(pitches[k - 1]) if mode == TRANSITION else float(pitches[k])
    return ModeOutput(t=t, mode=mode, wall_index=k, wall_pitch=wall, leg_wall_pitch=legs, c1=bool(msg.c1), c2=bool(msg.c2),
                      from_pitch=from_pitch), ""


def efforts(msg: Any) -> tuple[np.ndarray | None, str]:
    """tau (6,) of a huhr_msgs/HipEfforts."""
    return _finite(msg.effort, N_LEGS, "hip_efforts.effort")


def hip_targets(msg: Any) -> tuple[tuple[np.ndarray, np.ndarray] | None, str]:
    """(q^d, dq^d) of a huhr_msgs/HipTargets."""
    qd, reason = _finite(msg.position, N_LEGS, "hip_targets.position")
    if qd is None:
        return None, reason
    dqd, reason = _finite(msg.velocity, N_LEGS, "hip_targets.velocity")
    if dqd is None:
        return None, reason
    return (qd, dqd), ""


def stance_and_heading_error(msg: Any) -> tuple[tuple[np.ndarray, float] | None, str]:
    """``stance`` and the filtered heading error of (19) of a huhr_msgs/CpgState (for the yaw moment)."""
    a, reason = stance(msg)
    if a is None:
        return None, reason
    if not math.isfinite(msg.heading_error):
        return None, f"cpg_state.heading_error = {msg.heading_error!r} is not finite"
    return (a, float(msg.heading_error)), ""


def stance(msg: Any) -> tuple[np.ndarray | None, str]:
    """a_i (6,) of a huhr_msgs/CpgState (stance flags; u and v must be finite)."""
    for name in ("u", "v"):
        _, reason = _finite(getattr(msg, name), N_LEGS, f"cpg_state.{name}")
        if reason:
            return None, reason
    if len(msg.stance) != N_LEGS:
        return None, f"cpg_state.stance: expected {N_LEGS} values, got {len(msg.stance)}"
    return np.array([bool(s) for s in msg.stance]), ""


# --- outputs ---

def all_finite(*arrays: Any) -> bool:
    """True when every value of every array (or scalar) is finite."""
    parts = []
    for a in arrays:
        if type(a) is np.ndarray:
            parts.append(a.reshape(-1))
        elif type(a) is float:
            if not math.isfinite(a):
                return False
        else:
            parts.append(np.asarray(a, dtype=float).reshape(-1))
    return bool(np.isfinite(np.concatenate(parts)).all()) if parts else True


def fill_gait_mode(msg: Any, out: ModeOutput) -> Any:
    msg.mode = int(out.mode)
    msg.wall_index = int(out.wall_index)
    msg.wall_pitch = float(out.wall_pitch)
    msg.leg_wall_pitch = np.asarray(out.leg_wall_pitch, dtype=np.float64)
    msg.c1 = bool(out.c1)
    msg.c2 = bool(out.c2)
    return msg


def fill_cpg_state(msg: Any, out: Any) -> Any:
    msg.u = np.asarray(out.u, dtype=np.float64)
    msg.v = np.asarray(out.v, dtype=np.float64)
    msg.phase = np.asarray(out.phase, dtype=np.float64)
    msg.stance = np.asarray(out.stance, dtype=bool).tolist()
    msg.cycle = np.minimum(np.maximum(np.asarray(out.cycle), 0), 2**32 - 1).astype(np.uint32)
    msg.heading_error = float(out.heading_error)
    msg.desired_heading = float(out.desired_heading)
    return msg


def fill_hip_targets(msg: Any, out: Any) -> Any:
    for name in ("position", "velocity", "support_angle", "swing_angle", "wall_pitch", "delta_theta"):
        setattr(msg, name, np.asarray(getattr(out, name), dtype=np.float64))
    return msg


def fill_thruster_command(msg: Any, result: Any) -> Any:
    """ThrusterCommand from an AllocationResult; the wrenches go from the paper frame to base_link."""
    msg.header.frame_id = BASE_FRAME
    msg.thrust = np.asarray(result.thrust, dtype=np.float64)
    msg.saturated = np.asarray(result.saturated, dtype=bool).tolist()
    both = wrench_to_ros(np.column_stack([result.requested, result.unallocated]).astype(float, copy=False))  # (6, 2)
    for w, (fx, fy, fz, mx, my, mz) in zip((msg.requested, msg.unallocated), both.T.tolist()):
        f, m = w.force, w.torque
        f.x, f.y, f.z, m.x, m.y, m.z = fx, fy, fz, mx, my, mz
    return msg
