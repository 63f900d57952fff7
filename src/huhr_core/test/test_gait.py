"""Gait mapping (9), (14), (18), yaw steering (19)-(20), and the next-plane support angle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.gait import (
    delta_theta,
    hip_targets,
    hip_targets_uniform,
    support_angle_from_yaw,
    support_angles_on_planes,
    swing_angle,
)
from huhr_core.hopf import HopfNetwork
from huhr_core.leg import next_plane_support_angle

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


def test_support_angles_per_leg_with_two_sides_and_three_planes(params) -> None:
    """Each leg gets (11) for its own theta_s and plane, also when solves are shared: one side's
    legs on a ramp and a wall at once, the other side's on the floor and the ramp."""
    ts1 = np.array([0.5, 1.1, 0.5, 1.1, 0.5, 1.1])  # (19): left legs 0.5, right legs 1.1
    pitches = np.array([math.pi / 2, math.pi / 2, math.pi / 4, math.pi / 4, 0.0, 0.0])
    l_r, span, top = params.legs.radius, params.hip_span, params.gait.theta_s2_max
    got = support_angles_on_planes(ts1, pitches, 0.0, l_r, span, top)
    want = [next_plane_support_angle(a, l_r, span, p, top) if p else a for a, p in zip(ts1, pitches)]
    assert got.tolist() == want  # bit for bit
    assert len(set(got.tolist())) == 6  # steeper plane and longer stride both ask more


def test_unwrapped_targets_add_whole_turns() -> None:
    q0, _ = _map(0.3, -0.5, cycles=0)
    q3, _ = _map(0.3, -0.5, cycles=3)
    np.testing.assert_allclose(q3 - q0, 6 * math.pi)


@pytest.mark.parametrize("u", [1.3, -1.7])
def test_off_cycle_states_are_clipped(u: float) -> None:
    q, _ = _map(u, -0.5)
    assert np.all(np.abs(q - math.pi) <= 0.39 + 1e-12)


# The uniform timing law (gait.timing = 1): (14)'s end points, a constant stance rate, C1 switches.

OMEGA = math.pi  # rad/s: the phase rate of a 0.5 Hz oscillator on its limit cycle


def _uniform(phi, delta=0.0, theta_s=TS, theta_s_next=None, k=0.2, cycles=0):
    """Targets and rates at phase phi on the unit limit cycle, phase rate OMEGA."""
    u, v = math.cos(phi), math.sin(phi)
    d = np.full(6, delta)
    tt = swing_angle(theta_s, d, k, theta_s_next=theta_s_next)
    return hip_targets_uniform(np.full(6, u), np.full(6, v), np.full(6, -OMEGA * v), np.full(6, OMEGA * u),
                               theta_s, tt, d, np.full(6, cycles))


@pytest.mark.parametrize("delta", [0.0, 0.4])
def test_uniform_timing_keeps_the_end_points_of_eq14(delta: float) -> None:
    tt = swing_angle(TS, np.full(6, delta), 0.2)
    for phi, u, v in ((-math.pi, -1.0, -1e-12), (-math.pi / 2, 0.0, -1.0), (0.0, 1.0, -1e-12), (0.0, 1.0, 1e-12)):
        q_uniform, _ = _uniform(phi, delta)
        q_paper, _ = _map(u, v, delta)
        np.testing.assert_allclose(q_uniform, q_paper, atol=1e-9)
    q_landed, _ = _uniform(math.pi - 1e-12, delta)  # the swing's end: theta_t past the stance end
    np.testing.assert_allclose(q_landed, math.pi + 0.39 + tt - delta, atol=1e-9)


def test_uniform_stance_turns_at_a_constant_rate() -> None:
    phases = np.linspace(-math.pi + 1e-6, -1e-6, 50)
    rates = np.array([_uniform(phi)[1] for phi in phases])
    np.testing.assert_allclose(rates, 0.78 * OMEGA / math.pi, rtol=1e-12)  # theta_s per half period
    positions = np.array([_uniform(phi)[0][0] for phi in phases])
    np.testing.assert_allclose(np.diff(positions), np.diff(phases) * 0.78 / math.pi, rtol=1e-9)  # linear in phase


def test_uniform_timing_is_c1_at_lift_off_and_touchdown() -> None:
    """The swing leaves at the speed of its stance and lands at the speed of the next one."""
    nxt = np.full(6, 1.1)
    eps = 1e-9
    q_a, dq_a = _uniform(-eps, theta_s_next=nxt)  # stance end
    q_b, dq_b = _uniform(eps, theta_s_next=nxt)  # swing start
    np.testing.assert_allclose(q_b, q_a, atol=1e-8)
    np.testing.assert_allclose(dq_b, dq_a, atol=1e-6)
    q_c, dq_c = _uniform(math.pi - eps, theta_s_next=nxt)  # swing end
    q_d, dq_d = _uniform(-math.pi + eps, theta_s=nxt, cycles=1)  # the next stance's start, one turn on
    np.testing.assert_allclose(q_d, q_c, atol=1e-8)
    np.testing.assert_allclose(dq_c, 1.1 * OMEGA / math.pi, atol=1e-6)
    np.testing.assert_allclose(dq_d, dq_c, atol=1e-6)


def test_uniform_swing_lands_slower_on_the_plane_ahead_and_never_backwards() -> None:
    """theta_l = theta_s,next - 2 k Delta theta, clamped at 0: a leg bound for the wall lands gently."""
    _, dq = _uniform(math.pi - 1e-9, delta=0.5)
    np.testing.assert_allclose(dq, (0.78 - 2 * 0.2 * 0.5) * OMEGA / math.pi, atol=1e-6)
    _, dq0 = _uniform(math.pi - 1e-9, delta=math.pi / 2, theta_s=np.full(6, 0.3))
    np.testing.assert_allclose(dq0, 0.0, atol=1e-6)  # 0.3 - 0.2 pi < 0: clamped
    for delta in (0.0, math.pi / 2, -0.6):
        rates = [_uniform(phi, delta)[1] for phi in np.linspace(1e-6, math.pi - 1e-6, 200)]
        assert np.min(rates) >= -1e-12


def test_uniform_targets_over_a_network_cycle(params) -> None:
    """On the Hopf network: one cycle advances exactly 2 pi, the rate matches the targets'
    finite difference, and the peak swing rate is below (14)'s."""
    c = params.cpg
    net = HopfNetwork(c.omega, c.radius, c.sigma, c.coupling)
    dt = 0.002
    d = np.zeros(6)

    def targets():
        rates = net.derivative(net.state)
        return hip_targets_uniform(net.state[:, 0], net.state[:, 1], rates[:, 0], rates[:, 1], TS,
                                   swing_angle(TS, d, 0.2), d, net.cycles)

    q0, _ = targets()
    prev, prev_rate = q0, None
    peak = 0.0
    for _ in range(int(round(1.0 / c.omega / dt))):
        net.step(dt)
        q, rate = targets()
        assert np.all(q >= prev - 1e-12)
        if prev_rate is not None:
            np.testing.assert_allclose((q - prev) / dt, 0.5 * (rate + prev_rate), atol=0.05)
        peak = max(peak, float(np.max(rate)))
        prev, prev_rate = q, rate
    np.testing.assert_allclose(prev - q0, 2 * math.pi, atol=1e-6)
    paper_peak = (2 * math.pi - 0.78) / 2 * math.pi / 2 * 2 * math.pi * c.omega
    assert peak < 0.8 * paper_peak
