"""Thrust allocation: the wrench request of (7), (16), (17) and its allocation onto T1..T8.

As in PX4's control_allocation, the effectiveness matrix (C_T of (1), huhr_core.geometry) is kept
apart from the allocation method (``Allocator``). The request is built in the paper body frame.

Request (17): w = [T_x, T_y, T_z, M_Tx, 0, 0]^T - g(t), with [T_x, T_y, T_z] the pressing force
of (3)-(6) (huhr_core.no_slip), M_Tx = -k_phi phi the roll moment of (16) during the transition,
and g(t) the restoring wrench of (8). While climbing the paper writes T = T^b + T^a with
T^b = C_T^+ [T_x, T_y, T_z, 0, 0, 0]^T (7) and T^a = -C_T^+ g(t); by linearity that is the same
request without M_Tx. In the transition a basic thrust on the rear vertical thrusters T3, T4 is
added in thruster space (Sec. III-A, 4 N in the experiment). Beyond the paper, it is sized to the
transition's change in pitch Delta: ``allocation.transition_rear_thrust`` sin(Delta), the paper's
4 N at a wall. Its nose-up moment kicks the pitch by about 0.16-0.2 rad within a second whatever
the plane: a fraction of a wall's 1.57 rad, but more than a 10-degree slope's whole change, where
the kick then reaches c2 of (21) long before the body lies on the slope (docs/decisions.md).

Allocation: C_T^+ is the Moore-Penrose pseudo-inverse, computed once. The paper ignores thrust
limits; we add prioritised, direction-preserving desaturation in the spirit of PX4's sequential
desaturation: the preset (basic) thrust first, then the force part of the request (it keeps
the legs pressed on their planes), then the moment part. Each part is scaled as a whole by the
largest factor in [0, 1] that keeps every thruster within its limit, so what is allocated always
points the way it was asked, and what is left over is reported as the unallocated wrench.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from huhr_core.attitude import BodyAttitude
from huhr_core.no_slip import pressing_force, pressing_force_along, required_pressing, torque_force_components
from huhr_core.params import Params
from huhr_core.restoring import restoring_wrench, restoring_wrench_from_up

FORCE_AXES = (0, 1, 2)
MOMENT_AXES = (3, 4, 5)
DEFAULT_PRIORITY: tuple[tuple[int, ...], ...] = (FORCE_AXES, MOMENT_AXES)
YAW_INTEGRAL_BAND = 0.05
"""rad: the heading error is clipped to +-this before ThrustPlanner integrates it."""


@dataclass(frozen=True)
class AllocationResult:
    """Thrusts (8,), saturation flags (8,), requested and unallocated wrenches (6,)."""

    thrust: NDArray[np.float64]
    saturated: NDArray[np.bool_]
    requested: NDArray[np.float64]
    unallocated: NDArray[np.float64]


class Allocator:
    """Pseudo-inverse allocation (7), (17) with prioritised desaturation."""

    def __init__(
        self,
        effectiveness: ArrayLike,
        limit: float,
        priority: tuple[tuple[int, ...], ...] = DEFAULT_PRIORITY,
    ) -> None:
        b = np.asarray(effectiveness, dtype=float)
        if b.ndim != 2 or b.shape[0] != 6:
            raise ValueError(f"effectiveness matrix must be 6 x n, got {b.shape}")
        if not limit > 0:
            raise ValueError(f"thrust limit must be > 0, got {limit}")
        self.effectiveness = b
        self.pinv = np.linalg.pinv(b)
        self.limit = float(limit)
        self.priority = priority
        # C_T^+ restricted to each priority group's axes: C_T^+ part = pinv[:, axes] @ w[axes]
        self._group_pinv = [(list(axes), self.pinv[:, list(axes)]) for axes in priority]

    @property
    def n(self) -> int:
        """Number of thrusters."""
        return int(self.effectiveness.shape[1])

    def allocate(self, wrench: ArrayLike, preset: ArrayLike | None = None) -> AllocationResult:
        """Thrusts that produce ``wrench`` (6,) on top of the thrust vector ``preset`` (n,).

        Unconstrained, this is C_T^+ wrench + preset. Near the limits, each priority group is
        scaled down as a whole (direction preserved) to fit the thrust that is left.
        """
        w = np.asarray(wrench, dtype=float).reshape(6)
        if not np.isfinite(w).all():
            raise ValueError(f"wrench request must be finite, got {w}")
        u = np.zeros(self.n) if preset is None else np.asarray(preset, dtype=float).reshape(self.n)
        if not np.isfinite(u).all():
            raise ValueError(f"preset thrust must be finite, got {u}")
        u = np.minimum(np.maximum(u, -self.limit), self.limit)  # np.clip, cheaper
        requested = w + self.effectiveness @ u
        for axes, pinv_axes in self._group_pinv:
            du = pinv_axes @ w[axes]
            u = u + self._fit(u, du) * du
        u = np.minimum(np.maximum(u, -self.limit), self.limit)
        saturated = np.abs(u) >= self.limit * (1.0 - 1e-9)
        unallocated = requested - self.effectiveness @ u
        return AllocationResult(thrust=u, saturated=saturated, requested=requested, unallocated=unallocated)

    def _fit(self, u: NDArray[np.float64], du: NDArray[np.float64]) -> float:
        """Largest s in [0, 1] with |u + s du| <= limit for every thruster."""
        s = 1.0
        for uj, dj in zip(u.tolist(), du.tolist()):  # Python floats: the same arithmetic, without numpy scalars
            if dj > 0.0:
                s = min(s, (self.limit - uj) / dj)
            elif dj < 0.0:
                s = min(s, (-self.limit - uj) / dj)
        return max(s, 0.0)


def wrench_request(
    *,
    tau: ArrayLike,
    q: ArrayLike,
    stance: ArrayLike,
    theta: float,
    phi: float,
    leg_wall_pitch: ArrayLike,
    transition: bool,
    l_r: float,
    mu: float,
    margin: float,
    min_normal_force: float,
    k_phi: float,
    buoyancy: float,
    weight: float,
    r_b: ArrayLike,
    up_body: ArrayLike | None = None,
    leg_normals: ArrayLike | None = None,
    hip_reaction_gain: float = 0.0,
    yaw_gain: float = 0.0,
    heading_error: float = 0.0,
    yaw_integral: float = 0.0,
) -> NDArray[np.float64]:
    """The body wrench of (17) (transition) or (7) + (8) (climbing), paper body frame.

    tau, q: hip torques and angles (6,); stance: a_i (6,); theta, phi: body pitch and roll;
    leg_wall_pitch: theta_bar_i (6,); r_b: centre of buoyancy in the paper body frame.
    up_body (3,) and leg_normals (6, 3), when given, replace the e_up of (8) and the normals of
    (5) by their values from the full orientation (exact on a vertical wall).
    yaw_gain, heading_error: beyond the paper, outside a transition, a moment -yaw_gain *
    heading_error about the plane's outward normal (the axis the heading of (19) turns about), plus
    ``yaw_integral`` (N m, ThrustPlanner's integral term) about the same axis.
    """
    stance_mask = np.asarray(stance, dtype=bool)
    f_x, f_y = torque_force_components(tau, q, theta, leg_wall_pitch, l_r)
    f_x = np.where(stance_mask, f_x, 0.0)
    f_y = np.where(stance_mask, f_y, 0.0)
    f_ty = required_pressing(f_x, f_y, mu, margin, min_normal_force)
    if leg_normals is None:
        force = pressing_force(f_ty, stance_mask, theta, phi, leg_wall_pitch)
    else:
        force = pressing_force_along(f_ty, stance_mask, leg_normals)
    m_x = -k_phi * phi if transition else 0.0
    # Beyond the paper: the stance legs' hip torques drive the body forward through friction at
    # the touchpoints, about 2 l_r below the hips, which pitches the body nose-up by about
    # sum(tau_i) (a "wheelie") and unloads the front legs. A pitch moment (about Z_p) of
    # -gain * sum(tau_i) over the stance legs cancels it.
    m_z = -hip_reaction_gain * float(np.sum(np.where(stance_mask, np.asarray(tau, dtype=float), 0.0)))
    request = np.concatenate([force, [m_x, 0.0, m_z]])
    if (yaw_gain or yaw_integral) and not transition:
        # Beyond the paper: skid steering by (19) alone is friction-limited (the body turned at about
        # 30 % of the rate the strides ask for), so every stance leg scrubbed through the turn. The
        # thrusters supply the yaw moment the scrubbing legs resist (docs/decisions.md, "Against stance slip").
        normal = np.asarray(leg_normals, dtype=float)[0] if leg_normals is not None else np.array([0.0, 1.0, 0.0])
        request[3:] += -yaw_gain * heading_error * normal
        if yaw_integral:
            request[3:] += -yaw_integral * normal
    if up_body is None:
        return request - restoring_wrench(theta, phi, buoyancy, weight, r_b)
    return request - restoring_wrench_from_up(up_body, buoyancy, weight, r_b)


class ThrustPlanner:
    """The allocator node's logic: (3)-(8), (16), (17) and the allocation, from one parameter set."""

    def __init__(self, params: Params) -> None:
        from huhr_core.frames import vector_to_paper
        from huhr_core.geometry import thrust_matrix

        self.params = params
        self.allocator = Allocator(thrust_matrix(params), params.thrusters.limit)
        self.r_b = vector_to_paper(params.hydro.center_of_buoyancy)
        self.rear_preset = np.zeros(self.allocator.n)
        self.rear_preset[[2, 3]] = params.allocation.transition_rear_thrust
        self.front_preset = np.zeros(self.allocator.n)
        self.front_preset[[0, 1]] = params.allocation.transition_rear_thrust
        self.yaw_integral = 0.0
        """N m: yaw_integral_gain times the time integral of the heading error on the present plane,
        within +-yaw_integral_limit; held through a transition, restarted on the next plane."""
        self._plane: float | None = None

    def update(
        self,
        tau: ArrayLike,
        q: ArrayLike,
        stance: ArrayLike,
        attitude: BodyAttitude,
        leg_wall_pitch: ArrayLike,
        transition: bool,
        heading_error: float = 0.0,
        pitch_change: float = 0.5 * math.pi,
    ) -> AllocationResult:
        """Thrusts for the hip torques tau, hip angles q and stance flags a_i at this attitude;
        ``heading_error`` is the cpg's filtered psi - psi_d (CpgState.heading_error), for yaw_gain;
        ``pitch_change`` the transition's Delta (GaitMode wall_pitch less from_pitch), which sizes
        the rear basic thrust (module docstring; a wall by default)."""
        p, a = self.params, self.params.allocation
        walls = np.asarray(leg_wall_pitch, dtype=float)
        self._integrate(transition, float(walls.max()), heading_error)
        normals = {w: attitude.normal_in_body(w) for w in set(walls.tolist())}  # one or two planes, not six
        request = wrench_request(
            tau=tau, q=q, stance=stance, theta=attitude.pitch, phi=attitude.roll, leg_wall_pitch=walls,
            transition=transition, l_r=p.legs.radius, mu=a.mu, margin=a.normal_force_margin,
            min_normal_force=a.min_normal_force, k_phi=p.control.k_phi, buoyancy=p.buoyancy, weight=p.weight,
            r_b=self.r_b, up_body=attitude.up_body,
            leg_normals=np.array([normals[w] for w in walls.tolist()]),
            hip_reaction_gain=a.hip_reaction_gain, yaw_gain=a.yaw_gain, heading_error=heading_error,
            yaw_integral=self.yaw_integral,
        )
        if not transition:
            return self.allocator.allocate(request, preset=None)
        if pitch_change < 0.0:  # a convex edge: the front pair tips the nose over it (beyond the paper)
            return self.allocator.allocate(request, preset=self.front_preset * math.sin(min(-pitch_change, 0.5 * math.pi)))
        return self.allocator.allocate(request, preset=self.rear_preset * math.sin(min(max(pitch_change, 0.0), 0.5 * math.pi)))

    def _integrate(self, transition: bool, plane: float, heading_error: float) -> None:
        """One control period of the yaw integral (beyond the paper): a steady yaw moment the
        controller does not model (buoyancy and weight a few mm apart sideways, thrusters of unequal
        gain) holds the heading off by yaw_gain alone and scrubs every stance leg."""
        a = self.params.allocation
        if transition or a.yaw_integral_gain == 0.0:
            return
        if plane != self._plane:  # another plane, another disturbance
            self._plane, self.yaw_integral = plane, 0.0
        limit = a.yaw_integral_limit
        # the error is clipped to YAW_INTEGRAL_BAND first: a commanded turn (0.3 rad and more for a
        # few seconds) does not wind the integral up, a steady offset still fills it
        error = min(max(heading_error, -YAW_INTEGRAL_BAND), YAW_INTEGRAL_BAND)
        step = a.yaw_integral_gain * error * self.params.control.period
        self.yaw_integral = min(max(self.yaw_integral + step, -limit), limit)
