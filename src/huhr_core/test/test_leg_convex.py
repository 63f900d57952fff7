"""Convex edges (beyond the paper): (10)-(11) for a falling pitch, the front leg's reach over the
edge, and (9)/(14) with a negative Delta theta_i (docs/equations.md, "Convex edges (our extension)")."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from huhr_core.gait import PAPER, UNIFORM, hip_targets, hip_targets_uniform, support_angles_on_planes, swing_angle
from huhr_core.leg import (
    convex_hip_path,
    edge_reach,
    edge_touch,
    hip_displacement,
    next_plane_support_angle,
    rear_hip_travel,
)

CONVEX = (-math.pi / 2, -math.pi / 3, -math.pi / 6, -0.05, -2 * math.pi / 3)


def _rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _surface_distance(point: np.ndarray, pitch_change: float) -> float:
    """Distance from a point to the surface of plane 1 (x <= 0 of the line y = 0) and plane 2 (the
    half-line from the edge along plane 1's direction turned by pitch_change)."""
    d2 = _rotation(pitch_change) @ np.array([1.0, 0.0])
    on_1 = np.array([min(point[0], 0.0), 0.0])
    on_2 = max(float(point @ d2), 0.0) * d2
    return float(min(np.linalg.norm(point - on_1), np.linalg.norm(point - on_2)))


def _front_hip(a: float, h: float, pitch_change: float) -> np.ndarray:
    """The front hip built from rotations: h off the edge turned with it, then along plane 2."""
    up = np.array([0.0, h])
    if a <= h * -pitch_change:
        return _rotation(-a / h) @ up
    d2 = _rotation(pitch_change) @ np.array([1.0, 0.0])
    return _rotation(pitch_change) @ up + (a + h * pitch_change) * d2


@pytest.mark.parametrize("pitch_change", CONVEX)
@pytest.mark.parametrize("h", [0.184, 0.05])
def test_rear_travel_keeps_the_rigid_span_at_a_convex_edge(params, pitch_change: float, h: float) -> None:
    span = params.hip_span
    for a in (0.01, 0.08, 0.15, 0.3):
        front = np.array(convex_hip_path(a, h, pitch_change))
        np.testing.assert_allclose(front, _front_hip(a, h, pitch_change), atol=1e-12)
        assert _surface_distance(front, pitch_change) == pytest.approx(h, abs=1e-12)  # the offset path
        b = rear_hip_travel(a, span, pitch_change, h)
        rear = np.array([b - span, h])  # started L behind the edge, h above plane 1
        assert float(np.linalg.norm(front - rear)) == pytest.approx(span, abs=1e-9)
        assert 0.0 < b <= a + 1e-12  # the front hip turns away: the rear advances no more than it


def test_the_path_is_continuous_where_the_arc_meets_plane_2() -> None:
    h, change = 0.184, -math.pi / 6
    joint = h * -change
    np.testing.assert_allclose(convex_hip_path(joint - 1e-9, h, change), convex_hip_path(joint + 1e-9, h, change), atol=3e-9)


def test_hips_on_the_planes_mirror_the_concave_edge(params) -> None:
    """(10) is even in the pitch change: Fig. 9 mirrored."""
    l_r, span, top = params.legs.radius, params.hip_span, params.gait.theta_s2_max
    for change in (math.pi / 6, math.pi / 4, math.pi / 2):
        assert rear_hip_travel(0.2, span, -change) == rear_hip_travel(0.2, span, change)
        for theta_s1 in (0.3, 0.78, 1.3):
            mirror = next_plane_support_angle(theta_s1, l_r, span, -change, top)
            assert mirror == pytest.approx(next_plane_support_angle(theta_s1, l_r, span, change, top), abs=1e-10)


def _printed_eq11(theta_s1: float, l_r: float, span: float, change: float, top: float) -> float:
    """(11) as printed, solved here: L + l_x(t2) cos - sqrt(L^2 - (l_x(t2) sin)^2) = l_x(t1)."""
    target = hip_displacement(theta_s1, l_r)[0]

    def residual(t: float) -> float:
        a = hip_displacement(t, l_r)[0]
        return span + a * math.cos(change) - math.sqrt(span**2 - (a * math.sin(change)) ** 2) - target

    return float(brentq(residual, 1e-9, top, xtol=1e-12))


def test_concave_edges_are_unchanged(params) -> None:
    l_r, span, top, h = params.legs.radius, params.hip_span, params.gait.theta_s2_max, params.leg_reach
    for change in (math.pi / 6, math.pi / 4, math.pi / 2):
        assert rear_hip_travel(0.2, span, change, h) == rear_hip_travel(0.2, span, change)
        for theta_s1 in (0.3, 0.78, 1.1):
            got = next_plane_support_angle(theta_s1, l_r, span, change, top, h)
            assert got == next_plane_support_angle(theta_s1, l_r, span, change, top)  # h does not enter, bit for bit
            assert got == pytest.approx(_printed_eq11(theta_s1, l_r, span, change, top), abs=1e-10)
    # the vertical wall of the paper: 2.098 rad at theta_s0 (docs/equations.md)
    assert next_plane_support_angle(params.gait.theta_s0, l_r, span, math.pi / 2, top, h) == pytest.approx(2.098, abs=1e-3)


@pytest.mark.parametrize("h", [0.0, 0.184])
def test_a_vanishing_pitch_fall_gives_theta_s1(params, h: float) -> None:
    l_r, span, top = params.legs.radius, params.hip_span, params.gait.theta_s2_max
    for theta_s1 in (0.3, 0.78, 1.3):
        for change in (-1e-5, -1e-7):
            assert next_plane_support_angle(theta_s1, l_r, span, change, top, h) == pytest.approx(theta_s1, abs=1e-5)


def test_over_a_wall_top_the_front_stance_stays_on_the_arc(params) -> None:
    """At the top of a vertical wall (-pi/2) the front hip turns about the edge on the arc of
    radius h over its whole first stance (a < h pi/2): it moves nearly along the body, so the
    front leg needs only a little more than theta_s1, far less than the mirror's 2.098 rad."""
    l_r, span, top, h, ts0 = params.legs.radius, params.hip_span, params.gait.theta_s2_max, params.leg_reach, params.gait.theta_s0
    target = hip_displacement(ts0, l_r)[0]
    got = next_plane_support_angle(ts0, l_r, span, -math.pi / 2, top, h)
    a = hip_displacement(got, l_r)[0]
    assert a < h * math.pi / 2
    # on the arc, by hand: b = L + h sin(a/h) - sqrt(L^2 - (h (1 - cos(a/h)))^2)
    assert span + h * math.sin(a / h) - math.sqrt(span**2 - (h * (1 - math.cos(a / h))) ** 2) == pytest.approx(target, abs=1e-9)
    assert ts0 < got < ts0 + 0.1
    mirror = next_plane_support_angle(ts0, l_r, span, -math.pi / 2, top)
    assert mirror > got + 1.2
    # a ramp's top (-pi/6): the hip leaves the arc within the stance, theta_s2 between theta_s1 and the wall top's
    ramp = next_plane_support_angle(ts0, l_r, span, -math.pi / 6, top, h)
    assert hip_displacement(ramp, l_r)[0] > h * math.pi / 6
    assert ts0 < ramp < got
    # a sharper edge than a right angle gives the same stance while the hip stays on the arc
    assert next_plane_support_angle(ts0, l_r, span, -2 * math.pi / 3, top, h) == pytest.approx(got, abs=1e-9)


def test_the_planner_helper_passes_the_hip_height(params) -> None:
    l_r, span, top, h = params.legs.radius, params.hip_span, params.gait.theta_s2_max, params.leg_reach
    walls = np.array([0.0, 0.0, math.pi / 2, math.pi / 2, math.pi / 2, math.pi / 2])  # front legs on the top
    ts = support_angles_on_planes(np.full(6, 0.78), walls, math.pi / 2, l_r, span, top, h)
    assert ts[:2].tolist() == [next_plane_support_angle(0.78, l_r, span, -math.pi / 2, top, h)] * 2
    np.testing.assert_allclose(ts[2:], 0.78)


def _first_contact(x: float, h: float, r: float, change: float) -> tuple[str, float]:
    """Sweep the tip on its circle about the hip (x, h), down from straight up through the front,
    and name the face it first enters the solid (below plane 1's line and below plane 2's)."""
    delta = -change
    phi = np.linspace(-math.pi, math.pi, 100001)
    tip = np.column_stack([x - r * np.sin(phi), h - r * np.cos(phi)])
    n2 = np.array([math.sin(delta), math.cos(delta)])
    inside = (tip[:, 1] <= 0.0) & (tip @ n2 <= 0.0)
    if not inside.any():
        return "none", math.nan
    i = int(np.argmax(inside))
    # the face it crossed: plane 2's if it was already below plane 1's line a step before
    return ("plane 2" if tip[i - 1, 1] <= 0.0 else "plane 1"), float(phi[i])


@pytest.mark.parametrize("change", [-math.pi / 2, -math.pi / 6, -0.2])
def test_edge_reach_against_the_swept_tip(params, change: float) -> None:
    r = params.leg_reach
    h = 2 * params.legs.radius * math.cos(params.gait.theta_s0 / 2) + params.legs.capsule_radius  # lowest hip of a stance
    first, last = edge_reach(h, r, change)
    assert first == pytest.approx(-math.sqrt(r**2 - h**2), abs=1e-12)  # the tip crosses plane 1's line at the edge
    assert math.hypot(first, h) == pytest.approx(r, abs=1e-12)
    for x in np.linspace(first + 1e-3, last - 1e-3, 5):
        face, phi = _first_contact(float(x), h, r, change)
        assert face == "plane 2"
        q, s = edge_touch(float(x), h, r, change)
        assert q - math.pi == pytest.approx(phi, abs=1e-4)
        tip = np.array([x - r * math.sin(q - math.pi), h - r * math.cos(q - math.pi)])
        d2 = _rotation(change) @ np.array([1.0, 0.0])
        assert float(np.linalg.norm(tip - s * d2)) == pytest.approx(0.0, abs=1e-9)  # on plane 2, s down from the edge
        assert s >= 0.0
    assert _first_contact(first - 2e-3, h, r, change)[0] == "plane 1"
    assert _first_contact(last + 2e-3, h, r, change)[0] == "none"


def test_edge_reach_on_a_gentle_fall_ends_where_plane_2_is_one_reach_away(params) -> None:
    r = params.leg_reach
    h = 0.95 * r
    change = -0.5 * math.acos(h / r)  # delta below arccos(h / r)
    _, last = edge_reach(h, r, change)
    hip = np.array([last, h])
    assert _surface_distance(hip, change) == pytest.approx(r, abs=1e-12)  # plane 2's half-line at the reach
    assert edge_touch(last, h, r, change)[0] - math.pi == pytest.approx(-change, abs=1e-6)  # the tip normal to plane 2


def test_at_the_ride_height_the_tip_meets_plane_2_only_on_the_edge(params) -> None:
    r = params.leg_reach  # the hip at q = pi stands the reach above its plane
    for change in (-math.pi / 2, -math.pi / 6):
        first, last = edge_reach(r, r, change)
        assert first == pytest.approx(0.0, abs=1e-12) and last == pytest.approx(0.0, abs=1e-12)
        assert edge_touch(0.0, r, r, change) == pytest.approx((math.pi, 0.0), abs=1e-12)
    with pytest.raises(ValueError):
        edge_reach(1.1 * r, r, -math.pi / 2)
    with pytest.raises(ValueError):
        edge_touch(0.01, r, r, -math.pi / 2)


OMEGA = math.pi  # rad/s, the phase rate of a 0.5 Hz oscillator on its limit cycle


def _cycle(theta_s: float, delta: float, k: float, timing: int) -> tuple[np.ndarray, np.ndarray]:
    """q^d and its rate over one limit cycle at a fixed Delta theta_i, plus the next stance's start."""
    phis = np.concatenate([np.linspace(-math.pi + 1e-9, -1e-9, 80), np.linspace(1e-9, math.pi - 1e-9, 160)])
    ts, d = np.full(6, theta_s), np.full(6, delta)
    tt = swing_angle(ts, d, k)
    qs, rates = [], []
    for phi in phis:
        u, v = np.full(6, math.cos(phi)), np.full(6, math.sin(phi))
        if timing == UNIFORM:
            q, dq = hip_targets_uniform(u, v, -OMEGA * v, OMEGA * u, ts, tt, d, np.zeros(6))
        else:
            q, dq = hip_targets(u, v, -OMEGA * v, 1.0, ts, tt, d, np.zeros(6))
        qs.append(q[0])
        rates.append(dq[0])
    return np.array(qs), np.array(rates)


@pytest.mark.parametrize("timing", [PAPER, UNIFORM])
def test_a_leg_bound_for_the_lower_plane_never_runs_backwards(params, timing: int) -> None:
    """(14) with Delta theta_i in [-pi/2, 0): the swing theta_ti stays positive, the targets rise
    over the cycle, and at touchdown the next stance starts k |Delta theta_i| ahead of the swing's end."""
    g = params.gait
    assert g.theta_s2_max + g.k * math.pi / 2 < math.pi  # the uniform swing's rate stays a concave, positive parabola
    for theta_s in (g.theta_s_min, g.theta_s0, g.theta_s2_max):
        for delta in np.linspace(-math.pi / 2, -1e-3, 5):
            tt = float(swing_angle([theta_s], [delta], g.k)[0])
            assert tt >= 2 * math.pi - theta_s - g.k * math.pi / 2 > 0.0
            q, rate = _cycle(theta_s, float(delta), g.k, timing)
            assert np.all(np.diff(q) >= -1e-12)
            assert np.min(rate) >= -1e-9
            swing_end = q[-1]
            next_start = theta_s / 2 * -1.0 + math.pi - delta + 2 * math.pi  # (14) at u = -1, one cycle on
            assert next_start - swing_end == pytest.approx(-g.k * delta, abs=1e-6)  # a forward step of k |Delta theta|
            assert next_start > swing_end
