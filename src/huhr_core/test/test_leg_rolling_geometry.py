"""(2) derived from the rolling of the C-leg (huhr_core.leg module note), in pure geometry.

The reference here is independent of leg.py's closed forms: the leg is the point set of
huhr_core.geometry.arc_points, turned about the hip; its height above the plane is the depth of
its lowest point (plus the thickness r_c: a capsule's lowest point is its axis's, r_c lower),
and without slip the contact point is the instantaneous centre of rotation, so the hip travels
dx = h dphi along the plane.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.geometry import arc_points
from huhr_core.leg import capsule_hip_displacement, contact_arc_angle, hip_displacement, hip_on_plane
from huhr_core.params import Params

SMOOTH = 4000
"""segments of the dense arc that stands in for the smooth semicircle (its sag: 7.7e-8 l_r, 6.6 nm)."""


def roll(points: np.ndarray, r_c: float, theta_s: float, n: int = 801) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(phi, x, h, contact index) of a leg of arc points rolling through one stance, body level."""
    phi = np.linspace(-0.5 * theta_s, 0.5 * theta_s, n)
    # turning the leg by phi about +y (the hinge axis, mjcf): z' = -sin(phi) x + cos(phi) z
    z = -np.sin(phi)[:, None] * points[None, :, 0] + np.cos(phi)[:, None] * points[None, :, 2]
    low = np.argmin(z, axis=1)
    h = -z[np.arange(n), low] + r_c
    x = np.concatenate([[0.0], np.cumsum(0.5 * (h[1:] + h[:-1]) * np.diff(phi))])
    return phi, x, h, low


@pytest.mark.parametrize("theta_s", [0.2, math.pi / 3, 0.78, 1.2, math.pi / 2])
def test_eq2_is_the_rolling_of_the_ideal_semicircle(params: Params, theta_s: float) -> None:
    l_r = params.legs.radius
    _, x, h, _ = roll(arc_points(l_r, SMOOTH), 0.0, theta_s)
    l_x, l_y = hip_displacement(theta_s, l_r)
    assert x[-1] == pytest.approx(l_x, abs=1e-6)  # m; the trapezoid rule's error on 801 samples
    assert h.max() - h.min() == pytest.approx(l_y, abs=1e-8)


def test_the_hip_path_matches_the_rolled_arc(params: Params) -> None:
    l_r, r_c, theta_s = params.legs.radius, params.legs.capsule_radius, params.gait.theta_s0
    phi, x, h, _ = roll(arc_points(l_r, SMOOTH), r_c, theta_s)
    ref = np.array([hip_on_plane(f, l_r, r_c) for f in phi])
    np.testing.assert_allclose(h, ref[:, 1], atol=1e-9)
    np.testing.assert_allclose(x, ref[:, 0] - ref[0, 0], atol=1e-6)


def test_the_contact_is_on_the_arc_before_q_pi_and_on_the_tip_after(params: Params) -> None:
    # phi up to just short of +-pi/2: at +pi/2 the diameter lies flat and the hip ties with the tip
    phi, _, _, low = roll(arc_points(params.legs.radius, SMOOTH), 0.0, math.pi - 0.02)
    angle = low * math.pi / SMOOTH  # the arc angle of the lowest point (arc_points: 0 at the hip, pi at the tip)
    expected = np.array([contact_arc_angle(f) for f in phi])
    np.testing.assert_allclose(angle, expected, atol=2 * math.pi / SMOOTH)
    assert np.all(angle[phi > 0] == math.pi)
    assert np.all(angle[phi < -1e-3] < math.pi)


def test_the_hip_peaks_at_q_pi_and_ends_lowest(params: Params) -> None:
    l_r, theta_s = params.legs.radius, params.gait.theta_s0
    h1, h3, h2 = (hip_on_plane(f, l_r)[1] for f in (-0.5 * theta_s, 0.0, 0.5 * theta_s))
    assert h3 == pytest.approx(2 * l_r)
    assert h2 == pytest.approx(2 * l_r * math.cos(0.5 * theta_s))
    assert h1 == pytest.approx(l_r * (1 + math.cos(0.5 * theta_s)))
    assert h2 < h1 < h3
    assert h1 - h2 == pytest.approx(0.5 * hip_displacement(theta_s, l_r)[1])  # the hip ends l_y / 2 lower


def test_the_two_pieces_join_smoothly_at_q_pi(params: Params) -> None:
    l_r, r_c, eps = params.legs.radius, params.legs.capsule_radius, 1e-7
    for side in (-1.0, 1.0):
        x, h = hip_on_plane(side * eps, l_r, r_c)
        assert h == pytest.approx(2 * l_r + r_c, abs=1e-8)
        assert x / (side * eps) == pytest.approx(2 * l_r + r_c, rel=1e-6)  # dx/dphi = h: no slip at the switch


def test_the_thickness_lengthens_the_stride_by_theta_s_r_c_and_lifts_the_hip(params: Params) -> None:
    l_r, r_c = params.legs.radius, params.legs.capsule_radius
    for theta_s in (0.3, 0.78, 1.2):
        _, x, h, _ = roll(arc_points(l_r, SMOOTH), r_c, theta_s)
        l_x, l_y = capsule_hip_displacement(theta_s, l_r, r_c)
        assert x[-1] == pytest.approx(l_x, abs=1e-6)
        assert l_x - hip_displacement(theta_s, l_r)[0] == pytest.approx(theta_s * r_c, abs=1e-12)
        assert h.max() - h.min() == pytest.approx(l_y, abs=1e-8)
        assert l_y == pytest.approx(hip_displacement(theta_s, l_r)[1], abs=1e-15)
        assert h.max() == pytest.approx(params.leg_reach, abs=1e-8)
    # not (2) with the rolling radius l_r + r_c: S stays at l_r from O and 2 l_r from the tip
    theta_s = params.gait.theta_s0
    wrong = hip_displacement(theta_s, l_r + r_c)[0]
    assert wrong - capsule_hip_displacement(theta_s, l_r, r_c)[0] > 5e-3


def test_the_capsule_chain_of_the_mjcf_is_within_its_sag_of_the_smooth_leg(params: Params) -> None:
    # the bound test_leg_rolling.py (huhr_sim_bridge) builds its tolerances on
    l_r, r_c, seg, theta_s = params.legs.radius, params.legs.capsule_radius, params.legs.segments, params.gait.theta_s0
    sag = l_r * (1.0 - math.cos(0.5 * math.pi / seg))
    phi, x, h, _ = roll(arc_points(l_r, seg), r_c, theta_s)
    smooth = np.array([hip_on_plane(f, l_r, r_c)[1] for f in phi])
    assert np.all(h <= smooth + 1e-12)
    assert np.max(smooth - h) == pytest.approx(sag, rel=0.01)
    l_x, l_y = capsule_hip_displacement(theta_s, l_r, r_c)
    assert abs(x[-1] - l_x) < 0.2e-3  # m: the chain's stride is 0.12 mm short at 10 segments
    assert h.max() - h.min() == pytest.approx(l_y, abs=sag)


def test_hip_on_plane_refuses_a_leg_turned_past_its_side() -> None:
    with pytest.raises(ValueError, match="outside"):
        hip_on_plane(2.0, 0.086)
