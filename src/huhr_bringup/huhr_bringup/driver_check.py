"""``huhr driver-check``: a conformance check of a live driver against docs/driver-contract.md.

    huhr driver-check                          # listen 5 s in /huhr, print one row per rule
    huhr driver-check --namespace /robot2 --duration 10
    huhr driver-check --actuate                # the robot restrained: small commands, then silence

It listens for ``--duration`` wall seconds to the driver's topics in ``--namespace`` and prints
one row per rule: PASS, FAIL or SKIP, the value observed and the bound. Exit 0 when nothing
FAILs, 1 otherwise, 2 on a usage error (one line). The rules are pure functions over the
recorded samples (:class:`Recording`); :func:`gather` records them from the graph.

Passive rules (names relative to the namespace):

- ``topic X``: ``imu`` (sensor_msgs/Imu) and ``joint_states`` (sensor_msgs/JointState) are
  there; ``wall_distance`` (sensor_msgs/Range), ``depth`` (sensor_msgs/FluidPressure) and
  ``/clock`` are optional (SKIP when absent); each with its type and one publisher.
- ``qos X``: the controllers subscribe reliable by default; a best-effort publisher FAILs with
  the controllers' parameter that makes them accept it (``imu_reliability:=best_effort``, ...).
- ``rate X``: the median stamp period within :data:`PERIOD_TOL` of ``control.period``;
  ``jitter X``: the 99th percentile of |period - median| within :data:`JITTER_FRACTION` of it.
- ``stamps X``: every stamp above the one before (per topic).
- ``stamp offset``: each joint_states stamp to the nearest imu stamp, within the controllers'
  default ``stamp_tolerance`` (:data:`STAMP_TOLERANCE_S`), beyond which a step waits for its
  ``join_timeout``.
- ``joint names``: every sample names the ``--joint-names`` (the controllers' ``joint_names``),
  one position each; ``joint positions``: finite (and within ``--position-range`` if given; the
  parameter file has no hip limits, and the nodes take positions modulo 2 pi); ``finite X``: no
  NaN or inf where the message has a number.
- ``imu covariance``: REP-145: element 0 = -1 means "not provided" (the orientation must be
  provided: the controllers need it); otherwise symmetric with a diagonal >= 0.
- ``imu quaternion``: |q| within :data:`QUATERNION_TOL` of 1 (SKIP when not provided).
- ``imu frame``: ``header.frame_id`` is ``--imu-frame`` (``base_link``).
- ``range conventions``: REP-117: min_range <= max_range, a known radiation_type, a reading
  in [min_range, max_range] or +inf (nothing in range), -inf (too close), NaN (invalid).
- ``depth conventions``: ``header.frame_id`` is ``depth_sensor`` (the frame whose offset in
  base_link turns the pressure into base_link's height), ``fluid_pressure`` an absolute pressure
  above zero (Pa), ``variance`` >= 0 (0: unknown).
- ``gravity at rest``: the median |linear_acceleration| (specific force) of the samples whose
  gyro reads under :data:`STILL_GYRO` within :data:`GRAVITY_TOL` of ``hydro.gravity``.

With ``--actuate`` it then answers each ``joint_states`` with a HipEfforts of
:data:`ACTUATE_EFFORT` x ``effort_limit`` (signs alternating) and a ThrusterCommand of
:data:`ACTUATE_THRUST` x ``thrusters.limit`` on T1..T4, both stamped with that joint_states'
stamp (the contract's echo), for :data:`ACTUATE_S` of robot time, then falls silent for
``command_timeout + thrust_hold + thrust_ramp`` + :data:`SILENCE_MARGIN_S`:

- ``effort follows``: per joint, the median effort in joint_states while commanded has the sign
  of ``--joint-signs`` x the command and lies within :data:`FOLLOW_TOL` of it (SKIP without an
  effort field);
- ``legs held``: after ``command_timeout`` of silence, the effort is the PD (15) with
  ``hip_motor.kp``/``kd`` to the position where the hold began, target velocity 0, clamped to
  ``effort_limit``, within :data:`HOLD_EFFORT_TOL`;
- ``thrust held``: the ``thrust_scale`` the driver reports on /diagnostics (the contract's
  diagnostics) is 1 until ``command_timeout + thrust_hold``, then ramps linearly to 0 over
  ``thrust_ramp``, within :data:`TIME_TOL_S` of silence; SKIP when the driver reports no
  ``thrust_scale`` (the applied thrust is on no other topic).

Silence is timed from the stamp of the last command sent, in robot time (the stamps), so the
check does not depend on how fast the wall clock runs. A lockstep driver (the sim bridge in
lockstep) waits for commands each step: check a driver running on its own clock (realtime).
"""

from __future__ import annotations

import argparse
import math
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from huhr_core.depth import DEPTH_FRAME
from huhr_core.errors import HuhrError
from huhr_core.graph import SENSORS, TOPIC_TYPES
from huhr_core.pd import pd_torque
from huhr_ros.mapping import DEFAULT_MAPPING

DEFAULT_NAMESPACE = "/huhr"
DEFAULT_DURATION_S = 5.0
DEFAULT_JOINT_NAMES = DEFAULT_MAPPING.joint_names
REQUIRED = ("imu", "joint_states")
"""Sensor topics a driver must publish; the others of huhr_core.graph.SENSORS are optional."""
RELIABILITY_PARAMETERS = {t: f"{t}_reliability" for t in SENSORS}
"""The controllers' parameter that makes them subscribe best effort to a sensor topic."""
DISCOVERY_S = 5.0
"""Wall seconds at most to let the graph show the driver's topics before listening."""
MATCH_S = 5.0
"""Wall seconds at most for the command publishers to match the driver's subscriptions (--actuate)."""

PERIOD_TOL = 0.05
"""The median stamp period within this fraction of control.period."""
JITTER_FRACTION = 0.25
"""p99 |period - median| within this fraction of control.period (5 ms at 20 ms): each stamp then
stays within a quarter period of its slot, well inside the controllers' stamp_tolerance."""
STAMP_TOLERANCE_S = 0.01
"""The controller nodes' default ``stamp_tolerance`` (docs/nodes.md, "Stamp join")."""
MIN_SAMPLES = 3
QUATERNION_TOL = 1e-3
COVARIANCE_SYMMETRY_TOL = 1e-9
"""|c_ij - c_ji| within this (relative to the largest |c|, at least 1)."""
STILL_GYRO = 0.05
"""rad/s: an IMU sample whose |angular_velocity| is under this counts as at rest."""
GRAVITY_TOL = 0.5
"""m/s^2: the median specific force at rest within this of hydro.gravity."""
ACTUATE_EFFORT = 0.1
"""The commanded hip torque, a fraction of hip_motor.effort_limit (signs alternate leg by leg)."""
ACTUATE_THRUST = 0.05
"""The commanded thrust on T1..T4, a fraction of thrusters.limit."""
ACTUATE_S = 1.0
"""Robot seconds of commands."""
SETTLE_STEPS = 3
"""Control periods after the first command before the effort must follow (transport, one step)."""
SILENCE_MARGIN_S = 1.5
"""Robot seconds observed past command_timeout + thrust_hold + thrust_ramp."""
FOLLOW_TOL = (0.2, 0.05)
"""The effort follows the command within 0.2 |command| + 0.05 N m."""
HOLD_EFFORT_TOL = (0.02, 0.05)
"""The hold effort within 0.02 effort_limit + 0.05 N m of the PD (15) to the hold position."""
TIME_TOL_S = 0.1
"""Robot seconds by which the driver's silence may differ from the check's (transport, a step)."""
SCALE_TOL = 0.01

NAMESPACE_RE = re.compile(r"^/([A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*)?$")
JOINT_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class DriverCheckError(HuhrError):
    """A bad option of ``huhr driver-check``."""


# --- samples ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class ImuSample:
    stamp_ns: int
    frame_id: str
    orientation: tuple[float, float, float, float]
    """x, y, z, w"""
    angular_velocity: tuple[float, float, float]
    linear_acceleration: tuple[float, float, float]
    orientation_covariance: tuple[float, ...]
    angular_velocity_covariance: tuple[float, ...]
    linear_acceleration_covariance: tuple[float, ...]


@dataclass(frozen=True)
class JointSample:
    stamp_ns: int
    names: tuple[str, ...]
    position: tuple[float, ...]
    velocity: tuple[float, ...]
    effort: tuple[float, ...]


@dataclass(frozen=True)
class RangeSample:
    stamp_ns: int
    frame_id: str
    radiation_type: int
    field_of_view: float
    min_range: float
    max_range: float
    range: float


@dataclass(frozen=True)
class DepthSample:
    stamp_ns: int
    frame_id: str
    fluid_pressure: float
    variance: float


@dataclass(frozen=True)
class DiagSample:
    stamp_ns: int
    name: str
    values: dict[str, str]


@dataclass(frozen=True)
class Publisher:
    node: str
    best_effort: bool


@dataclass
class Actuation:
    """What ``--actuate`` sent: the command values, and the stamps of the first and last command."""

    efforts: tuple[float, ...]
    thrust: tuple[float, ...]
    first_ns: int | None = None
    last_ns: int | None = None
    matched: bool = True
    """Both command publishers matched a subscription of the driver."""


@dataclass
class Recording:
    """Everything the rules judge: the graph as seen, and the samples in the order they came."""

    namespace: str
    types: dict[str, list[str]] = field(default_factory=dict)
    """Absolute topic name -> its types, as the graph lists them."""
    publishers: dict[str, list[Publisher]] = field(default_factory=dict)
    imu: list[ImuSample] = field(default_factory=list)
    joints: list[JointSample] = field(default_factory=list)
    ranges: list[RangeSample] = field(default_factory=list)
    depths: list[DepthSample] = field(default_factory=list)
    diagnostics: list[DiagSample] = field(default_factory=list)
    actuation: Actuation | None = None

    def name(self, topic: str) -> str:
        return topic if topic.startswith("/") else f"{self.namespace.rstrip('/')}/{topic}"


@dataclass(frozen=True)
class Limits:
    """The numbers of the parameter file (``from_params``: none is written here) and the options the rules need."""

    period_s: float
    gravity: float
    effort_limit: float
    thrust_limit: float
    kp: float
    kd: float
    command_timeout: float
    thrust_hold: float
    thrust_ramp: float
    joint_names: tuple[str, ...] = DEFAULT_JOINT_NAMES
    position_range: tuple[float, float] | None = None
    """[lo, hi) rad the positions must lie in; None: finite only (the nodes take them modulo 2 pi)."""
    joint_signs: tuple[int, ...] = tuple(int(x) for x in DEFAULT_MAPPING.joint_signs)
    """The controllers' joint_signs: the driver applies effort joint_signs[i] x tau_i."""
    imu_frame: str = DEFAULT_MAPPING.imu_frame_id

    @classmethod
    def from_params(cls, params: Any, **options: Any) -> Limits:
        m, s = params.hip_motor, params.safety
        return cls(period_s=params.control.period, gravity=params.hydro.gravity, effort_limit=m.effort_limit,
                   thrust_limit=params.thrusters.limit, kp=m.kp, kd=m.kd, command_timeout=s.command_timeout,
                   thrust_hold=s.thrust_hold, thrust_ramp=s.thrust_ramp, **options)

    @property
    def silence_s(self) -> float:
        return self.command_timeout + self.thrust_hold + self.thrust_ramp


PASS, FAIL, SKIP = "PASS", "FAIL", "SKIP"


@dataclass(frozen=True)
class Row:
    rule: str
    verdict: str
    observed: str
    bound: str


def _row(rule: str, ok: bool, observed: str, bound: str) -> Row:
    return Row(rule, PASS if ok else FAIL, observed, bound)


def _finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)


# --- passive rules ---------------------------------------------------------------------------

def rule_topics(rec: Recording) -> list[Row]:
    """Each contract topic: there (imu, joint_states) or absent (the optional ones), its type, one publisher."""
    rows = []
    for topic in (*SENSORS, "/clock"):
        name, want = rec.name(topic), TOPIC_TYPES[topic]
        types, pubs = rec.types.get(name), rec.publishers.get(name, [])
        rule, bound = f"topic {topic}", f"{want}, 1 publisher"
        if not types or not pubs:
            if topic in REQUIRED:
                rows.append(Row(rule, FAIL, f"no publisher on {name}", bound))
            else:
                rows.append(Row(rule, SKIP, f"no publisher on {name} (optional)", bound))
            continue
        rows.append(_row(rule, types == [want] and len(pubs) == 1,
                         f"{', '.join(types)}, {len(pubs)} publisher(s) ({', '.join(p.node for p in pubs)})", bound))
    return rows


def rule_qos(rec: Recording) -> list[Row]:
    """A best-effort sensor publisher never reaches the controllers' default reliable subscription."""
    rows = []
    for topic in SENSORS:
        pubs = rec.publishers.get(rec.name(topic), [])
        rule, bound = f"qos {topic}", "reliable (the controllers' default)"
        if not pubs:
            rows.append(Row(rule, SKIP, "no publisher", bound))
            continue
        weak = [p.node for p in pubs if p.best_effort]
        if weak:
            rows.append(Row(rule, FAIL, f"best effort ({', '.join(weak)}): start the controllers with "
                                        f"-p {RELIABILITY_PARAMETERS[topic]}:=best_effort", bound))
        else:
            rows.append(Row(rule, PASS, "reliable", bound))
    return rows


def _stamps(samples: Sequence[Any]) -> np.ndarray:
    return np.array([s.stamp_ns for s in samples], dtype=np.int64)


def _present(rec: Recording, topic: str) -> bool:
    return bool(rec.publishers.get(rec.name(topic)))


def rule_rate(topic: str, samples: Sequence[Any], lim: Limits, required: bool = True) -> list[Row]:
    """Median stamp period against control.period; p99 |period - median| against the jitter bound."""
    period_ms = lim.period_s * 1e3
    bound_rate = f"median {period_ms:g} ms +- {PERIOD_TOL * 100:g} %"
    bound_jitter = f"p99 |period - median| <= {JITTER_FRACTION * period_ms:g} ms"
    if len(samples) < MIN_SAMPLES:
        verdict = FAIL if required else SKIP
        text = f"{len(samples)} samples (at least {MIN_SAMPLES} needed)"
        return [Row(f"rate {topic}", verdict, text, bound_rate), Row(f"jitter {topic}", verdict, text, bound_jitter)]
    dt = np.diff(_stamps(samples)) / 1e6
    median = float(np.median(dt))
    jitter = float(np.percentile(np.abs(dt - median), 99))
    worst = float(np.max(np.abs(dt - median)))
    return [_row(f"rate {topic}", abs(median - period_ms) <= PERIOD_TOL * period_ms, f"median {median:.3f} ms of {dt.size}", bound_rate),
            _row(f"jitter {topic}", jitter <= JITTER_FRACTION * period_ms, f"p99 {jitter:.3f} ms, max {worst:.3f} ms", bound_jitter)]


def rule_stamps_increase(topic: str, samples: Sequence[Any]) -> Row:
    """Every stamp above the one before, in the order the samples came."""
    bound = "each stamp > the one before"
    if len(samples) < 2:
        return Row(f"stamps {topic}", SKIP, f"{len(samples)} samples", bound)
    dt = np.diff(_stamps(samples))
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        i = int(bad[0])
        return Row(f"stamps {topic}", FAIL, f"{bad.size} of {dt.size} not above the one before (first: {samples[i].stamp_ns} -> "
                                            f"{samples[i + 1].stamp_ns} ns)", bound)
    return Row(f"stamps {topic}", PASS, f"{dt.size} of {dt.size} increase", bound)


def rule_stamp_offset(imu: Sequence[ImuSample], joints: Sequence[JointSample]) -> Row:
    """Each joint_states stamp to the nearest imu stamp (the controllers join them by stamp)."""
    bound = f"max <= {STAMP_TOLERANCE_S * 1e3:g} ms (stamp_tolerance)"
    if not imu or not joints:
        return Row("stamp offset", SKIP, "no imu or no joint_states samples", bound)
    a = np.sort(_stamps(imu))
    offsets = []
    for t in _stamps(joints):
        i = int(np.searchsorted(a, t))
        near = [a[j] for j in (i - 1, i) if 0 <= j < a.size]
        offsets.append(min(abs(int(t) - int(n)) for n in near) / 1e6)
    off = np.array(offsets)
    return _row("stamp offset", float(off.max()) <= STAMP_TOLERANCE_S * 1e3,
                f"joint_states - imu: median {float(np.median(off)):.3f} ms, max {float(off.max()):.3f} ms", bound)


def rule_joint_names(joints: Sequence[JointSample], names: Sequence[str]) -> Row:
    """Every sample names the controllers' joints, with as many positions (and velocities, efforts, if any)."""
    bound = f"{', '.join(names)}"
    if not joints:
        return Row("joint names", SKIP, "no joint_states samples", bound)
    for s in joints:
        missing = [n for n in names if n not in s.names]
        if missing or len(set(s.names)) != len(s.names):
            why = f": no {', '.join(missing)}" if missing else ": a name twice"
            return Row("joint names", FAIL, f"{', '.join(s.names) or '(none)'}{why}", bound)
        n = len(s.names)
        if len(s.position) != n or len(s.velocity) not in (0, n) or len(s.effort) not in (0, n):
            return Row("joint names", FAIL, f"{n} names, {len(s.position)} positions, {len(s.velocity)} velocities, "
                                            f"{len(s.effort)} efforts", bound + ", one position each")
    return Row("joint names", PASS, f"{', '.join(joints[-1].names)} in {len(joints)} samples", bound)


def _joint_values(s: JointSample, names: Sequence[str], values: Sequence[float]) -> list[float] | None:
    index = {n: i for i, n in enumerate(s.names)}
    if any(n not in index for n in names) or len(values) != len(s.names):
        return None
    return [values[index[n]] for n in names]


def rule_joint_positions(joints: Sequence[JointSample], lim: Limits) -> Row:
    """The controllers' joints' positions: finite, and within the position range if one is given."""
    lo, hi = lim.position_range or (-math.inf, math.inf)
    bound = "finite" + (f", in [{lo:g}, {hi:g}) rad" if lim.position_range else "")
    got = [v for s in joints if (v := _joint_values(s, lim.joint_names, s.position)) is not None]
    if not got:
        return Row("joint positions", SKIP, "no sample with the joint names", bound)
    q = np.array(got, dtype=float)
    bad = ~np.isfinite(q) | (q < lo) | (q >= hi)
    finite = q[np.isfinite(q)]
    span = f"[{finite.min():.4g}, {finite.max():.4g}]" if finite.size else "none finite"
    if bad.any():
        return Row("joint positions", FAIL, f"{int(bad.sum())} of {q.size} outside (seen {span})", bound)
    return Row("joint positions", PASS, f"{q.size} in {span}", bound)


def _imu_numbers(s: ImuSample) -> dict[str, Sequence[float]]:
    return {"orientation": s.orientation, "angular_velocity": s.angular_velocity, "linear_acceleration": s.linear_acceleration,
            "orientation_covariance": s.orientation_covariance, "angular_velocity_covariance": s.angular_velocity_covariance,
            "linear_acceleration_covariance": s.linear_acceleration_covariance}


def rule_finite(topic: str, samples: Sequence[Any]) -> Row:
    """No NaN or inf in a number field (a Range reading may be +-inf or NaN: REP-117, rule_range)."""
    bound = "every number finite" + (" (range: REP-117)" if topic == "wall_distance" else "")
    if not samples:
        return Row(f"finite {topic}", SKIP, "no samples", bound)
    bad: dict[str, int] = {}
    for s in samples:
        if isinstance(s, ImuSample):
            fields = _imu_numbers(s)
        elif isinstance(s, JointSample):
            fields = {"position": s.position, "velocity": s.velocity, "effort": s.effort}
        elif isinstance(s, DepthSample):
            fields = {"fluid_pressure": [s.fluid_pressure], "variance": [s.variance]}
        else:
            fields = {"field_of_view": [s.field_of_view], "min_range": [s.min_range], "max_range": [s.max_range]}
        for key, values in fields.items():
            if not _finite(values):
                bad[key] = bad.get(key, 0) + 1
    if bad:
        return Row(f"finite {topic}", FAIL, "not finite: " + ", ".join(f"{k} in {n} of {len(samples)}" for k, n in bad.items()), bound)
    return Row(f"finite {topic}", PASS, f"{len(samples)} samples", bound)


def covariance_problem(c: Sequence[float], required: bool) -> str:
    """Why a 3x3 row-major covariance breaks REP-145, or '' (-1 in element 0: not provided)."""
    if len(c) != 9:
        return f"{len(c)} entries, not 9"
    if c[0] == -1.0:
        return "not provided (-1), but the controllers need it" if required else ""
    if not _finite(c):
        return "not finite"
    m = np.asarray(c, dtype=float).reshape(3, 3)
    if np.max(np.abs(m - m.T)) > COVARIANCE_SYMMETRY_TOL * max(1.0, float(np.max(np.abs(m)))):
        return "not symmetric"
    if np.any(np.diag(m) < 0):
        return f"diagonal {np.diag(m).tolist()} has a negative entry"
    return ""


def rule_imu_covariance(imu: Sequence[ImuSample]) -> Row:
    """REP-145: each covariance is -1 in element 0 (not provided: allowed for the gyro and the
    accelerometer) or symmetric with a diagonal >= 0."""
    bound = "REP-145: [0] = -1 (not provided) or symmetric, diagonal >= 0; orientation provided"
    if not imu:
        return Row("imu covariance", SKIP, "no imu samples", bound)
    for s in imu:
        for what, c, required in (("orientation", s.orientation_covariance, True),
                                  ("angular_velocity", s.angular_velocity_covariance, False),
                                  ("linear_acceleration", s.linear_acceleration_covariance, False)):
            problem = covariance_problem(c, required)
            if problem:
                return Row("imu covariance", FAIL, f"{what}_covariance at {s.stamp_ns} ns: {problem}", bound)
    last = imu[-1]
    absent = [w for w, c in (("gyro", last.angular_velocity_covariance), ("accelerometer", last.linear_acceleration_covariance))
              if c and c[0] == -1.0]
    return Row("imu covariance", PASS, f"{len(imu)} samples" + (f" ({', '.join(absent)} not provided)" if absent else ""), bound)


def rule_quaternion(imu: Sequence[ImuSample]) -> Row:
    bound = f"| |q| - 1 | <= {QUATERNION_TOL:g}"
    given = [s for s in imu if not (s.orientation_covariance and s.orientation_covariance[0] == -1.0)]
    if not given:
        return Row("imu quaternion", SKIP, "no samples with an orientation (covariance[0] = -1)" if imu else "no imu samples", bound)
    norms = np.array([math.sqrt(sum(v * v for v in s.orientation)) for s in given])
    err = np.abs(norms - 1.0)
    worst = float(np.nanmax(err)) if np.isfinite(err).any() else math.nan
    ok = bool(np.all(np.isfinite(err)) and worst <= QUATERNION_TOL)
    return _row("imu quaternion", ok, f"worst | |q| - 1 | = {worst:.3g} in {len(given)} samples"
                + ("" if np.all(np.isfinite(err)) else ", some not finite"), bound)


def rule_imu_frame(imu: Sequence[ImuSample], frame: str) -> Row:
    bound = f"frame_id {frame!r}"
    if not imu:
        return Row("imu frame", SKIP, "no imu samples", bound)
    frames = sorted({s.frame_id for s in imu})
    return _row("imu frame", frames == [frame], ", ".join(repr(f) for f in frames), bound)


RADIATION_TYPES = (0, 1)
"""sensor_msgs/Range: ULTRASOUND, INFRARED."""


def range_problem(s: RangeSample) -> str:
    """Why a Range sample breaks REP-117 (or the message's own definitions), or ''."""
    if s.radiation_type not in RADIATION_TYPES:
        return f"radiation_type {s.radiation_type} (ULTRASOUND = 0, INFRARED = 1)"
    if not (math.isfinite(s.min_range) and math.isfinite(s.max_range) and 0.0 <= s.min_range <= s.max_range):
        return f"min_range {s.min_range:g}, max_range {s.max_range:g}: not 0 <= min_range <= max_range"
    if not (math.isfinite(s.field_of_view) and s.field_of_view >= 0.0):
        return f"field_of_view {s.field_of_view:g}"
    if not s.frame_id:
        return "empty frame_id"
    r = s.range
    if math.isfinite(r) and not (s.min_range <= r <= s.max_range):
        return f"range {r:g} outside [{s.min_range:g}, {s.max_range:g}]: REP-117 wants +inf (nothing) or -inf (too close)"
    return ""


def rule_range(ranges: Sequence[RangeSample], present: bool) -> Row:
    bound = "REP-117: min <= max, a radiation_type, range in [min, max], +inf, -inf or NaN"
    if not ranges:
        return Row("range conventions", SKIP, "no wall_distance" if not present else "no wall_distance samples", bound)
    for s in ranges:
        problem = range_problem(s)
        if problem:
            return Row("range conventions", FAIL, f"at {s.stamp_ns} ns: {problem}", bound)
    kinds = {"finite": sum(math.isfinite(s.range) for s in ranges), "+inf": sum(s.range == math.inf for s in ranges),
             "-inf": sum(s.range == -math.inf for s in ranges), "NaN": sum(math.isnan(s.range) for s in ranges)}
    return Row("range conventions", PASS, ", ".join(f"{n} {k}" for k, n in kinds.items() if n), bound)


def depth_problem(s: DepthSample) -> str:
    """Why a FluidPressure sample of the depth sensor breaks the contract, or ''."""
    if s.frame_id != DEPTH_FRAME:
        return f"frame_id {s.frame_id!r}, not {DEPTH_FRAME!r}"
    if not (math.isfinite(s.fluid_pressure) and s.fluid_pressure > 0.0):
        return f"fluid_pressure {s.fluid_pressure:g} Pa: not an absolute pressure above zero"
    if not (math.isfinite(s.variance) and s.variance >= 0.0):
        return f"variance {s.variance:g}: not >= 0"
    return ""


def rule_depth(depths: Sequence[DepthSample], present: bool) -> Row:
    bound = f"frame_id {DEPTH_FRAME!r}, fluid_pressure > 0 Pa (absolute), variance >= 0"
    if not depths:
        return Row("depth conventions", SKIP, "no depth" if not present else "no depth samples", bound)
    for s in depths:
        problem = depth_problem(s)
        if problem:
            return Row("depth conventions", FAIL, f"at {s.stamp_ns} ns: {problem}", bound)
    p = np.array([s.fluid_pressure for s in depths])
    return Row("depth conventions", PASS, f"{p.size} samples, {float(p.min()):.6g} .. {float(p.max()):.6g} Pa", bound)


def rule_gravity(imu: Sequence[ImuSample], lim: Limits) -> Row:
    """The specific force at rest: |linear_acceleration| ~ g (the accelerometer reads minus gravity)."""
    bound = f"median |a| = {lim.gravity:g} +- {GRAVITY_TOL:g} m/s^2 while |w| < {STILL_GYRO:g} rad/s"
    if not imu:
        return Row("gravity at rest", SKIP, "no imu samples", bound)
    if all(s.linear_acceleration_covariance and s.linear_acceleration_covariance[0] == -1.0 for s in imu):
        return Row("gravity at rest", SKIP, "no accelerometer (linear_acceleration_covariance[0] = -1)", bound)
    still = [s for s in imu if _finite(s.angular_velocity) and _finite(s.linear_acceleration)
             and math.hypot(*s.angular_velocity) < STILL_GYRO]
    if len(still) < MIN_SAMPLES:
        return Row("gravity at rest", SKIP, f"the robot is not still ({len(still)} of {len(imu)} samples)", bound)
    a = float(np.median([math.hypot(*s.linear_acceleration) for s in still]))
    return _row("gravity at rest", abs(a - lim.gravity) <= GRAVITY_TOL, f"{a:.3f} m/s^2 over {len(still)} samples", bound)


def passive_rules(rec: Recording, lim: Limits) -> list[Row]:
    rows = rule_topics(rec) + rule_qos(rec)
    by_topic: dict[str, Sequence[Any]] = {"imu": rec.imu, "joint_states": rec.joints, "wall_distance": rec.ranges, "depth": rec.depths}
    for topic in SENSORS:
        if topic not in REQUIRED and not _present(rec, topic):
            continue
        rows += rule_rate(topic, by_topic[topic], lim, required=topic in REQUIRED)
        rows.append(rule_stamps_increase(topic, by_topic[topic]))
    rows.append(rule_stamp_offset(rec.imu, rec.joints))
    rows += [rule_joint_names(rec.joints, lim.joint_names), rule_joint_positions(rec.joints, lim)]
    rows += [rule_finite(topic, by_topic[topic]) for topic in SENSORS if topic in REQUIRED or _present(rec, topic)]
    rows += [rule_imu_covariance(rec.imu), rule_quaternion(rec.imu), rule_imu_frame(rec.imu, lim.imu_frame),
             rule_range(rec.ranges, _present(rec, "wall_distance")), rule_depth(rec.depths, _present(rec, "depth")),
             rule_gravity(rec.imu, lim)]
    return rows


# --- actuation rules -------------------------------------------------------------------------

def command_efforts(lim: Limits) -> tuple[float, ...]:
    """The small hip torques --actuate sends: ACTUATE_EFFORT x effort_limit, signs alternating."""
    e = ACTUATE_EFFORT * lim.effort_limit
    return tuple(e if i % 2 == 0 else -e for i in range(len(lim.joint_names)))


def command_thrust(lim: Limits) -> tuple[float, ...]:
    """The small thrusts --actuate sends: ACTUATE_THRUST x thrusters.limit on T1..T4."""
    t = ACTUATE_THRUST * lim.thrust_limit
    return (t, t, t, t, 0.0, 0.0, 0.0, 0.0)


def _efforts_of(joints: Sequence[JointSample], names: Sequence[str]) -> list[tuple[int, list[float], list[float], list[float]]]:
    """(stamp, q, dq, effort) of the samples that name every joint and carry efforts (dq 0 when absent)."""
    out = []
    for s in joints:
        q, e = _joint_values(s, names, s.position), _joint_values(s, names, s.effort)
        dq = _joint_values(s, names, s.velocity) if s.velocity else [0.0] * len(names)
        if q is not None and e is not None and dq is not None:
            out.append((s.stamp_ns, q, dq, e))
    return out


def _unobservable(joints: Sequence[JointSample], names: Sequence[str]) -> str:
    """Why the effort cannot be judged ('' when it can): no effort field, or no sample naming the joints."""
    if not any(s.effort for s in joints):
        return "joint_states carries no effort: not observable"
    if not _efforts_of(joints, names):
        return "no joint_states sample names the --joint-names (see joint names)"
    return ""


def rule_effort_follows(joints: Sequence[JointSample], act: Actuation, lim: Limits) -> Row:
    """Per joint, the median effort while commanded: the command's sign, within FOLLOW_TOL of it."""
    rel, absolute = FOLLOW_TOL
    bound = f"sign of the command, |median - command| <= {rel:g} |command| + {absolute:g} N m"
    if not act.matched or act.first_ns is None or act.last_ns is None:
        return Row("effort follows", FAIL, "no command went out: the driver does not subscribe to hip_efforts and thrust", bound)
    start = act.first_ns + round(SETTLE_STEPS * lim.period_s * 1e9)
    unobservable = _unobservable(joints, lim.joint_names)
    if unobservable:
        return Row("effort follows", SKIP, unobservable, bound)
    window = [e for t, _, _, e in _efforts_of(joints, lim.joint_names) if start <= t <= act.last_ns]
    if not window:
        return Row("effort follows", FAIL, "no joint_states sample while commanded", bound)
    median = np.median(np.array(window, dtype=float), axis=0)
    cmd = np.array(act.efforts, dtype=float) * np.array(lim.joint_signs, dtype=float)  # in the driver's direction
    err = np.abs(median - cmd)
    ok = bool(np.all(np.sign(median) == np.sign(cmd)) and np.all(err <= rel * np.abs(cmd) + absolute))
    worst = int(np.argmax(err - rel * np.abs(cmd)))
    return _row("effort follows", ok, f"median {np.round(median, 3).tolist()} N m for {np.round(cmd, 3).tolist()} "
                                      f"({len(window)} samples; worst {lim.joint_names[worst]})", bound)


def rule_legs_held(joints: Sequence[JointSample], act: Actuation, lim: Limits) -> Row:
    """After command_timeout of silence, the effort is the PD (15) to where the hold began.

    The hold position is one of the positions seen within TIME_TOL_S of the timeout, and the PD
    is taken on the same sample's or the one before's position (a driver that publishes the
    effort applied over the last step); the best pair is judged."""
    rel, absolute = HOLD_EFFORT_TOL
    tol = rel * lim.effort_limit + absolute
    bound = f"PD (kp {lim.kp:g}, kd {lim.kd:g}) to the hold position, within {tol:.3g} N m"
    if act.last_ns is None:
        return Row("legs held", FAIL, "no command went out", bound)
    unobservable = _unobservable(joints, lim.joint_names)
    if unobservable:
        return Row("legs held", SKIP, unobservable, bound)
    rows = _efforts_of(joints, lim.joint_names)
    ns = 1e9
    timeout_ns = act.last_ns + round(lim.command_timeout * ns)
    tol_ns = round(TIME_TOL_S * ns)
    end_ns = act.last_ns + round(lim.silence_s * ns)
    rows = [r for r in rows if _finite(r[1]) and _finite(r[2]) and _finite(r[3])]  # the finite rule judges the others
    candidates = [q for t, q, _, _ in rows if abs(t - timeout_ns) <= tol_ns]
    checked = [i for i, (t, *_rest) in enumerate(rows) if timeout_ns + 2 * tol_ns <= t <= end_ns and i > 0]
    if not candidates or len(checked) < MIN_SAMPLES:
        return Row("legs held", FAIL, f"{len(checked)} joint_states samples in the silence (the driver stopped publishing?)", bound)
    best = math.inf
    for q_hold in candidates:
        for lag in (0, 1):
            worst = 0.0
            for i in checked:
                _, q, dq, _ = rows[i - lag]
                e = np.array(rows[i][3], dtype=float)
                pd = pd_torque(q_hold, np.zeros(len(q)), q, dq, lim.kp, lim.kd, lim.effort_limit)
                worst = max(worst, float(np.max(np.abs(e - pd))))
            best = min(best, worst)
    return _row("legs held", best <= tol, f"max |effort - PD| = {best:.3g} N m over {len(checked)} samples", bound)


def expected_thrust_scale(silence_s: float, lim: Limits) -> float:
    """The contract's factor on the last thrust after ``silence_s`` of command silence."""
    into_ramp = silence_s - lim.command_timeout - lim.thrust_hold
    if into_ramp <= 0:
        return 1.0
    if lim.thrust_ramp <= 0 or into_ramp >= lim.thrust_ramp:
        return 0.0
    return 1.0 - into_ramp / lim.thrust_ramp


def driver_scales(diags: Sequence[DiagSample], namespace: str) -> list[tuple[int, float]]:
    """(stamp, thrust_scale) from the driver's /diagnostics status (the one in ``namespace`` if several)."""
    having = [d for d in diags if "thrust_scale" in d.values]
    prefix = namespace.rstrip("/") + "/"
    mine = [d for d in having if d.name.startswith(prefix)] or having
    names = sorted({d.name for d in mine})
    out = []
    for d in mine:
        if d.name != names[0]:
            continue
        try:
            out.append((d.stamp_ns, float(d.values["thrust_scale"])))
        except ValueError:
            out.append((d.stamp_ns, math.nan))
    return out


def rule_thrust_held(diags: Sequence[DiagSample], act: Actuation, lim: Limits, namespace: str) -> Row:
    """The driver's thrust_scale follows the contract: 1, then the ramp, then 0 (within TIME_TOL_S)."""
    c, h, r = lim.command_timeout, lim.thrust_hold, lim.thrust_ramp
    bound = f"1 until {c + h:g} s of silence, then to 0 over {r:g} s (+- {TIME_TOL_S:g} s)"
    if act.last_ns is None:
        return Row("thrust held", FAIL, "no command went out", bound)
    scales = driver_scales(diags, namespace)
    if not scales:
        return Row("thrust held", SKIP, "the driver reports no thrust_scale on /diagnostics: the applied thrust is on no topic", bound)
    until = act.last_ns + round((lim.silence_s + SILENCE_MARGIN_S) * 1e9)
    seen = [((t - act.last_ns) / 1e9, s) for t, s in scales if act.last_ns <= t <= until]
    phases = {"held": 0, "ramp": 0, "zero": 0}
    for s, value in seen:
        lo = expected_thrust_scale(s + TIME_TOL_S, lim) - SCALE_TOL
        hi = expected_thrust_scale(s - TIME_TOL_S, lim) + SCALE_TOL
        if not (math.isfinite(value) and lo <= value <= hi):
            return Row("thrust held", FAIL, f"thrust_scale {value:g} after {s:.3f} s of silence "
                                            f"(expected {expected_thrust_scale(s, lim):.3g})", bound)
        if c + TIME_TOL_S < s < c + h - TIME_TOL_S:
            phases["held"] += 1
        elif c + h + TIME_TOL_S < s < c + h + r - TIME_TOL_S:
            phases["ramp"] += 1
        elif s > c + h + r + TIME_TOL_S:
            phases["zero"] += 1
    missing = [k for k, n in phases.items() if n == 0 and (k != "ramp" or r > 2 * TIME_TOL_S) and (k != "held" or h > 2 * TIME_TOL_S)]
    if missing:
        return Row("thrust held", FAIL, f"no report in the {', '.join(missing)} phase ({len(seen)} reports in the silence)", bound)
    return Row("thrust held", PASS, f"{len(seen)} reports: " + ", ".join(f"{n} {k}" for k, n in phases.items()), bound)


def actuation_rules(rec: Recording, lim: Limits) -> list[Row]:
    act = rec.actuation
    if act is None:
        return []
    return [rule_effort_follows(rec.joints, act, lim), rule_legs_held(rec.joints, act, lim),
            rule_thrust_held(rec.diagnostics, act, lim, rec.namespace)]


def judge(rec: Recording, lim: Limits) -> list[Row]:
    """Every row: the passive rules, then those of --actuate if it ran."""
    return passive_rules(rec, lim) + actuation_rules(rec, lim)


def format_rows(rows: Sequence[Row]) -> str:
    table = [("rule", "result", "observed", "bound")] + [(r.rule, r.verdict, r.observed, r.bound) for r in rows]
    widths = [max(len(t[i]) for t in table) for i in range(3)]
    lines = ["  ".join([t[0].ljust(widths[0]), t[1].ljust(widths[1]), t[2].ljust(widths[2]), t[3]]).rstrip() for t in table]
    counts = {v: sum(r.verdict == v for r in rows) for v in (PASS, FAIL, SKIP)}
    lines.append(", ".join(f"{n} {v}" for v, n in counts.items()))
    return "\n".join(lines)


# --- gathering -------------------------------------------------------------------------------

def _imu_sample(m: Any) -> ImuSample:
    o, w, a = m.orientation, m.angular_velocity, m.linear_acceleration
    return ImuSample(_stamp(m.header.stamp), str(m.header.frame_id), (o.x, o.y, o.z, o.w), (w.x, w.y, w.z), (a.x, a.y, a.z),
                     tuple(float(v) for v in m.orientation_covariance), tuple(float(v) for v in m.angular_velocity_covariance),
                     tuple(float(v) for v in m.linear_acceleration_covariance))


def _joint_sample(m: Any) -> JointSample:
    return JointSample(_stamp(m.header.stamp), tuple(str(n) for n in m.name), tuple(float(v) for v in m.position),
                       tuple(float(v) for v in m.velocity), tuple(float(v) for v in m.effort))


def _range_sample(m: Any) -> RangeSample:
    return RangeSample(_stamp(m.header.stamp), str(m.header.frame_id), int(m.radiation_type), float(m.field_of_view),
                       float(m.min_range), float(m.max_range), float(m.range))


def _depth_sample(m: Any) -> DepthSample:
    return DepthSample(_stamp(m.header.stamp), str(m.header.frame_id), float(m.fluid_pressure), float(m.variance))


def _stamp(t: Any) -> int:
    return int(t.sec) * 1_000_000_000 + int(t.nanosec)


def _subscription_qos(pubs: Sequence[Publisher]) -> Any:
    """Reliable unless a publisher is best effort (then best effort, which matches both); keep last 1,000."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    reliability = ReliabilityPolicy.BEST_EFFORT if any(p.best_effort for p in pubs) else ReliabilityPolicy.RELIABLE
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=reliability, durability=DurabilityPolicy.VOLATILE)


def _read_graph(node: Any, rec: Recording) -> None:
    from rclpy.qos import ReliabilityPolicy

    rec.types = {n: list(t) for n, t in node.get_topic_names_and_types()}
    me = node.get_name()
    for topic in (*SENSORS, "/clock"):
        name = rec.name(topic)
        infos = [i for i in node.get_publishers_info_by_topic(name) if i.node_name != me]
        rec.publishers[name] = [Publisher(f"{i.node_namespace.rstrip('/')}/{i.node_name}",
                                          i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT) for i in infos]


def gather(namespace: str, duration: float, lim: Limits, actuate: bool) -> Recording:
    """Listen to the driver for ``duration`` wall seconds (then, with ``actuate``, command and fall silent)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import FluidPressure, Imu, JointState, Range

    from huhr_ros.processes import Graph

    rec = Recording(namespace)
    graph = Graph(f"huhr_driver_check_{int(time.time() * 1000) % 100000}")
    try:
        node = graph.node

        def required_seen() -> bool:
            _read_graph(node, rec)
            return all(rec.publishers.get(rec.name(t)) for t in REQUIRED)

        graph.spin_until(required_seen, DISCOVERY_S)
        _read_graph(node, rec)
        makers: dict[str, tuple[type, Callable[[Any], Any], list]] = {
            "imu": (Imu, _imu_sample, rec.imu), "joint_states": (JointState, _joint_sample, rec.joints),
            "wall_distance": (Range, _range_sample, rec.ranges), "depth": (FluidPressure, _depth_sample, rec.depths)}
        for topic, (cls, convert, into) in makers.items():
            name = rec.name(topic)
            if rec.types.get(name) == [TOPIC_TYPES[topic]]:
                node.create_subscription(cls, name, lambda m, c=convert, o=into: o.append(c(m)), _subscription_qos(rec.publishers[name]))

        def on_diag(msg: Any) -> None:
            t = _stamp(msg.header.stamp)
            for s in msg.status:
                rec.diagnostics.append(DiagSample(t, str(s.name), {str(kv.key): str(kv.value) for kv in s.values}))

        if actuate:
            node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, _subscription_qos([]))
        graph.spin_for(duration)
        if actuate:
            rec.actuation = _actuate(graph, rec, lim)
        _read_graph(node, rec)
    finally:
        graph.close()
    return rec


def _actuate(graph: Any, rec: Recording, lim: Limits) -> Actuation:
    """Echo each joint_states stamp in small commands for ACTUATE_S, then stay silent and listen."""
    from huhr_msgs.msg import HipEfforts, ThrusterCommand
    from huhr_ros import qos
    from huhr_ros.msgs import time_from_ns

    act = Actuation(command_efforts(lim), command_thrust(lim))
    node = graph.node
    pub_e = node.create_publisher(HipEfforts, rec.name("hip_efforts"), qos.CONTROL)
    pub_t = node.create_publisher(ThrusterCommand, rec.name("thrust"), qos.CONTROL)
    if not graph.spin_until(lambda: pub_e.get_subscription_count() > 0 and pub_t.get_subscription_count() > 0, MATCH_S):
        act.matched = False
        return act
    answered = [len(rec.joints)]
    end_ns: list[int | None] = [None]

    def answer() -> bool:
        while answered[0] < len(rec.joints):
            stamp = rec.joints[answered[0]].stamp_ns
            answered[0] += 1
            if act.first_ns is None:
                act.first_ns, end_ns[0] = stamp, stamp + round(ACTUATE_S * 1e9)
            if act.last_ns is not None and stamp <= act.last_ns:
                continue
            e = HipEfforts()
            e.header.stamp = time_from_ns(stamp)
            e.effort = [float(v) for v in act.efforts]
            t = ThrusterCommand()
            t.header.stamp = time_from_ns(stamp)
            t.header.frame_id = "base_link"
            t.thrust = [float(v) for v in act.thrust]
            pub_e.publish(e)
            pub_t.publish(t)
            act.last_ns = stamp
            if end_ns[0] is not None and stamp >= end_ns[0]:
                return True
        return False

    wall = 3 * (ACTUATE_S + lim.silence_s + SILENCE_MARGIN_S) + 5.0
    graph.spin_until(answer, wall)
    if act.last_ns is None:
        return act
    quiet_until = act.last_ns + round((lim.silence_s + SILENCE_MARGIN_S) * 1e9)
    graph.spin_until(lambda: bool(rec.joints) and rec.joints[-1].stamp_ns >= quiet_until, wall)
    graph.spin_for(0.2)  # the last /diagnostics of the silence
    return act


# --- the command -----------------------------------------------------------------------------

def _check_options(args: argparse.Namespace) -> tuple[str, float, tuple[str, ...], tuple[float, float] | None, tuple[int, ...]]:
    ns = args.namespace.rstrip("/") or "/"
    if not NAMESPACE_RE.match(ns):
        raise DriverCheckError(f"--namespace {args.namespace!r}: must be an absolute ROS namespace such as /huhr "
                               "(/-separated names of letters, digits and _, not starting with a digit)")
    if not (math.isfinite(args.duration) and 0 < args.duration <= 3600):
        raise DriverCheckError(f"--duration {args.duration!r}: must be a number of seconds in (0, 3600]")
    names = tuple(n.strip() for n in args.joint_names.split(","))
    if not all(JOINT_NAME_RE.match(n) for n in names) or len(set(names)) != len(names):
        raise DriverCheckError(f"--joint-names {args.joint_names!r}: must be distinct names separated by commas (hip_1,...,hip_6)")
    if len(names) != len(DEFAULT_JOINT_NAMES):
        raise DriverCheckError(f"--joint-names {args.joint_names!r}: must name {len(DEFAULT_JOINT_NAMES)} joints, one per leg")
    span = None
    if args.position_range is not None:
        lo, hi = args.position_range
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise DriverCheckError(f"--position-range {lo!r} {hi!r}: must be two finite numbers of rad, LO < HI")
        span = (float(lo), float(hi))
    try:
        signs = tuple(int(v) for v in args.joint_signs.split(","))
    except ValueError:
        signs = ()
    if len(signs) != len(names) or any(v not in (1, -1) for v in signs):
        raise DriverCheckError(f"--joint-signs {args.joint_signs!r}: must be {len(names)} values, each 1 or -1, separated by commas")
    return ns, float(args.duration), names, span, signs


def run(args: argparse.Namespace) -> int:
    from huhr_core.params import load_params

    ns, duration, names, position_range, signs = _check_options(args)
    lim = Limits.from_params(load_params(args.params), joint_names=names, position_range=position_range, joint_signs=signs,
                             imu_frame=args.imu_frame)
    what = f"{duration:g} s" + (f", then {ACTUATE_S:g} s of commands and {lim.silence_s + SILENCE_MARGIN_S:g} s of silence"
                                if args.actuate else "")
    print(f"huhr driver-check: {ns}, listening {what}", flush=True)
    rows = judge(gather(ns, duration, lim, args.actuate), lim)
    print(format_rows(rows), flush=True)
    return 1 if any(r.verdict == FAIL for r in rows) else 0


def add_parser(sub: Any) -> None:
    """Register ``huhr driver-check``."""
    p = sub.add_parser("driver-check", help="check a live driver against the driver contract (PASS/FAIL/SKIP per rule)")
    p.add_argument("--namespace", default=DEFAULT_NAMESPACE, help="the driver's namespace")
    p.add_argument("--duration", type=float, default=DEFAULT_DURATION_S, help="wall seconds to listen")
    p.add_argument("--actuate", action="store_true",
                   help="THE ROBOT RESTRAINED: send small hip torques and thrusts, then fall silent, and check the response")
    p.add_argument("--joint-names", default=",".join(DEFAULT_JOINT_NAMES), help="the controllers' joint_names, comma-separated")
    p.add_argument("--joint-signs", default="1,1,1,1,1,1", help="the controllers' joint_signs, comma-separated (each 1 or -1)")
    p.add_argument("--position-range", type=float, nargs=2, metavar=("LO", "HI"), default=None,
                   help="rad: the joint positions lie in [LO, HI) (default: any finite value; the sim bridge's: 0 6.2832)")
    p.add_argument("--imu-frame", default="base_link", help="the controllers' imu_frame_id: the IMU's header.frame_id")
    p.add_argument("--params", default=None, help="parameter file (default: the installed one)")
    p.set_defaults(func=run)
