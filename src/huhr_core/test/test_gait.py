"""Gait mapping (9), (14), (18), yaw steering (19)-(20), and the next-plane support angle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.gait import (
    delta_theta,
    hip_targets,
    support_angle_from_yaw,
    support_angles_on_planes,
    swing_angle,
)
from huhr_core.hopf import HopfNetwork

TS = np.full(6, 0.78)


def _map(u, v, delta=0.0, theta_s=TS, k=0.2, cycles=0, du=0.0):
    d = np.full(6, delta)
    return hip_targets(
        np.full(6, u), np.full(6, v), np.full(6, du), 1.0, theta_s, swing_angle(theta_s, d, k), d, np.full(6, cycles)
    )


def test_stance_sweeps_symmetric_about_pi() -> None:
    q_start, _ = _map(-1.0, -1e-12)
    q_mid, _ = _map(0.0, -1.0)
    q_end, _ = _map(1.0, -1e-12)
    np.testing.assert_allclose(q_start, math.pi - 0.39)
    np.testing.assert_allclose(q_mid, math.pi)
    np.testing.assert_allclose(q_end, math.pi + 0.39)


def test_continuous_at_the_stance_to_swing_switch() -> None:
    for delta in (0.0, 0.4, -0.3):
        q_stance, _ = _map(1.0, 0.0, delta)  # v <= 0: stance branch
        q_swing, _ = _map(1.0, 1e-15, delta)  # v > 0: swing branch
        np.testing.assert_allclose(q_stance, q_swing, atol=1e-12)


def test_zero_velocity_at_both_branch_ends() -> None:
    for u, v in ((1.0, -1e-9), (1.0, 1e-9), (-1.0, 1e-9), (-1.0, -1e-9)):
        _, dq = _map(u, v, du=3.0)
        np.testing.assert_allclose(dq, 0.0, atol=1e-9)


def test_one_cycle_advances_exactly_2_pi_with_zero_delta(params) -> None:
    c = params.cpg
    net = HopfNetwork(c.omega, c.radius, c.sigma, c.coupling)
    dt = params.control.period
    d = np.zeros(6)

    def targets():
        du = net.derivative(net.state)[:, 0]
        return hip_targets(net.state[:, 0], net.state[:, 1], du, c.radius, TS, swing_angle(TS, d, 0.2), d, net.cycles)[0]

    q0 = targets()
    prev = q0
    max_jump = 0.0
    for _ in range(int(round(1.0 / c.omega / dt))):
        net.step(dt)
        q = targets()
        max_jump = max(max_jump, float(np.max(np.abs(q - prev))))
        assert np.all(q >= prev - 1e-9)  # non-decreasing: the leg never runs backwards
        prev = q
    np.testing.assert_allclose(prev - q0, 2 * math.pi, atol=1e-6)
    # continuity: no step exceeds the peak swing rate theta_t/2 * pi/2 * 2 pi omega times dt
    assert max_jump <= (2 * math.pi - 0.78) / 2 * math.pi / 2 * 2 * math.pi * c.omega * dt * 1.01


def test_eq9_and_swing_angle() -> None:
    np.testing.assert_allclose(delta_theta([0.0, math.pi / 2], 0.5), [-0.5, math.pi / 2 - 0.5])
    np.testing.assert_allclose(swing_angle([0.78], [0.5], 0.2), [2 * math.pi - 0.78 + 0.1])


def test_eq14_shifts_the_stance_by_minus_delta() -> None:
    q0, _ = _map(0.0, -1.0, 0.0)
    q1, _ = _map(0.0, -1.0, 0.3)
    np.testing.assert_allclose(q1, q0 - 0.3)


def test_eq19_clamps_to_the_feasible_range(params) -> None:
    g = params.gait
    ts = support_angle_from_yaw(-1.08, 0.0, g.theta_s0, g.k_psi, g.theta_s_min, g.theta_s_max)
    # unclamped (19) would give 0.78 -/+ 4.32 rad (notes section 5)
    np.testing.assert_allclose(ts[[0, 2, 4]], g.theta_s_min)
    np.testing.assert_allclose(ts[[1, 3, 5]], g.theta_s_max)
    small = support_angle_from_yaw(0.05, 0.0, g.theta_s0, g.k_psi, g.theta_s_min, g.theta_s_max)
    np.testing.assert_allclose(small, 0.78 + 4 * 0.05 * np.array([1, -1, 1, -1, 1, -1]))
    zero = support_angle_from_yaw(0.3, 0.3, g.theta_s0, g.k_psi, g.theta_s_min, g.theta_s_max)
    np.testing.assert_allclose(zero, g.theta_s0)


def test_eq19_turns_toward_the_desired_yaw(params) -> None:
    """Yaw too far left (psi > psi_d): the left legs take longer strides, turning the robot right."""
    g = params.gait
    ts = support_angle_from_yaw(0.2, 0.0, g.theta_s0, g.k_psi, g.theta_s_min, g.theta_s_max)
    assert np.all(ts[[0, 2, 4]] > ts[[1, 3, 5]])


def test_eq19_wraps_the_yaw_error(params) -> None:
    g = params.gait
    a = support_angle_from_yaw(math.pi - 0.05, -math.pi + 0.05, g.theta_s0, g.k_psi, g.theta_s_min, g.theta_s_max)
    np.testing.assert_allclose(a, 0.78 - 4 * 0.1 * np.array([1, -1, 1, -1, 1, -1]))


def test_support_angles_on_two_planes(params) -> None:
    pitches = np.array([math.pi / 2, math.pi / 2, 0, 0, 0, 0])
    ts = support_angles_on_planes(TS, pitches, 0.0, params.legs.radius, params.hip_span, params.gait.theta_s2_max)
    assert np.all(ts[:2] > 0.78)
    np.testing.assert_allclose(ts[2:], 0.78)
    same = support_angles_on_planes(TS, np.zeros(6), 0.0, params.legs.radius, params.hip_span, 2.6)
    np.testing.assert_allclose(same, TS)


def test_unwrapped_targets_add_whole_turns() -> None:
    q0, _ = _map(0.3, -0.5, cycles=0)
    q3, _ = _map(0.3, -0.5, cycles=3)
    np.testing.assert_allclose(q3 - q0, 6 * math.pi)


@pytest.mark.parametrize("u", [1.3, -1.7])
def test_off_cycle_states_are_clipped(u: float) -> None:
    q, _ = _map(u, -0.5)
    assert np.all(np.abs(q - math.pi) <= 0.39 + 1e-12)
