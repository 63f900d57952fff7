"""Switch signals (21) and the pitch-change fallback for c1."""

from __future__ import annotations

import math

import pytest

from huhr_core.switching import PitchChangeDetector, c1, c2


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
