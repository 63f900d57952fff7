"""No-slip constraint and force transfer (3)-(6)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.no_slip import (
    pressing_force,
    required_pressing,
    torque_force_components,
    touchpoint_rotation,
)


def test_eq3_hand_values() -> None:
    tau = np.array([2.0])
    # q = pi - 0.4, theta - theta_bar = 0.2 -> half angle = (0.4 + 0.2) / 2 = 0.3
    f_x, f_y = torque_force_components(tau, np.array([math.pi - 0.4]), 0.2, np.array([0.0]), 0.1)
    assert f_x[0] == pytest.approx(2.0 / 0.2)
    assert f_y[0] == pytest.approx(10.0 * math.tan(0.3))


def test_eq3_accepts_unwrapped_angles() -> None:
    q = np.array([math.pi - 0.3])
    a = torque_force_components([1.0], q, 0.0, [0.0], 0.086)
    b = torque_force_components([1.0], q + 6 * math.pi, 0.0, [0.0], 0.086)
    np.testing.assert_allclose(a, b, atol=1e-12)


def test_eq4_normal_force_meets_friction_cone() -> None:
    f_x = np.array([3.0, -3.0, 0.0, 3.0])
    f_y = np.array([0.0, 1.0, 0.0, 50.0])
    f_t = required_pressing(f_x, f_y, mu=0.6, margin=1.2, min_normal_force=2.0)
    normal = f_t + f_y
    assert np.all(np.abs(f_x) <= 0.6 * normal + 1e-12)
    assert f_t[0] == pytest.approx(1.2 * 3.0 / 0.6)
    assert f_t[2] == pytest.approx(2.0)  # zero torque still presses with the minimum force
    assert f_t[3] == 0.0  # the torque alone already presses hard enough; never pull


@pytest.mark.parametrize(("theta", "phi", "pitch"), [(0.0, 0.0, 0.0), (0.3, 0.2, 0.0), (1.2, -0.1, math.pi / 2)])
def test_eq5_is_a_rotation(theta: float, phi: float, pitch: float) -> None:
    r = touchpoint_rotation(theta, phi, pitch)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)


def test_eq6_on_the_floor_the_thrust_presses_down() -> None:
    stance = np.array([1, 0, 0, 1, 1, 0], dtype=bool)
    force = pressing_force(np.full(6, 5.0), stance, 0.0, 0.0, np.zeros(6))
    np.testing.assert_allclose(force, [0.0, -15.0, 0.0], atol=1e-12)  # -Y_p: onto the floor


def test_eq6_swing_legs_need_no_pressing() -> None:
    force = pressing_force(np.full(6, 5.0), np.zeros(6, dtype=bool), 0.0, 0.0, np.zeros(6))
    np.testing.assert_allclose(force, 0.0)


def test_eq6_legs_on_two_planes_press_along_each_normal() -> None:
    # body pitched 45 deg, front legs on a vertical wall, rear legs on the floor
    theta = math.pi / 4
    pitches = np.array([math.pi / 2, math.pi / 2, 0, 0, 0, 0])
    stance = np.array([1, 0, 0, 0, 0, 1], dtype=bool)
    force = pressing_force(np.full(6, 4.0), stance, theta, 0.0, pitches)
    # leg 1 presses into the wall: its inward normal in body coordinates is -(sin(-pi/4), cos(-pi/4), 0)
    front = -4.0 * np.array([math.sin(theta - math.pi / 2), math.cos(theta - math.pi / 2), 0.0])
    rear = -4.0 * np.array([math.sin(theta), math.cos(theta), 0.0])
    np.testing.assert_allclose(force, front + rear, atol=1e-12)
