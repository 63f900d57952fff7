"""C-leg kinematics (2) and the support angle on the next plane (10)-(11)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.leg import (
    hip_displacement,
    next_plane_support_angle,
    rear_hip_travel,
)


def test_eq2_gives_2_3_cm_at_pi_over_3(params) -> None:
    l_x, l_y = hip_displacement(math.pi / 3, params.legs.radius)
    assert l_y == pytest.approx(0.023, abs=5e-4)  # Sec. II-B: "l_y only varies by 2.3 cm"
    # hand computation: (pi/6 + 3 sin(pi/6)) * 0.086 = (0.5236 + 1.5) * 0.086
    assert l_x == pytest.approx((math.pi / 6 + 1.5) * 0.086, rel=1e-12)


def test_eq2_travel_grows_with_support_angle(params) -> None:
    xs = [hip_displacement(t, params.legs.radius)[0] for t in np.linspace(0.05, math.pi, 50)]
    assert np.all(np.diff(xs) > 0)


def test_eq10_on_one_plane_rear_follows_front() -> None:
    assert rear_hip_travel(0.1, 0.44, 0.0) == pytest.approx(0.1)


def test_eq10_vertical_wall_hand_value() -> None:
    # L = 0.44, a = 0.2, dtheta = pi/2: b = L - sqrt(L^2 - a^2)
    assert rear_hip_travel(0.2, 0.44, math.pi / 2) == pytest.approx(0.44 - math.sqrt(0.44**2 - 0.04))
    with pytest.raises(ValueError):
        rear_hip_travel(0.5, 0.44, math.pi / 2)


def test_eq11_equal_planes_give_the_same_support_angle(params) -> None:
    for theta_s1 in (0.3, 0.78, 1.2):
        got = next_plane_support_angle(theta_s1, params.legs.radius, params.hip_span, 0.0, params.gait.theta_s2_max)
        assert got == pytest.approx(theta_s1, abs=1e-9)


@pytest.mark.parametrize("pitch_change", [math.pi / 6, math.pi / 4, math.pi / 2])
def test_eq11_solution_satisfies_the_rigid_body_constraint(params, pitch_change: float) -> None:
    l_r, span = params.legs.radius, params.hip_span
    theta_s2 = next_plane_support_angle(0.78, l_r, span, pitch_change, params.gait.theta_s2_max)
    a, _ = hip_displacement(theta_s2, l_r)
    b = rear_hip_travel(a, span, pitch_change)
    assert b == pytest.approx(hip_displacement(0.78, l_r)[0], abs=1e-9)
    # the front leg must roll further on a steeper plane for the rear to keep its stride
    assert theta_s2 > 0.78


def test_eq11_is_clamped_when_no_solution_fits(params) -> None:
    got = next_plane_support_angle(1.3, params.legs.radius, 0.2, math.pi / 2, 1.5)
    assert got <= 1.5
