"""The heart of the project, in one process: the paper's controller walks the simulated robot
across the floor, through the transition and up a vertical wall. Controllers see only the
sensors; these assertions read ground truth."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from huhr_core.mode import CLIMB, TRANSITION
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_eval.inprocess import run

WALL_X = 1.5
"""m of floor before the wall of the short-wall run."""
SHORT_WALL = (
    "name: short_wall\n"
    f"planes:\n  - {{pitch_deg: 0, mu: 0.6}}\n  - {{pitch_deg: 90, distance: {WALL_X}, mu: 0.6}}\n"
    "start: {yaw: -0.6}\ndesired_yaw: 0.0\nduration: 32.0\n"
)


@pytest.fixture(scope="module")
def trace(tmp_path_factory):
    f = Path(tmp_path_factory.mktemp("scenario")) / "short_wall.yaml"
    f.write_text(SHORT_WALL)
    return run(load_params(), load_scenario(str(f)))


def test_heading_converges_on_the_floor(trace) -> None:
    start = trace.t[int(np.argmax(trace.mode == TRANSITION))]
    floor = (trace.t > 6.0) & (trace.t < start - 0.5)  # converged, before the front legs meet the wall
    assert floor.sum() > 50
    assert abs(trace.heading[0] + 0.6) < 0.1
    assert np.max(np.abs(trace.heading[floor])) < 0.2  # the paper's +-0.2 rad


def test_walks_forward_to_the_wall(trace) -> None:
    start = int(np.argmax(trace.mode == TRANSITION))
    assert start > 0
    speed = (trace.position[start, 0] - trace.position[0, 0]) / trace.t[start]
    assert 0.05 < speed < 0.3  # m/s; the gait's nominal 2 l_x omega is 0.13 m/s
    d_switch = load_params().switching.distance_threshold
    assert trace.position[start, 0] > WALL_X - d_switch - 0.1  # c1 of (21): the range reached D


def test_transitions_and_climbs_the_wall(trace) -> None:
    trans = np.flatnonzero(trace.mode == TRANSITION)
    climb = np.flatnonzero((trace.mode == CLIMB) & (trace.wall_index == 1))
    assert trans.size and climb.size and climb[0] > trans[-1]
    length = trace.t[trans[-1]] - trace.t[trans[0]]
    assert 1.0 < length < 12.0  # seconds (paper: 6 s)
    on_wall = trace.t[climb] > trace.t[climb[0]] + 2.0
    error = np.abs(trace.pitch[climb][on_wall] - math.pi / 2)
    assert np.mean(error) < 0.1 and np.percentile(error, 95) < 0.25  # lying on the wall
    climbed = trace.position[-1, 2] - trace.position[climb[0], 2]
    assert climbed > 0.5  # metres up the wall
    assert np.all(trace.position[climb, 0] < WALL_X)  # never through the wall


def test_commands_stay_finite_and_within_limits(trace) -> None:
    p = load_params()
    assert np.all(np.isfinite(trace.effort)) and np.all(np.isfinite(trace.thrust))
    assert np.max(np.abs(trace.effort)) <= p.hip_motor.effort_limit
    assert np.max(np.abs(trace.thrust)) <= p.thrusters.limit


def test_without_a_range_sensor_the_pitch_change_starts_the_transition(tmp_path) -> None:
    """Sec. IV: no range sensor; the wall is noticed by the sudden pitch change."""
    f = tmp_path / "short_wall.yaml"
    f.write_text(
        "name: short_wall\n"
        "planes:\n  - {pitch_deg: 0, mu: 0.6}\n  - {pitch_deg: 90, distance: 1.5, mu: 0.6}\n"
        "start: {yaw: 0.0}\ndesired_yaw: 0.0\nduration: 26.0\n"
    )
    tr = run(load_params(), load_scenario(str(f)), use_range=False)
    trans = np.flatnonzero(tr.mode == TRANSITION)
    assert trans.size
    assert tr.position[trans[0], 0] > 1.5 - 0.5  # not a false alarm on the floor: the legs are at the wall
    climb = np.flatnonzero((tr.mode == CLIMB) & (tr.wall_index == 1))
    assert climb.size and tr.position[-1, 2] - tr.position[climb[0], 2] > 0.3


def test_kpis_of_the_short_wall_run(trace, tmp_path) -> None:
    from huhr_eval.kpis import compute

    f = tmp_path / "short_wall.yaml"
    f.write_text(SHORT_WALL + "expect: {yaw_error_final_rad: 0.2, transition_duration_s: 10.0, climb_height_m: 0.5}\n")
    k = compute(trace, load_params(), load_scenario(str(f)))
    assert k["success"], k["failures"]
    # the parameter file (gait.timing 1, hip PD 3 / 0.5, 5 N): 0.07-0.11 over seeds 0-5; with
    # gait.timing 0 alone 0.26-0.33; the paper's mapping and PD with 2 N: 0.55-0.68 (docs/decisions.md, "Against stance slip")
    assert k["max_stance_slip_ratio"] < 0.2
    assert k["fell_off"] is False
    assert k["max_abs_thrust_n"] <= load_params().thrusters.limit
