"""The switches between the printed method and the shipped one: 0 gives the paper's formula, 1 ours.

- ``gait.stance_hold``: 0 puts the theta_si of (19) into (14)/(18) at every step (Sec. III-B); 1
  holds it over each stance from its touchdown.
- ``gait.swing_average``: 0 is theta_ti = 2 pi - theta_si + k Delta theta_i as printed after (14);
  1 is 2 pi - (theta_si + theta_si,next)/2 + k Delta theta_i, which lands the swing on the next stance.
- ``switching.use_range``: 0 takes c1 of (21) from the pitch rise alone (Sec. IV), a range or not.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import yaml

from huhr_core.angles import wrap_to_pi
from huhr_core.gait import PAPER, UNIFORM, support_angle_from_error, support_angles_on_planes
from huhr_core.mode import CLIMB, TRANSITION, ModeSwitcher
from huhr_core.params import Params, default_params_file, load_params
from huhr_core.planner import GaitPlanner

WALLS = np.array([math.pi / 2, math.pi / 2, 0.0, 0.0, 0.0, 0.0])
"""The front legs on the wall ahead, the others on the floor: a transition, Delta theta_i != 0."""


def _with(params: Params, **gait: float) -> Params:
    return dataclasses.replace(params, gait=dataclasses.replace(params.gait, **gait))


def _drive(params: Params, seconds: float = 4.0, transition: bool = False):
    """A planner over ``seconds`` with a heading that keeps changing (psi = 0.2 sin(1.3 t), psi_d = 0):
    yields (heading error, output) per 20 ms step."""
    planner = GaitPlanner(params)
    dt = params.control.period
    for k in range(int(round(seconds / dt))):
        t = k * dt
        heading = 0.2 * math.sin(1.3 * t)
        out = planner.update(t, 0.3 if transition else 0.0, heading, 0.0, transition, WALLS if transition else np.zeros(6), 0.0)
        yield float(wrap_to_pi(heading - out.desired_heading)), out


def _eq19(params: Params, error: float, transition: bool) -> np.ndarray:
    """theta_si of (19) for this step's heading error, and (11) for the legs on the wall in a transition."""
    g = params.gait
    ts = support_angle_from_error(error, g.theta_s0, g.k_psi, g.theta_s_min, g.theta_s_max)
    if transition:
        ts = support_angles_on_planes(ts, WALLS, 0.0, params.legs.radius, params.hip_span, g.theta_s2_max)
    return ts


@pytest.mark.parametrize("transition", [False, True], ids=["eq18", "eq14"])
def test_stance_hold_0_is_eq14_with_the_theta_s_of_eq19_at_every_step(params, transition: bool) -> None:
    """Unfiltered (heading_filter 0), on the printed timing law: every step's theta_si is (19)'s, and a
    stance leg's target is theta_si/2 sin(pi/2 u_i) + pi - Delta theta_i (+ 2 pi per completed cycle)."""
    p = _with(params, stance_hold=0, swing_average=0, timing=PAPER, heading_filter=0.0)
    stance_changes = []
    for error, out in _drive(p, transition=transition):
        ts = _eq19(p, error, transition)
        np.testing.assert_allclose(out.support_angle, ts, atol=1e-12)
        delta = (WALLS - 0.3) if transition else np.zeros(6)
        printed = 0.5 * ts * np.sin(0.5 * math.pi * out.u / p.cpg.radius) + math.pi - delta + 2 * math.pi * out.cycle
        np.testing.assert_allclose(out.position[out.stance], printed[out.stance], atol=1e-12)
        stance_changes.append(out.support_angle.copy())
    # the printed theta_s moves under a standing leg: up to k_psi * 0.2 * 1.3 rad/s * 20 ms a step
    steps = np.abs(np.diff(np.array(stance_changes), axis=0))
    assert steps.max() > 0.005


@pytest.mark.parametrize("timing", [PAPER, UNIFORM])
def test_stance_hold_1_keeps_theta_s_over_each_stance(params, timing: int) -> None:
    p = _with(params, stance_hold=1, timing=timing, heading_filter=0.0)
    prev = None
    held = 0
    for _error, out in _drive(p):
        if prev is not None:
            still = out.stance & prev.stance
            np.testing.assert_array_equal(out.support_angle[still], prev.support_angle[still])
            held += int(still.sum())
        prev = out
    assert held > 300  # 4 s, three legs standing at every step


@pytest.mark.parametrize("transition", [False, True], ids=["eq18", "eq14"])
def test_swing_average_0_is_the_printed_theta_t_and_1_lands_on_the_next_stance(params, transition: bool) -> None:
    """With the stance hold on, both forms of theta_ti, exactly; and on one plane (Delta theta_i = 0,
    where (14)'s own k Delta theta_i step at touchdown is absent) what each does at touchdown on the
    printed timing law: 0 lands the swing where the last stance's theta_si would start, so the target
    jumps by (theta_si,next - theta_si)/2; 1 lands it on the next stance's start, without a jump."""
    jumps = {}
    for average in (0, 1):
        p = _with(params, stance_hold=1, swing_average=average, timing=PAPER, heading_filter=0.0)
        k = p.gait.k
        prev, landing = None, []
        for error, out in _drive(p, transition=transition):
            delta = out.delta_theta
            if average:
                expected = 2 * math.pi - 0.5 * (out.support_angle + _eq19(p, error, transition)) + k * delta
            else:
                expected = 2 * math.pi - out.support_angle + k * delta  # Sec. III-A, after (14)
            np.testing.assert_allclose(out.swing_angle, expected, atol=1e-12)
            if prev is not None:
                landed = out.stance & ~prev.stance
                landing.extend(np.abs(out.position - prev.position)[landed])
            prev = out
        jumps[average] = max(landing)
    if transition:
        return
    assert jumps[1] < 0.02  # (14) ends the swing and starts the stance at zero speed: one step moves it little
    assert jumps[0] > 3 * jumps[1] and jumps[0] > 0.05  # the printed theta_t with a held theta_s: a jump at touchdown


def test_without_the_stance_hold_both_swing_forms_are_the_same(params) -> None:
    a = list(_drive(_with(params, stance_hold=0, swing_average=0, heading_filter=0.0), seconds=2.0, transition=True))
    b = list(_drive(_with(params, stance_hold=0, swing_average=1, heading_filter=0.0), seconds=2.0, transition=True))
    for (_, x), (_, y) in zip(a, b):
        np.testing.assert_array_equal(x.position, y.position)
        np.testing.assert_array_equal(x.swing_angle, y.swing_angle)


@pytest.mark.parametrize(("use_range", "mode"), [(1, TRANSITION), (0, CLIMB)])
def test_use_range_0_takes_c1_from_the_pitch_rise_alone(params, use_range: int, mode: int) -> None:
    """A wall 0.1 m ahead starts the transition by (21) with the range; with use_range 0 it does not,
    and a pitch kick of 0.2 rad (above switching.pitch_rise) does."""
    p = dataclasses.replace(params, switching=dataclasses.replace(params.switching, use_range=use_range))
    switcher = ModeSwitcher(p, (0.0, math.pi / 2))
    assert switcher.update(0.0, 0.0, 0.1).mode == mode
    if use_range == 0:
        switcher.update(0.5, 0.2, 0.1)
        assert switcher.mode == TRANSITION


def test_a_file_without_the_switches_runs_the_shipped_method(tmp_path, params) -> None:
    """The copies of the parameter file that recorded runs keep beside their bags may lack the keys:
    such a file loads with each switch at 1, the shipped value."""
    doc = yaml.safe_load(default_params_file().read_text())
    node = doc["/**"]["ros__parameters"]
    del node["gait"]["stance_hold"], node["gait"]["swing_average"], node["switching"]["use_range"]
    old = tmp_path / "recorded.params.yaml"
    old.write_text(yaml.safe_dump(doc))
    loaded = load_params(old)
    assert (loaded.gait.stance_hold, loaded.gait.swing_average, loaded.switching.use_range) == (1, 1, 1)
    assert dataclasses.replace(loaded, source=params.source) == params
