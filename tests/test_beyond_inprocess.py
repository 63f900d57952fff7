"""Beyond the paper, in one process, at the worst of seeds 0-7: over the top of a wall (a convex
edge), up a ramp and down again, onto a wall turned 30 degrees to the approach, and swimming from
the floor onto a wall (docs/terrain.md, docs/swim.md). Each scenario's ``expect`` bounds hold on
every seed; the bounds lie beyond the measured worst with margin. Controllers see only the
sensors; the KPIs read ground truth."""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import pytest

from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_eval.seeds import run_one

SCENARIOS = ("wall_top", "up_and_down", "turned_wall", "swim_to_wall")
SEEDS = range(8)


@pytest.fixture(scope="module")
def runs() -> dict[str, list[dict[str, Any]]]:
    """Every (scenario, seed) on the nominal plant, two at a time (about 35 s on 2 cores)."""
    with ProcessPoolExecutor(max_workers=2) as pool:
        futures = {(name, seed): pool.submit(run_one, name, seed, "nominal") for name in SCENARIOS for seed in SEEDS}
        rows = {key: f.result() for key, f in futures.items()}
    return {name: [rows[(name, seed)] for seed in SEEDS] for name in SCENARIOS}


def worst(rows: list[dict[str, Any]], key: str, largest: bool = True) -> float:
    values = [float(r[key]) for r in rows]
    assert all(math.isfinite(v) for v in values), (key, values)
    return max(values) if largest else min(values)


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_seed_meets_the_scenarios_bounds_and_ends_on_the_last_plane(runs, name: str) -> None:
    rows = runs[name]
    scenario = load_scenario(name)
    failures = {r["seed"]: r["failures"] for r in rows if not r["success"]}
    assert not failures, failures
    # by ground truth: on the last plane's surface at the end, never fallen off
    assert all(r["final_plane"] == len(scenario.planes) - 1 and not r["fell_off"] for r in rows)
    assert scenario.expect  # the bounds judged above


def test_over_the_top_of_a_wall(runs) -> None:
    rows = runs["wall_top"]
    # both edges crossed: the wall (concave) and its top (convex), each in a few seconds
    assert all(len(r["transitions"]) == 2 for r in rows)
    assert worst(rows, "concave_crossing_s") < 4.5 and worst(rows, "convex_crossing_s") < 4.5  # s; measured 3.3 / 2.8
    assert worst(rows, "climb_height_m", largest=False) > 1.5  # m walked on the top; measured 1.96
    assert worst(rows, "max_abs_thrust_n") < 35.0  # N of 40; measured 27.7


def test_up_a_ramp_and_down_again(runs) -> None:
    rows = runs["up_and_down"]
    assert all(len(r["transitions"]) == 4 for r in rows)  # up, over the top, down, back onto the floor
    assert worst(rows, "convex_crossing_s") < 3.0  # s; measured 1.6
    assert worst(rows, "max_stance_slip_ratio") < 0.1  # measured 0.076


def test_a_turned_wall_is_met_square(runs) -> None:
    """The heading is measured square to the turned wall (huhr_core.attitude), so psi_d = 0 turns the
    robot 30 degrees on the floor before it meets the wall."""
    rows = runs["turned_wall"]
    assert worst(rows, "yaw_error_final_rad") < 0.03  # rad off square at the wall; measured 0.010
    assert worst(rows, "concave_crossing_s") < 4.5  # s; measured 3.3
    assert worst(rows, "climb_height_m", largest=False) > 2.0  # m up the wall; measured 2.61


def test_swimming_from_the_floor_onto_a_wall(runs) -> None:
    rows = runs["swim_to_wall"]
    params = load_params()
    assert worst(rows, "swim_lift_off_s") < 0.5  # s from the take-off to no leg in contact; measured 0.06
    assert worst(rows, "landing_height_error_m") < 0.02  # m from swim.cruise_height; measured 0.007
    # the first leg touches with base_link a little beyond its ride height (the body is 20 deg short of the wall)
    assert all(0.0 < r["landing_distance_error_m"] < 0.1 for r in rows)
    assert worst(rows, "landing_all_legs_s") < 1.5  # s to all six legs on the wall; measured 0.9
    assert worst(rows, "swim_to_pressed_s") < 16.0  # s; measured 12.5
    assert worst(rows, "climb_height_m", largest=False) > 2.0  # m climbed after the landing; measured 2.98
    assert params.swim.cruise_height == pytest.approx(0.5)  # the scenario's 0.5 m up the wall
