"""Shallow slopes and several planes in a row, in one process: the mode switcher must see a
10-degree change in pitch (c1 and c2 of (21) sized to it, huhr_core.switching) and the aperiodic
mapping (9)-(11) carry the robot over it. Controllers see only the sensors; these assertions read
ground truth."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from huhr_core.mode import CLIMB, TRANSITION
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_eval.inprocess import run
from huhr_eval.kpis import compute

SCENARIOS = Path(__file__).resolve().parents[1] / "src" / "huhr_bringup" / "scenarios"
SLOPE_RUN_S = 30.0
"""sim seconds of each slope run: the transition starts at about 14 s, then 12 s on the slope."""


def _scenario(name: str):
    return load_scenario(str(SCENARIOS / f"{name}.yaml"))


def _segments(mask: np.ndarray) -> list[tuple[int, int]]:
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return list(zip(edges[0::2], edges[1::2]))


@pytest.mark.parametrize("name", ["slope10", "slope20", "slope30"])
def test_walks_onto_a_shallow_slope(name: str) -> None:
    params, scenario = load_params(), _scenario(name)
    slope, foot = scenario.planes[1].pitch, scenario.planes[1].start
    tr = run(params, scenario, duration=SLOPE_RUN_S)
    trans = _segments(tr.mode == TRANSITION)
    assert len(trans) == 1  # one transition, never a false start on the floor
    a, b = trans[0]
    # c1 before the front legs touch the slope (their hips r tan(Delta/2) before its foot), and not far before
    hip_x, reach = params.legs.hip_x, params.leg_reach
    lead = foot - tr.position[a, 0] - (hip_x + reach * math.tan(0.5 * slope))
    assert 0.0 < lead < 0.25  # m; designed 0.096
    length = tr.t[b - 1] - tr.t[a]
    assert 1.5 < length < 6.0  # s: the body walks its length onto the slope (3.2-3.3 s here), not a pitch kick
    # c2 only once the body lies on the slope (the rear legs' fraction of the change)
    assert tr.pitch[b] >= params.switching.rear_legs_at * slope - 0.02
    climb = np.flatnonzero((tr.mode == CLIMB) & (tr.wall_index == 1))
    assert climb.size and climb[0] == b
    settled = climb[tr.t[climb] > tr.t[b] + 3.0]
    assert settled.size > 100
    error = tr.pitch[settled] - slope
    assert abs(np.mean(error)) < 0.03 and np.max(np.abs(error)) < 0.12  # rad: lying on the slope
    up = np.array([math.cos(slope), 0.0, math.sin(slope)])
    assert (tr.position[-1] - tr.position[b]) @ up > 0.8  # m up the slope in the last 10-13 s
    k = compute(tr, params, scenario)
    assert k["fell_off"] is False
    assert k["yaw_error_final_rad"] < 0.1
    assert k["max_stance_slip_ratio"] < 0.1  # 0.03-0.05 here


def test_three_rises_in_a_row() -> None:
    """Floor, then 10, 20 and 30 degrees: three transitions of 10 degrees each, in order."""
    params, scenario = load_params(), _scenario("rises")
    tr = run(params, scenario)
    trans = _segments(tr.mode == TRANSITION)
    assert len(trans) == 3
    for k, (a, b) in enumerate(trans):
        assert tr.wall_index[a] == k + 1 and tr.wall_index[b] == k + 1 and tr.mode[b] == CLIMB
        assert 1.5 < tr.t[b - 1] - tr.t[a] < 6.0  # s (3.2-3.3 s here)
        foot = scenario.planes[k + 1].start
        assert tr.position[a, 0] < foot  # c1 before the robot's centre reaches the next plane's foot
    k = compute(tr, params, scenario)
    assert k["success"], k["failures"]
    assert k["climb_height_m"] > 1.0 * 1.3  # m up the last plane, with margin
    last = scenario.planes[-1].pitch
    on_last = (tr.wall_index == 3) & (tr.mode == CLIMB) & (tr.t > tr.t[trans[-1][1]] + 3.0)
    assert abs(np.mean(tr.pitch[on_last]) - last) < 0.03
    assert k["max_stance_slip_ratio"] < 0.1
