"""The CPG node's logic: oscillators (12)-(13), support angles (19)/(11), mapping (14)/(18).

ROS-free and driven only by time-stamped inputs: ``update(t, ...)`` advances the network by the
sim-time difference to the previous call, then maps the oscillator state to hip targets. The
same stamps give the same targets, so a replayed bag reproduces them exactly.

Refinements of the paper, all to keep the stance legs from slipping (docs/decisions.md):

- The heading error of (19) is low-pass filtered (``gait.heading_filter``): the IMU's 1 deg RMS
  yaw noise times k_psi = 4 would otherwise shake theta_si by 0.07 rad every step. With
  ``gait.heading_gyro`` = 1 and a gyro (``heading_rate``), the filter first predicts the error
  with the measured turn rate and then corrects it toward the noisy heading (a complementary
  filter): the same noise rejection without the low-pass's lag, which made the turn overshoot.
- A commanded heading change slews at ``gait.desired_yaw_rate`` (sim time), so that an operator's
  step does not kick the support angles of every leg at once.
- ``gait.stance_hold`` = 1 holds theta_si over each stance: it is taken from (19) (or (11)) at
  touchdown. As printed (0), (14) takes the theta_si of (19) at every step, also mid-stance,
  which moves the target of a leg that stands on the ground by Delta theta_s / 2 sin(pi/2 u_i):
  the leg then skids.
- ``gait.swing_average`` = 1: the swing re-evaluates theta_si continuously and lands on it,
  theta_ti = 2 pi - (theta_si + theta_si,next)/2 + k Delta theta_i (huhr_core.gait.swing_angle
  with ``theta_s_next``); as printed (0), theta_ti = 2 pi - theta_si + k Delta theta_i with the
  theta_si of (14). With the stance hold, the printed theta_ti lands the swing where the last
  stance's theta_si would start, and the target jumps by (theta_si,next - theta_si)/2 at
  touchdown; without it theta_si is the current one and both forms are the same.
- ``gait.timing`` = 1 runs (14)/(18) on a uniform timing law: constant stance speed, and a
  swing that lifts off and lands at stance speed (huhr_core.gait, ``hip_targets_uniform``). A
  change at runtime takes each leg at its next lift-off or touchdown, where both laws agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from huhr_core.angles import wrap_to_pi
from huhr_core.gait import (
    UNIFORM,
    delta_theta,
    hip_targets,
    hip_targets_uniform,
    support_angle_from_error,
    support_angles_on_planes,
    swing_angle,
)
from huhr_core.hopf import HopfNetwork
from huhr_core.params import Params


@dataclass(frozen=True)
class CpgOutput:
    """One step of the planner: the CpgState and HipTargets contents."""

    t: float
    u: NDArray[np.float64]
    v: NDArray[np.float64]
    phase: NDArray[np.float64]
    stance: NDArray[np.bool_]
    cycle: NDArray[np.int64]
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    support_angle: NDArray[np.float64]
    swing_angle: NDArray[np.float64]
    wall_pitch: NDArray[np.float64]
    delta_theta: NDArray[np.float64]
    heading_error: float
    """psi - psi_d after the low-pass of (19), rad (the planner's filter state)."""
    desired_heading: float
    """psi_d in use, slewed toward the operator's command, rad (the planner's slew state)."""


class GaitPlanner:
    """Hopf network plus the gait mapping, advanced on sim time."""

    def __init__(self, params: Params) -> None:
        self.params = params
        self._reset()

    def _reset(self) -> None:
        """The initial state: the network at rest, no filter or slew state, no stance held."""
        c = self.params.cpg
        self.network = HopfNetwork(c.omega, c.radius, c.sigma, c.coupling)
        self.last_t: float | None = None
        self.frozen = False
        self.heading_error: float | None = None  # low-passed psi - psi_d
        self.desired_heading: float | None = None  # psi_d in use, slewed toward the command
        self.held_support: NDArray[np.float64] | None = None  # theta_si of the current (or last) stance
        self.was_stance: NDArray[np.bool_] | None = None
        self.leg_timing: NDArray[np.int64] | None = None  # gait.timing in use per leg (changes at lift-off or touchdown)
        self.swam = False  # SWIM came since the last update: the gait starts afresh (``swim``)

    def swim(self, t: float, hip_targets: ArrayLike, leg_wall_pitch: ArrayLike) -> CpgOutput:
        """In mode SWIM (huhr_core.mode) there is no gait: the targets are the swim controller's
        (huhr_core.swim.SwimController.hip_targets), held (velocity 0), no leg in stance. The
        network starts afresh from its initial state at the first ``update`` after: the legs land
        all at once, and the tripods take up their stances from there."""
        self.swam = True
        q = np.asarray(hip_targets, dtype=float).copy()
        zeros = np.zeros(6)
        return CpgOutput(t=t, u=zeros, v=zeros, phase=zeros, stance=np.zeros(6, dtype=bool), cycle=np.zeros(6, dtype=np.int64),
                         position=q, velocity=zeros, support_angle=zeros, swing_angle=zeros,
                         wall_pitch=np.asarray(leg_wall_pitch, dtype=float).copy(), delta_theta=zeros, heading_error=0.0,
                         desired_heading=0.0)

    def update(
        self,
        t: float,
        pitch: float,
        heading: float,
        desired_heading: float,
        transition: bool,
        leg_wall_pitch: ArrayLike,
        from_pitch: float,
        heading_rate: float | None = None,
    ) -> CpgOutput:
        """Targets for time t. ``pitch`` is the body's theta, ``heading`` psi in the current plane,
        ``leg_wall_pitch`` theta_bar_i, and ``from_pitch`` the plane being left in a transition;
        ``heading_rate`` d psi/dt from the gyro (attitude.heading_rate), or None without one."""
        if self.swam:
            self._reset()  # after SWIM: from the initial state (``swim``)
        dt = 0.0
        if self.last_t is not None and t > self.last_t and not self.frozen:
            dt = t - self.last_t
            self.network.step(dt)
        self.last_t = t if self.last_t is None else max(self.last_t, t)
        g = self.params.gait
        net = self.network
        walls = np.asarray(leg_wall_pitch, dtype=float)
        before = self.desired_heading
        desired = self._slewed_desired_heading(desired_heading, dt)
        rate = None
        if heading_rate is not None and g.heading_gyro:  # d(psi - psi_d)/dt: the gyro less the slew of psi_d
            rate = heading_rate - (float(wrap_to_pi(desired - before)) / dt if before is not None and dt > 0.0 else 0.0)
        error = self._filtered_heading_error(float(wrap_to_pi(heading - desired)), dt, rate)
        ts1 = support_angle_from_error(error, g.theta_s0, g.k_psi, g.theta_s_min, g.theta_s_max)
        if transition:
            ts_now = support_angles_on_planes(ts1, walls, from_pitch, self.params.legs.radius, self.params.hip_span, g.theta_s2_max)
            delta = delta_theta(walls, pitch)  # (14)
        else:
            ts_now, delta = ts1, np.zeros(6)  # (18)
        stance = net.stance
        if self.held_support is None or self.was_stance is None or not g.stance_hold:
            self.held_support = ts_now.copy()  # (14) as printed: the theta_si of (19)/(11) at this step
        else:
            touchdown = stance & ~self.was_stance
            self.held_support[touchdown] = ts_now[touchdown]
        if self.leg_timing is None:
            self.leg_timing = np.full(6, g.timing)
        elif self.was_stance is not None:
            # A new gait.timing takes each leg at its next lift-off or touchdown, where both laws
            # give the same target: switched mid-swing, the target would jump by up to a radian.
            switched = stance != self.was_stance
            self.leg_timing[switched] = g.timing
        self.was_stance = stance.copy()
        ts = self.held_support.copy()
        tt = swing_angle(ts, delta, g.k, theta_s_next=ts_now if g.swing_average else None)  # theta_ti, after (14)
        rates = net.derivative(net.state) if not self.frozen else np.zeros((6, 2))
        uniform = self.leg_timing == UNIFORM
        if uniform.any():
            q, dq = hip_targets_uniform(net.state[:, 0], net.state[:, 1], rates[:, 0], rates[:, 1], ts, tt, delta, net.cycles)
        if not uniform.all():
            qp, dqp = hip_targets(net.state[:, 0], net.state[:, 1], rates[:, 0], net.radius, ts, tt, delta, net.cycles)
            q, dq = (np.where(uniform, q, qp), np.where(uniform, dq, dqp)) if uniform.any() else (qp, dqp)
        return CpgOutput(
            t=t,
            u=net.state[:, 0].copy(),
            v=net.state[:, 1].copy(),
            phase=net.phase,
            stance=net.stance,
            cycle=net.cycles.copy(),
            position=q,
            velocity=dq,
            support_angle=ts,
            swing_angle=tt,
            wall_pitch=walls.copy(),
            delta_theta=delta,
            heading_error=error,
            desired_heading=desired,
        )

    def _filtered_heading_error(self, error: float, dt: float, rate: float | None = None) -> float:
        """First-order filter of the wrapped heading error, time constant gait.heading_filter: a
        low-pass, or with ``rate`` (d error/dt, measured) a complementary filter that predicts
        error + rate dt and corrects that toward the measured error by the same fraction."""
        tau = self.params.gait.heading_filter
        if self.heading_error is None or tau <= 0.0:
            self.heading_error = error
        elif dt > 0.0:
            alpha = 1.0 - math.exp(-dt / tau)
            predicted = self.heading_error if rate is None else float(wrap_to_pi(self.heading_error + rate * dt))
            self.heading_error = float(wrap_to_pi(predicted + alpha * float(wrap_to_pi(error - predicted))))
        return self.heading_error

    def _slewed_desired_heading(self, command: float, dt: float) -> float:
        """psi_d in use: it follows the operator's command at no more than gait.desired_yaw_rate."""
        if self.desired_heading is None:
            self.desired_heading = float(command)
        else:
            step = self.params.gait.desired_yaw_rate * dt
            gap = float(wrap_to_pi(command - self.desired_heading))
            self.desired_heading = float(wrap_to_pi(self.desired_heading + max(-step, min(step, gap))))
        return self.desired_heading
