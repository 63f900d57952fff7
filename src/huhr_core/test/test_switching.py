"""Switch signals (21) and the pitch-change fallback for c1."""

from __future__ import annotations

import math

import pytest

from huhr_core.switching import (
    PitchChangeDetector,
    c1,
    c1_crease_threshold,
    c1_from_range,
    c2,
    c2_threshold,
    crease_distance,
    pitch_rise_threshold,
)


def test_c1_switches_at_D(params) -> None:
    d = params.switching.distance_threshold
    assert c1(d, d)
    assert c1(d - 1e-6, d)
    assert not c1(d + 1e-6, d)
    assert not c1(float("inf"), d)
    assert not c1(float("nan"), d)
    assert not c1(-0.1, d)


def test_c2_switches_at_vartheta(params) -> None:
    v = params.switching.pitch_threshold
    wall = math.pi / 2
    assert c2(wall - v + 1e-12, wall, v)
    assert c2(wall + v - 1e-12, wall, v)
    assert not c2(wall - v - 1e-6, wall, v)
    assert not c2(float("nan"), wall, v)


def test_pitch_rise_detector(params) -> None:
    s = params.switching
    det = PitchChangeDetector(s.pitch_rise, s.pitch_rise_window)
    t = 0.0
    # walking on the floor: pitch wobbles by a few hundredths
    for k in range(200):
        assert not det.update(t, 0.03 * math.sin(k * 0.3))
        t += 0.02
    # nose rises on the wall faster than the window
    fired = False
    for k in range(50):
        fired = det.update(t, 0.01 * k)
        t += 0.02
        if fired:
            break
    assert fired
    assert 0.01 * k > s.pitch_rise - 0.03


def test_detector_refuses_time_going_backwards() -> None:
    det = PitchChangeDetector(0.1, 1.0)
    det.update(1.0, 0.0)
    with pytest.raises(ValueError, match="time order"):
        det.update(0.5, 0.0)


def _range_along_body_x(s0: float, change: float, epsilon: float, h: float) -> float:
    """Ground geometry: the range d along body +x (pitched epsilon above plane k, at height h) to
    a plane rising by ``change`` from a line s0 ahead, by marching the ray (not the closed form)."""
    from scipy.optimize import brentq

    def above(t: float) -> float:  # the ray point's height over plane k+1, along that plane's normal
        x, z = t * math.cos(epsilon), h + t * math.sin(epsilon)
        return -(x - s0) * math.sin(change) + z * math.cos(change)

    return float(brentq(above, 0.0, 50.0, xtol=1e-13))


@pytest.mark.parametrize("degrees", [10.0, 20.0, 30.0])
def test_c1_geometry_on_shallow_slopes(params, degrees: float) -> None:
    """(21) as printed cannot see a shallow slope: the ray along body +x meets it no nearer than
    h cot(Delta) beyond the line where the planes meet. c1 on the crease distance does, and starts
    the transition the same lead before the front legs meet any plane as before a wall."""
    s, h, r, hip_x = params.switching, params.ride_height, params.leg_reach, params.legs.hip_x
    change = math.radians(degrees)
    assert abs(h - 0.184) < 1e-9  # 2 l_r + the leg's thickness, hip_z = 0
    nearest = _range_along_body_x(0.0, change, 0.0, h)  # the crease right under the centre of mass
    assert abs(nearest - h / math.tan(change)) < 1e-9
    if degrees <= 20.0:
        assert nearest > s.distance_threshold  # 1.04 / 0.51 m: d <= D never fires
    threshold = c1_crease_threshold(s.distance_threshold, change, r)
    expected = {10.0: 0.3321, 20.0: 0.3484, 30.0: 0.3653}[degrees]  # m: D - r (1 - tan(Delta/2))
    assert abs(threshold - expected) < 1e-3
    touch = hip_x + r * math.tan(0.5 * change)  # the front legs' reach first touches the plane
    assert abs((threshold - touch) - (s.distance_threshold - hip_x - r)) < 1e-12  # the wall's lead, 0.096 m
    assert 0.05 < threshold - touch < 0.15
    for epsilon in (-0.03, 0.0, 0.03):  # the gait pitches the body a few hundredths
        for s0 in (threshold - 0.01, threshold + 0.01):
            d = _range_along_body_x(s0, change, epsilon, h)
            assert abs(crease_distance(d, change, epsilon, h) - s0) < 1e-9
            assert c1_from_range(d, change, epsilon, h, threshold) == (s0 < threshold)
    assert not c1_from_range(math.inf, change, 0.0, h, threshold)
    assert not c1_from_range(-0.1, change, 0.0, h, threshold)
    assert not c1_from_range(math.nan, change, 0.0, h, threshold)


def test_c1_at_a_wall_is_21_as_printed(params) -> None:
    s = params.switching
    wall = math.pi / 2
    assert c1_crease_threshold(s.distance_threshold, wall, params.leg_reach) == s.distance_threshold
    assert crease_distance(0.4, wall, 0.0, params.ride_height) == 0.4
    assert abs(crease_distance(0.4, wall, 0.02, params.ride_height) - 0.4 * math.cos(0.02)) < 1e-15


@pytest.mark.parametrize(("degrees", "vartheta"), [(10.0, 0.0436), (20.0, 0.0873), (30.0, 0.1309), (60.0, 0.2618), (90.0, 0.3)])
def test_c2_band_on_shallow_slopes(params, degrees: float, vartheta: float) -> None:
    """c2's band shrinks with the change in pitch, so that c2 comes no earlier than the rear legs
    take the new plane; from 69 degrees on it is vartheta of the parameter file."""
    s = params.switching
    change = math.radians(degrees)
    band = c2_threshold(s.pitch_threshold, change, s.rear_legs_at)
    assert abs(band - vartheta) < 1e-4
    assert change - band >= s.rear_legs_at * change - 1e-12  # not before the rear legs' fraction
    assert not c2(s.rear_legs_at * change - 0.01, change, band)
    assert c2(change - 0.9 * band, change, band)
    rise = pitch_rise_threshold(s.pitch_rise, change, s.pitch_rise_fraction)
    assert 0.0 < rise <= min(s.pitch_rise, 0.5 * change) + 1e-12  # the detector fires before the body is halfway up
