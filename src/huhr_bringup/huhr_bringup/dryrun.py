"""``huhr demo`` before the simulator exists: the controller core, open loop, on the paper's numbers.

This is not a simulation. The body attitude is *prescribed* (the paper's Fig. 14 shape: yaw
decays from psi_0 toward psi_d, pitch ramps from the floor to the wall over the 6 s transition
starting at 34 s), and the controller core computes what it would command: the Hopf network
(12)-(13), the support angles (19) and (11), the mappings (14)/(18) (Fig. 15), and the thrust
allocation (17) with the hip torques that a rigid, slip-free C-leg would need to track them.
It shows the equations working together; the closed loop on MuJoCo replaces it.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from huhr_core import frames
from huhr_core.allocation import Allocator, wrench_request
from huhr_core.gait import hip_targets, support_angle_from_yaw, support_angles_on_planes, swing_angle
from huhr_core.geometry import thrust_matrix
from huhr_core.hopf import HopfNetwork
from huhr_core.params import Params
from huhr_core.pd import pd_torque

from huhr_core.scenario import Scenario

TRANSITION_START = 34.0  # s, Sec. IV
TRANSITION_LENGTH = 6.0  # s, Sec. IV
YAW_TIME_CONSTANT = 8.0  # s, prescribed shape only
TRACKING_LAG = 0.04  # s, prescribed hip lag behind q^d, so that (15) has an error to act on


@dataclass(frozen=True)
class DryRunSummary:
    steps: int
    max_thrust: float
    max_effort: float
    theta_s2: float
    hip_turns: float
    csv_path: Path
    figure_path: Path | None


def prescribed_attitude(t: float, scenario: Scenario) -> tuple[float, float]:
    """(pitch, yaw) the dry run assumes at time t."""
    wall = scenario.planes[1].pitch if len(scenario.planes) > 1 else 0.0
    s = min(max((t - TRANSITION_START) / TRANSITION_LENGTH, 0.0), 1.0)
    pitch = wall * (3 * s**2 - 2 * s**3)
    yaw = scenario.desired_yaw + (scenario.start_yaw - scenario.desired_yaw) * math.exp(-t / YAW_TIME_CONSTANT)
    return pitch, yaw


def run(params: Params, scenario: Scenario, out_dir: Path, duration: float | None = None) -> DryRunSummary:
    """Run the open-loop controller core and write ``dryrun.csv`` (and ``hip_targets.png``)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    dt = params.control.period
    g, c = params.gait, params.cpg
    net = HopfNetwork(c.omega, c.radius, c.sigma, c.coupling)
    alloc = Allocator(thrust_matrix(params), params.thrusters.limit)
    r_b = frames.vector_to_paper(params.hydro.center_of_buoyancy)
    floor = scenario.planes[0].pitch
    wall = scenario.planes[1].pitch if len(scenario.planes) > 1 else floor
    steps = int(round((duration or scenario.duration) / dt))
    rows, q_hist = [], []
    q_lag = None
    theta_s2_seen = 0.0
    first_q = None
    for k in range(steps):
        t = k * dt
        pitch, yaw = prescribed_attitude(t, scenario)
        transition = TRANSITION_START <= t < TRANSITION_START + TRANSITION_LENGTH
        # legs reach the wall front first: front at the start, middle and rear through the transition
        reached = [t >= TRANSITION_START + TRANSITION_LENGTH * f for f in (0.0, 0.0, 0.4, 0.4, 0.8, 0.8)]
        leg_pitch = np.where(reached, wall, floor)
        ts1 = support_angle_from_yaw(yaw, scenario.desired_yaw, g.theta_s0, g.k_psi, g.theta_s_min, g.theta_s_max)
        if transition:
            ts = support_angles_on_planes(ts1, leg_pitch, floor, params.legs.radius, params.hip_span, g.theta_s2_max)
            delta = leg_pitch - pitch
        else:
            ts, delta = ts1, np.zeros(6)
        theta_s2_seen = max(theta_s2_seen, float(np.max(ts)))
        tt = swing_angle(ts, delta, g.k)
        du = net.derivative(net.state)[:, 0]
        qd, dqd = hip_targets(net.state[:, 0], net.state[:, 1], du, c.radius, ts, tt, delta, net.cycles)
        if q_lag is None:
            q_lag, first_q = qd - dqd * TRACKING_LAG, qd.copy()
        m = params.hip_motor
        tau = pd_torque(qd, dqd, q_lag, dqd, m.kp, m.kd, m.effort_limit)
        w = wrench_request(
            tau=tau, q=q_lag, stance=net.stance, theta=pitch, phi=0.0, leg_wall_pitch=leg_pitch,
            transition=transition, l_r=params.legs.radius, mu=params.allocation.mu,
            margin=params.allocation.normal_force_margin, min_normal_force=params.allocation.min_normal_force,
            k_phi=params.control.k_phi, buoyancy=params.buoyancy, weight=params.weight, r_b=r_b,
        )
        preset = np.zeros(8)
        if transition:
            preset[[2, 3]] = params.allocation.transition_rear_thrust
        res = alloc.allocate(w, preset=preset)
        rows.append([t, pitch, yaw, *qd, *tau, *res.thrust])
        q_hist.append(qd)
        q_lag = q_lag + dt * (qd - q_lag) / TRACKING_LAG
        net.step(dt)
    header = ["t", "pitch", "yaw"] + [f"qd_{i}" for i in range(1, 7)] + [f"tau_{i}" for i in range(1, 7)]
    header += [f"T{j}" for j in range(1, 9)]
    csv_path = out_dir / "dryrun.csv"
    with csv_path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows(rows)
    data = np.asarray(rows)
    figure = _plot(data, out_dir / "hip_targets.png")
    return DryRunSummary(
        steps=steps,
        max_thrust=float(np.max(np.abs(data[:, 15:23]))),
        max_effort=float(np.max(np.abs(data[:, 9:15]))),
        theta_s2=theta_s2_seen,
        hip_turns=float(np.mean(q_hist[-1] - first_q) / (2 * math.pi)),
        csv_path=csv_path,
        figure_path=figure,
    )


def _plot(data: np.ndarray, path: Path) -> Path | None:
    """Fig. 15 (desired hip angles) and Fig. 16 (thrusts) of the dry run."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    t = data[:, 0]
    for i in range(6):
        ax1.plot(t, np.mod(data[:, 3 + i], 2 * math.pi), lw=0.8, label=f"leg {i + 1}")
    for j in range(8):
        ax2.plot(t, data[:, 15 + j], lw=0.8, label=f"T{j + 1}")
    for ax in (ax1, ax2):
        ax.axvspan(TRANSITION_START, TRANSITION_START + TRANSITION_LENGTH, color="0.9")
        ax.legend(ncol=4, fontsize=7, loc="upper left")
    ax1.set_ylabel("q^d mod 2 pi (rad)")
    ax2.set_ylabel("thrust (N)")
    ax2.set_xlabel("time (s)  [open loop, prescribed attitude: not a simulation]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
