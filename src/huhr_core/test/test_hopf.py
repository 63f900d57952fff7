"""Hopf network (12)-(13): limit cycle, frequency, tripod locking, cycle counting."""

from __future__ import annotations

import numpy as np
import pytest

from huhr_core.angles import wrap_to_pi
from huhr_core.geometry import tripod_phase
from huhr_core.hopf import HopfNetwork


def _net(params, **kw) -> HopfNetwork:
    c = params.cpg
    return HopfNetwork(c.omega, c.radius, c.sigma, kw.pop("coupling", c.coupling), **kw)


@pytest.mark.parametrize("start", [[0.05, 0.0], [2.5, -1.0]])
def test_single_oscillator_converges_to_radius_and_frequency(params, start) -> None:
    net = _net(params, coupling=0.0, initial_state=np.tile(start, (6, 1)))
    dt = 0.002
    for _ in range(int(10 / dt)):
        net.step(dt)
    r = np.hypot(*net.state.T)
    np.testing.assert_allclose(r, params.cpg.radius, rtol=1e-6)
    # frequency: count phase advance over 10 s on the limit cycle
    unwrapped, last = 0.0, net.phase[0]
    for _ in range(int(10 / dt)):
        net.step(dt)
        unwrapped += float(wrap_to_pi(net.phase[0] - last))
        last = net.phase[0]
    assert unwrapped / (2 * np.pi * 10) == pytest.approx(params.cpg.omega, rel=1e-4)


@pytest.mark.parametrize("seed", range(5))
def test_tripod_phase_locks_from_random_states(params, seed: int) -> None:
    rng = np.random.default_rng(seed)
    net = _net(params, initial_state=rng.uniform(-1.5, 1.5, size=(6, 2)))
    for _ in range(int(30 / params.control.period)):
        net.step(params.control.period)
    rel = wrap_to_pi(net.phase - net.phase[0] - (tripod_phase() - tripod_phase()[0]))
    np.testing.assert_allclose(rel, 0.0, atol=1e-3)
    np.testing.assert_allclose(np.hypot(*net.state.T), params.cpg.radius, rtol=1e-3)


def test_locked_network_is_on_the_limit_cycle(params) -> None:
    net = _net(params)
    np.testing.assert_allclose(net.derivative(net.state)[:, 0], -2 * np.pi * params.cpg.omega * net.state[:, 1])
    assert net.stance.tolist() == [True, False, False, True, True, False]


def test_cycles_count_one_per_period(params) -> None:
    net = _net(params)
    period = 1.0 / params.cpg.omega
    steps = int(round(5 * period / params.control.period))
    for _ in range(steps):
        net.step(params.control.period)
    np.testing.assert_array_equal(net.cycles, 5)


def test_same_inputs_same_states(params) -> None:
    a, b = _net(params), _net(params)
    for _ in range(200):
        a.step(0.02)
        b.step(0.02)
    np.testing.assert_array_equal(a.state, b.state)


def test_bad_time_step_and_state_are_refused(params) -> None:
    net = _net(params)
    for dt in (0.0, -0.02, float("nan")):
        with pytest.raises(ValueError):
            net.step(dt)
    with pytest.raises(ValueError):
        net.set_state(np.full((6, 2), np.nan), np.zeros(6))


def _printed_rhs(x: np.ndarray, omega: float, radius: float, sigma: float, coupling: float) -> np.ndarray:
    """(12) with the diffusive coupling (13), oscillator by oscillator, as the module docstring writes it."""
    pattern = tripod_phase()
    out = np.zeros_like(x)
    for i in range(6):
        u, v = x[i]
        g = sigma * (radius**2 - u * u - v * v)
        out[i] = [g * u - 2 * np.pi * omega * v, g * v + 2 * np.pi * omega * u]
        for j in range(6):
            if j != i:
                a = pattern[i] - pattern[j]
                rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
                out[i] += coupling * (rot @ x[j] - x[i])
    return out


def test_matrix_form_is_the_printed_right_hand_side_and_follows_configure(params) -> None:
    """The one-matrix form of the linear terms is (12)-(13) term by term, also after
    the parameters change at runtime (the cpg node's on-set path: ``configure``)."""
    c = params.cpg
    net = _net(params)
    rng = np.random.default_rng(3)
    for x in rng.normal(size=(50, 6, 2)):
        np.testing.assert_allclose(net.derivative(x), _printed_rhs(x, c.omega, c.radius, c.sigma, c.coupling), atol=1e-12)
    net.configure(omega=2 * c.omega, radius=1.5, sigma=3.0, coupling=0.2)
    for x in rng.normal(size=(50, 6, 2)):
        np.testing.assert_allclose(net.derivative(x), _printed_rhs(x, 2 * c.omega, 1.5, 3.0, 0.2), atol=1e-12)
