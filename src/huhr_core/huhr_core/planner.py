"""The CPG node's logic: oscillators (12)-(13), support angles (19)/(11), mapping (14)/(18).

ROS-free and driven only by time-stamped inputs: ``update(t, ...)`` advances the network by the
sim-time difference to the previous call, then maps the oscillator state to hip targets. The
same stamps give the same targets, so a replayed bag reproduces them exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from huhr_core.gait import delta_theta, hip_targets, support_angle_from_yaw, support_angles_on_planes, swing_angle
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


class GaitPlanner:
    """Hopf network plus the gait mapping, advanced on sim time."""

    def __init__(self, params: Params) -> None:
        c = params.cpg
        self.params = params
        self.network = HopfNetwork(c.omega, c.radius, c.sigma, c.coupling)
        self.last_t: float | None = None
        self.frozen = False

    def update(
        self,
        t: float,
        pitch: float,
        heading: float,
        desired_heading: float,
        transition: bool,
        leg_wall_pitch: ArrayLike,
        from_pitch: float,
    ) -> CpgOutput:
        """Targets for time t. ``pitch`` is the body's theta, ``heading`` psi in the current plane,
        ``leg_wall_pitch`` theta_bar_i, and ``from_pitch`` the plane being left in a transition."""
        if self.last_t is not None and t > self.last_t and not self.frozen:
            self.network.step(t - self.last_t)
        self.last_t = t if self.last_t is None else max(self.last_t, t)
        g = self.params.gait
        net = self.network
        walls = np.asarray(leg_wall_pitch, dtype=float)
        ts1 = support_angle_from_yaw(heading, desired_heading, g.theta_s0, g.k_psi, g.theta_s_min, g.theta_s_max)
        if transition:
            ts = support_angles_on_planes(ts1, walls, from_pitch, self.params.legs.radius, self.params.hip_span, g.theta_s2_max)
            delta = delta_theta(walls, pitch)  # (14)
        else:
            ts, delta = ts1, np.zeros(6)  # (18)
        tt = swing_angle(ts, delta, g.k)
        du = net.derivative(net.state)[:, 0] if not self.frozen else np.zeros(6)
        q, dq = hip_targets(net.state[:, 0], net.state[:, 1], du, net.radius, ts, tt, delta, net.cycles)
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
        )
