"""The mode switcher beyond the paper (huhr_core.mode): a convex edge (the pitch falls), the settle
time after a transition, and SWIM from take-off to the pressed landing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.mode import CLIMB, SWIM, TRANSITION, ModeSwitcher
from huhr_core.params import load_params

DT = 0.02
WALL, TOP = math.pi / 2, 0.0


def feed(switcher: ModeSwitcher, t0: float, t1: float, pitch, distance=None) -> list:
    """Outputs for t in [t0, t1) at the control period, the pitch (and range) a function of t."""
    out = []
    for k in range(round((t1 - t0) / DT)):
        t = t0 + k * DT
        out.append(switcher.update(t, pitch(t), distance(t) if callable(distance) else distance))
    return out


@pytest.fixture
def params():
    return load_params()


def test_a_falling_pitch_starts_the_convex_transition_front_legs_first(params) -> None:
    """On the wall (k = 1) of floor -> wall -> top, the body tipping over the top's edge (the pitch
    falling) starts the transition to the top; the middle and rear legs follow as the pitch falls by
    their fractions of Delta = -pi/2; c2 once it lies within vartheta of the top's pitch. A forward
    range sees nothing at a convex edge, so c1 comes from the pitch even with a range sensor."""
    s = ModeSwitcher(params, (0.0, WALL, TOP))
    s.resume(CLIMB, 1, [WALL] * 6)
    on_wall = feed(s, 0.0, 3.0, lambda t: WALL, math.inf)
    assert all(o.mode == CLIMB and o.wall_index == 1 for o in on_wall)
    fall = feed(s, 3.0, 6.0, lambda t: WALL - 0.6 * (t - 3.0), math.inf)  # 0.6 rad/s over the edge
    start = next(i for i, o in enumerate(fall) if o.mode == TRANSITION)
    assert fall[start].wall_index == 2 and fall[start].c1
    t_c1 = 3.0 + start * DT
    rise = params.switching.pitch_rise
    assert WALL - 0.6 * (t_c1 - 3.0) == pytest.approx(WALL - rise, abs=0.6 * DT + 1e-9)  # a fall of pitch_rise
    legs = np.array([o.leg_wall_pitch for o in fall[start:]])
    pitch = np.array([WALL - 0.6 * (3.0 + (start + i) * DT - 3.0) for i in range(len(legs))])
    assert np.all(legs[:, :2] == TOP)  # front legs on the top at c1
    middle = np.flatnonzero(legs[:, 2] == TOP)[0]
    rear = np.flatnonzero(legs[:, 4] == TOP)[0]
    sw = params.switching
    assert pitch[middle] <= WALL + sw.middle_legs_at * (TOP - WALL) < pitch[middle - 1]
    end = next(i for i, o in enumerate(fall) if i > start and o.mode == CLIMB)
    assert fall[end].wall_index == 2 and abs(WALL - 0.6 * (3.0 + end * DT - 3.0)) <= sw.pitch_threshold + 1e-9
    assert middle < rear <= end - start


def test_after_a_transition_the_detector_waits_for_the_body_to_settle(params) -> None:
    """The wall's transition overshoots past 90 degrees and rocks back: within switching.settle_time
    of c2 that fall is not taken for the convex edge at the wall's top."""
    s = ModeSwitcher(params, (0.0, WALL, TOP))
    s.resume(TRANSITION, 1, [WALL, WALL, WALL, WALL, 0.0, 0.0])
    out = feed(s, 0.0, 0.1, lambda t: WALL - 0.1)  # within vartheta: c2
    assert out[0].mode == CLIMB and out[0].wall_index == 1
    settle = params.switching.settle_time
    assert settle > 1.0
    # overshoot to 1.75 rad and back to 1.3 within the settle time: still climbing the wall
    rock = feed(s, 0.1, settle, lambda t: WALL + 0.2 * math.sin(2.0 * math.pi * t / 1.2))
    assert all(o.mode == CLIMB for o in rock)
    # once settled, the same fall does start it
    later = feed(s, settle + 0.1, settle + 3.0, lambda t: WALL if t < settle + 1.0 else WALL - 0.5 * (t - settle - 1.0))
    assert any(o.mode == TRANSITION for o in later)


def test_swim_takes_off_lands_on_the_range_and_climbs_once_pressed(params) -> None:
    sw = params.swim
    s = ModeSwitcher(params, (0.0, WALL), swim=(1.0, 1))
    before = feed(s, 0.0, 1.0, lambda t: 0.0, 3.0)
    assert all(o.mode == CLIMB and o.wall_index == 0 for o in before)
    far = feed(s, 1.0, 4.0, lambda t: 0.0, lambda t: 3.0 - 1.0 * (t - 1.0))  # swimming toward the wall
    assert all(o.mode == SWIM and o.wall_index == 1 and o.wall_pitch == WALL for o in far)
    assert all(np.all(o.leg_wall_pitch == WALL) for o in far)
    landing = [o.c1 for o in far]
    first = landing.index(True)
    assert 3.0 - 1.0 * first * DT <= sw.land_distance and not any(landing[:first]) and all(landing[first:])
    # pitching up toward the wall: the range reads nothing now, c1 stays (latched), no CLIMB before c2 has held
    up = feed(s, 4.0, 6.0, lambda t: min(WALL, 0.8 * (t - 4.0)), math.inf)
    assert all(o.mode == SWIM and o.c1 for o in up)
    settled_from = next(i for i, o in enumerate(up) if o.c2)
    pressed = feed(s, 6.0, 7.0, lambda t: WALL, math.inf)
    climbing = [i for i, o in enumerate(pressed) if o.mode == CLIMB]
    assert climbing and climbing[0] * DT + 2.0 - settled_from * DT == pytest.approx(sw.press_settle, abs=DT + 1e-9)
    assert pressed[climbing[0]].wall_index == 1
    # and it swims only once: on the wall it climbs on
    assert all(o.mode == CLIMB for o in feed(s, 7.0, 9.0, lambda t: WALL, math.inf))


def test_swim_resumes_toward_its_target_and_refuses_another(params) -> None:
    s = ModeSwitcher(params, (0.0, WALL), swim=(1.0, 1))
    s.resume(SWIM, 1, [WALL] * 6)
    assert s.update(5.0, 0.0, 3.0).mode == SWIM
    with pytest.raises(ValueError, match="SWIM toward plane 0"):
        s.resume(SWIM, 0, [0.0] * 6)
    with pytest.raises(ValueError, match="swim target plane 2"):
        ModeSwitcher(params, (0.0, WALL), swim=(1.0, 2))
