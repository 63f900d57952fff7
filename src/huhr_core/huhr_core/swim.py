"""The swim controller (the paper's Fig. 2 "cruising", beyond its Sec. III): the robot on its
thrusters alone, legs stowed, from lift-off to a pressed landing on a target plane. Pure: no ROS.

Two phases (``SwimPhase``), driven from outside by GaitMode's bits in mode SWIM (docs/swim.md):

    CRUISE  hold the height z_land (``swim.cruise_height``), pitch ``target_pitch`` (0: the mode
            switcher's swims are level, ``phase_and_target``), roll 0 and heading psi_d, and swim forward at a
            speed that falls as the forward range d nears the landing distance D_land; c1 of
            (21) in SWIM is d <= D_land and starts
    LAND    rotate toward the target plane's pitch theta_bar, stopping ``approach_pitch_offset``
            short of it so that the range ray still meets the plane, close in along -n at a bounded
            speed, and at touchdown rotate the rest of the way and press with ``press_force``.

Control laws, all in the world frame (ENU) and turned into the paper body frame at the end:

    height     F_z = k_z (z_r - z^) + c_z (dz_r - dz^) + I_z,   z_r slewing to z_land at ``lift_rate``
    forward    F_f = k_v (v_d - v^) + I_v,   v_d = clip(k_b (d^ - D_land), v_app, v_cruise), v^ = -dd^/dt
    normal     F_n = k_v (v_d,n - v^_n) toward the plane, v_d,n = clip(k_b (h^ - h_goal), v_app, v_close);
               after touchdown F_n = press_force
    attitude   M = -k_R e_R - k_w w - I_R,   e_R = 1/2 vee(R_d^T R - R^T R_d)  (the geometric SO(3) error)

with R_d = Rot(psi_d about n(theta_r)) Rot_y(theta_r nose-up), the pose of ``sim.pose_on_plane`` on a
plane of pitch theta_r, and theta_r slewing at ``pitch_rate``. z^, dz^ and the normal distance h^
come from second-order observers of the measured z and h = d (-x_b . n) (d the range along body x).
The request adds the cancellation of the restoring wrench g(t) of (8) (huhr_core.restoring) and of
the legs' weight about the centre of mass at their hip targets, and huhr_core.allocation's Allocator
turns it into T1..T8 with the moments first (attitude before translation when thrust runs short).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from huhr_core.allocation import FORCE_AXES, MOMENT_AXES, AllocationResult, Allocator
from huhr_core.attitude import BodyAttitude, plane_normal
from huhr_core.frames import vector_to_paper
from huhr_core.geometry import N_LEGS, hip_positions, thrust_matrix
from huhr_core.params import Params
from huhr_core.pd import pd_torque
from huhr_core.restoring import restoring_wrench_from_up

SWIM_PRIORITY: tuple[tuple[int, ...], ...] = (MOMENT_AXES, FORCE_AXES)
"""Allocation order while swimming: a free-floating body must keep its attitude first."""


class SwimPhase(IntEnum):
    """The phase of the swim controller (module docstring)."""

    CRUISE = 0
    LAND = 1


@dataclass(frozen=True)
class SwimOutput:
    """One control step of the swim controller.

    wrench: the body wrench [F; M] (6,) asked of the thrusters, paper body frame (huhr_core.frames),
        restoring wrench g(t) of (8) included; thrust, saturated: its allocation onto T1..T8;
    hip_targets: q_i^d (6,) for the hip PD (15); touched: the legs have reached the plane (latched);
    pressed: touched, within ``swim.press_pitch_tolerance`` of theta_bar for ``swim.press_settle`` s;
    z, z_rate: the height observer; normal_distance: h^ (m, nan while the ray does not meet the
    plane or outside LAND); held: the inputs were not usable and this is the previous step's output.
    """

    wrench: NDArray[np.float64]
    thrust: NDArray[np.float64]
    saturated: NDArray[np.bool_]
    hip_targets: NDArray[np.float64]
    touched: bool
    pressed: bool
    z: float
    z_rate: float
    normal_distance: float
    unallocated: NDArray[np.float64]
    """The part of ``wrench`` the thrusters could not give (as huhr_core.allocation.AllocationResult)."""
    held: bool = False

    @property
    def requested(self) -> NDArray[np.float64]:
        """The wrench asked of the thrusters (AllocationResult's name for it: a ThrusterCommand carries both)."""
        return self.wrench


class Observer:
    """Second-order observer of a measured position and its rate, poles at -bandwidth (double):
    predict x^ += v^ dt, correct by the residual r with gains 2 w dt and w^2 dt (alpha-beta form).
    A non-finite or missing measurement only predicts; the first finite one initialises it."""

    def __init__(self, bandwidth: float) -> None:
        self.bandwidth = float(bandwidth)
        self.x = math.nan
        self.v = 0.0

    @property
    def ready(self) -> bool:
        return math.isfinite(self.x)

    def reset(self, x: float = math.nan, v: float = 0.0) -> None:
        self.x, self.v = float(x), float(v)

    def update(self, dt: float, measured: float) -> None:
        if not self.ready:
            if math.isfinite(measured):
                self.reset(measured)
            return
        self.x += self.v * dt
        if math.isfinite(measured):
            w = self.bandwidth
            r = measured - self.x
            self.x += min(2.0 * w * dt, 1.0) * r
            self.v += w * w * dt * r


def _rodrigues(axis: NDArray[np.float64], angle: float) -> NDArray[np.float64]:
    """Rotation matrix of ``angle`` about the unit vector ``axis``."""
    x, y, z = axis.tolist()
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    rot: NDArray[np.float64] = np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)
    return rot


def desired_rotation(pitch: float, heading: float) -> NDArray[np.float64]:
    """World-from-body rotation R_d of base_link at pitch ``pitch`` (nose up) and heading ``heading``
    in the plane of that pitch, roll 0: the orientation ``sim.pose_on_plane`` gives on such a plane."""
    c, s = math.cos(pitch), math.sin(pitch)
    nose_up = np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])  # REP-103 pitch -theta about world y
    rot: NDArray[np.float64] = _rodrigues(plane_normal(pitch), heading) @ nose_up
    return rot


def attitude_error(r: NDArray[np.float64], r_d: NDArray[np.float64]) -> NDArray[np.float64]:
    """e_R = 1/2 vee(R_d^T R - R^T R_d) in base_link: about each body axis, the sine-like angle by
    which R is turned past R_d (zero at R = R_d; |e_R| = sin of the angle between them)."""
    e = r_d.T @ r
    e = 0.5 * (e - e.T)
    return np.array([e[2, 1], e[0, 2], e[1, 0]])


def contact_distance(params: Params, pitch_gap: float) -> float:
    """m: the distance from the centre of mass to a plane at which the first leg touches it, with all
    legs at the landing posture q = pi (pointing at the plane) and the body pitched ``pitch_gap`` short
    of the plane's pitch: the end legs' hips d1 along the body, their tips ``ride_height`` below it."""
    return params.legs.hip_x * abs(math.sin(pitch_gap)) + params.ride_height * math.cos(pitch_gap)


def leg_weight_moment(params: Params, hip_angles: ArrayLike, up_body: ArrayLike) -> NDArray[np.float64]:
    """N m, paper body frame: the moment of the legs' weight about base_link's origin with the legs at
    ``hip_angles``, where the restoring wrench (8) puts all of the weight. Each C-leg's centre of mass
    is its semicircle's centroid: l_r down the diameter from the hip and 2 l_r / pi behind it at q = pi."""
    l_r = params.legs.radius
    a = np.asarray(hip_angles, dtype=float) - math.pi  # rotation of the leg about base_link +y from its q = pi pose
    cx, cz = -2.0 * l_r / math.pi, -l_r
    centroid_ros = np.column_stack([cx * np.cos(a) + cz * np.sin(a), np.zeros(N_LEGS), -cx * np.sin(a) + cz * np.cos(a)])
    r = hip_positions(params) + vector_to_paper(centroid_ros)
    weight = params.legs.mass * params.hydro.gravity * np.asarray(up_body, dtype=float)
    moment: NDArray[np.float64] = -np.cross(r, weight).sum(axis=0)
    return moment


def phase_and_target(c1: bool, wall_pitch: float) -> tuple[SwimPhase, float]:
    """In mode SWIM, what GaitMode says to do: LAND toward the target plane's pitch once c1 has come
    (huhr_core.mode), else CRUISE, level (the swim is level whatever plane it left)."""
    return (SwimPhase.LAND, float(wall_pitch)) if c1 else (SwimPhase.CRUISE, 0.0)


def swim_hip_targets(params: Params, phase: SwimPhase) -> NDArray[np.float64]:
    """q_i^d of a phase: ``swim.stow_angle`` cruising, ``swim.land_angle`` landing (q = pi: each leg
    points at the plane, mid-stance); the cpg node publishes them in SWIM."""
    s = params.swim
    return np.full(N_LEGS, s.land_angle if phase == SwimPhase.LAND else s.stow_angle)


class SwimController:
    """The swim controller (module docstring); deterministic from time-stamped inputs."""

    def __init__(self, params: Params) -> None:
        self.set_params(params)
        self.reset()

    def set_params(self, params: Params) -> None:
        """Take new parameters (a node's set_parameters): the allocation, the centre of buoyancy and the
        legs' targets are built again; the observers and the integrals go on."""
        self.params = params
        self.s = params.swim
        self.allocator = Allocator(thrust_matrix(params), params.thrusters.limit, priority=SWIM_PRIORITY)
        self.r_b = vector_to_paper(params.hydro.center_of_buoyancy)
        self._hips = {phase: swim_hip_targets(params, phase) for phase in SwimPhase}

    def reset(self) -> None:
        """Back to the state before the first update (the next update takes its inputs as the start)."""
        s = self.s
        self.z_obs = Observer(s.filter_bandwidth)
        self.d_obs = Observer(s.filter_bandwidth)
        self.h_obs = Observer(s.filter_bandwidth)
        self.t: float | None = None
        self.t0 = math.nan
        self.phase: SwimPhase | None = None
        self.z_ref = math.nan
        self.pitch_ref = math.nan
        self.i_z = 0.0
        self.i_v = 0.0
        self.i_att = np.zeros(3)
        self.touched = False
        self.t_touch = math.nan
        self.t_aligned = math.nan
        self.t_seen = math.nan
        self.last: SwimOutput | None = None

    # --------------------------------------------------------------------------------- hips
    def hip_targets(self, phase: SwimPhase) -> NDArray[np.float64]:
        """q_i^d of a phase: ``swim.stow_angle`` cruising, ``swim.land_angle`` landing (q = pi: each leg
        points at the plane, mid-stance)."""
        return self._hips[SwimPhase(phase)].copy()

    def hip_efforts(self, phase: SwimPhase, q: ArrayLike, dq: ArrayLike) -> NDArray[np.float64]:
        """The hip PD (15) toward the phase's targets (huhr_core.pd, the parameter file's gains)."""
        m = self.params.hip_motor
        return pd_torque(self.hip_targets(phase), np.zeros(N_LEGS), q, dq, m.kp, m.kd, m.effort_limit)

    # --------------------------------------------------------------------------------- update
    def update(
        self,
        t: float,
        phase: SwimPhase,
        attitude: BodyAttitude,
        gyro: ArrayLike,
        z: float,
        range_: float,
        target_pitch: float,
        desired_heading: float,
        hip_angles: ArrayLike | None = None,
    ) -> SwimOutput:
        """One control step at sim time ``t`` (s).

        attitude: from the IMU (huhr_core.attitude.body_attitude, any reference plane); gyro: the
        IMU's angular velocity (rad/s, base_link); z: height of base_link in the world (m, from the
        depth sensor; nan when none); range_: the forward range d along body +x (m, inf when nothing
        ahead, nan when none); target_pitch: CRUISE the pitch to hold, LAND theta_bar of the target
        plane (rad); desired_heading: psi_d in the plane of the pitch reference (rad); hip_angles: the
        encoders' q_i (6,), for the legs' weight moment (the phase's hip targets without them).
        Non-finite t, attitude, gyro, pitch or heading: the previous output again (zero thrust before
        any), with ``held`` set; a non-finite z or range is a missing reading.
        """
        phase = SwimPhase(phase)
        w = np.asarray(gyro, dtype=float).reshape(3)
        m = attitude.matrix
        if not (math.isfinite(t) and np.isfinite(m).all() and np.isfinite(w).all() and math.isfinite(target_pitch)
                and math.isfinite(desired_heading)) or (self.t is not None and t < self.t):
            return self._hold(phase)
        s, p = self.s, self.params
        first = self.t is None
        dt = 0.0 if self.t is None else t - self.t
        self.t = t
        theta = attitude.pitch
        if first:
            self.t0, self.pitch_ref = t, theta
        if phase != self.phase:
            self._enter(phase, theta, target_pitch)
        self.z_obs.update(dt, z)
        if self.z_obs.ready and not math.isfinite(self.z_ref):
            self.z_ref = self.z_obs.x
        forward = m[:, 0]
        normal = plane_normal(target_pitch)

        # ---- pitch reference and hips
        if phase == SwimPhase.CRUISE:
            pitch_goal = target_pitch
        else:
            pitch_goal = target_pitch if self.touched else target_pitch - s.approach_pitch_offset
        step = s.pitch_rate * dt
        slewing = abs(pitch_goal - self.pitch_ref) > step
        self.pitch_ref += min(max(pitch_goal - self.pitch_ref, -step), step)

        # ---- height
        force = np.zeros(3)
        dz_ref = 0.0
        if math.isfinite(self.z_ref):
            step = s.lift_rate * dt
            dz = min(max(s.cruise_height - self.z_ref, -step), step)
            self.z_ref += dz
            dz_ref = dz / dt if dt > 0 else 0.0
        if self.z_obs.ready and math.isfinite(self.z_ref):
            error = self.z_ref - self.z_obs.x
            self.i_z = _clip(self.i_z + s.height_ki * error * dt, s.force_integral_limit)
            f_z = s.height_kp * error + s.height_kd * (dz_ref - self.z_obs.v) + self.i_z
            up = np.array([0.0, 0.0, 1.0])
            if phase == SwimPhase.LAND:  # the height along the plane; across it the normal law rules
                up = up - float(up @ normal) * normal
            force += f_z * up

        h = math.nan
        if phase == SwimPhase.CRUISE:
            force += self._cruise_force(dt, range_, forward, target_pitch, desired_heading, t)
        else:
            h, f_n = self._land_force(dt, t, range_, forward, normal, theta, target_pitch)
            force -= f_n * normal

        # ---- attitude
        r_d = desired_rotation(self.pitch_ref, desired_heading)
        e_r = attitude_error(m, r_d)
        if not slewing:  # the lag behind a slewing reference is no disturbance: it would wind the integral up
            self.i_att = np.clip(self.i_att + s.attitude_ki * e_r * dt, -s.moment_integral_limit, s.moment_integral_limit)
        moment_ros = -s.attitude_kp * e_r - s.attitude_kd * w - self.i_att

        norm = float(np.linalg.norm(force))
        if norm > s.max_force:
            force *= s.max_force / norm
        norm = float(np.linalg.norm(moment_ros))
        if norm > s.max_moment:
            moment_ros *= s.max_moment / norm
        hips = self._hips[phase]
        legs = hips
        if hip_angles is not None:
            q = np.asarray(hip_angles, dtype=float).reshape(N_LEGS)
            legs = q if np.isfinite(q).all() else hips
        up_body = attitude.up_body
        request = np.concatenate([vector_to_paper(m.T @ force), vector_to_paper(moment_ros)])
        request[3:] -= leg_weight_moment(p, legs, up_body)
        request -= restoring_wrench_from_up(up_body, p.buoyancy, p.weight, self.r_b)
        out = self._output(self.allocator.allocate(request), hips, theta, target_pitch, t, h)
        self.last = out
        return out

    # --------------------------------------------------------------------------------- parts
    def _enter(self, phase: SwimPhase, theta: float, target_pitch: float) -> None:
        """A new phase: the landing starts untouched, its normal observer fresh."""
        self.phase = phase
        self.touched = False
        self.t_touch = self.t_aligned = self.t_seen = math.nan
        self.h_obs.reset()
        self.i_v = 0.0
        if phase == SwimPhase.CRUISE:
            self.d_obs.reset()

    def _cruise_force(self, dt: float, range_: float, forward: NDArray[np.float64], pitch: float, heading: float,
                      t: float) -> NDArray[np.float64]:
        """World force of CRUISE along the horizontal heading, plus the take-off push."""
        s = self.s
        r_d = desired_rotation(pitch, heading)
        ahead = r_d[:, 0].copy()
        ahead[2] = 0.0
        force = np.zeros(3)
        n_ahead = float(np.linalg.norm(ahead))
        seen = math.isfinite(range_) and forward[0] * ahead[0] + forward[1] * ahead[1] > 0.0
        self.d_obs.update(dt, range_ if seen else math.nan)
        if n_ahead > 0.2:
            ahead /= n_ahead
            if seen and self.d_obs.ready:
                v_d = min(max(s.brake_gain * (self.d_obs.x - s.land_distance), s.approach_speed), s.cruise_speed)
                error = v_d + self.d_obs.v  # closing speed = -dd/dt
                self.i_v = _clip(self.i_v + s.speed_ki * error * dt, s.force_integral_limit)
                force += (s.speed_kp * error + self.i_v) * ahead
            else:  # nothing ahead: swim on with the integral's force (the drag at cruise speed)
                self.d_obs.reset()
                force += max(self.i_v, 0.0) * ahead
        return force

    def _land_force(self, dt: float, t: float, range_: float, forward: NDArray[np.float64], normal: NDArray[np.float64],
                    theta: float, target_pitch: float) -> tuple[float, float]:
        """(h^, F_n): the normal distance and the force toward the plane of LAND."""
        s = self.s
        cos_ray = -float(forward @ normal)  # the ray's angle to the plane: h = d cos_ray
        measured = range_ * cos_ray if math.isfinite(range_) and cos_ray >= s.min_ray_sine else math.nan
        if math.isfinite(measured):
            self.t_seen = t
        elif t - self.t_seen > s.blind_time:  # out of view too long to dead-reckon on: forget the estimate
            self.h_obs.reset()
        self.h_obs.update(dt, measured)
        h = self.h_obs.x
        gap = target_pitch - theta
        if not self.touched and self.h_obs.ready and self.h_obs.x <= contact_distance(self.params, gap) + s.touch_margin:
            self.touched, self.t_touch = True, t
        if self.touched:  # press, ramping up so that the legs settle instead of bouncing
            return h, s.press_force * min(1.0, (t - self.t_touch) / s.press_ramp) if s.press_ramp > 0 else s.press_force
        if not self.h_obs.ready:  # the plane not yet in view: wait for it, holding still
            return h, 0.0
        closing = -self.h_obs.v
        if abs(self.pitch_ref - (target_pitch - s.approach_pitch_offset)) > 1e-9:  # still rotating: hold the distance
            v_d = 0.0
        else:
            goal = contact_distance(self.params, s.approach_pitch_offset) - s.touch_margin
            v_d = min(max(s.brake_gain * (self.h_obs.x - goal), s.approach_speed), s.close_speed)
        error = v_d - closing
        self.i_v = _clip(self.i_v + s.speed_ki * error * dt, s.force_integral_limit)
        return h, min(max(s.speed_kp * error + self.i_v, -s.max_force), s.max_force)

    def _output(self, alloc: AllocationResult, hips: NDArray[np.float64], theta: float, target_pitch: float, t: float,
                h: float) -> SwimOutput:
        s = self.s
        aligned = self.touched and abs(theta - target_pitch) <= s.press_pitch_tolerance
        if not aligned:
            self.t_aligned = math.nan
        elif not math.isfinite(self.t_aligned):
            self.t_aligned = t
        pressed = aligned and t - self.t_aligned >= s.press_settle
        zr = self.z_obs.v if self.z_obs.ready else math.nan
        return SwimOutput(alloc.requested.copy(), alloc.thrust, alloc.saturated, hips.copy(), self.touched, pressed,
                          self.z_obs.x, zr, h, alloc.unallocated.copy())

    def _hold(self, phase: SwimPhase) -> SwimOutput:
        if self.last is not None:
            o = self.last
            return SwimOutput(o.wrench, o.thrust, o.saturated, o.hip_targets, o.touched, o.pressed, o.z, o.z_rate,
                              o.normal_distance, o.unallocated, held=True)
        n = self.allocator.n
        return SwimOutput(np.zeros(6), np.zeros(n), np.zeros(n, dtype=bool), self._hips[phase].copy(), False, False,
                          math.nan, math.nan, math.nan, np.zeros(6), held=True)


def _clip(x: float, limit: float) -> float:
    return min(max(x, -limit), limit)


__all__ = ["Observer", "SwimController", "SwimOutput", "SwimPhase", "attitude_error", "contact_distance", "desired_rotation",
           "leg_weight_moment"]
