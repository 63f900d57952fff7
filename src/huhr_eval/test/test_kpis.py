"""KPIs from synthetic ground truth: each key reproduces a hand-made number."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from huhr_core.attitude import Attitude, quaternion_from_attitude
from huhr_core.mode import CLIMB, TRANSITION
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_eval.kpis import compute


def synthetic(n_floor=500, n_trans=200, n_wall=300, slip=0.0, fall=False):
    """Walk 10 s on the floor to the wall at yaw 0.1, transition 4 s, climb 6 s up the wall at 0.1 m/s."""
    n = n_floor + n_trans + n_wall
    t = np.arange(n) * 0.02
    pos = np.zeros((n, 3))
    pitch = np.zeros(n)
    pos[:n_floor, 0] = np.linspace(0.0, 3.0 - 0.184, n_floor)  # up to the wall of the paper scenario
    pitch[n_floor : n_floor + n_trans] = np.linspace(0, math.pi / 2, n_trans)
    pitch[n_floor + n_trans :] = math.pi / 2
    pos[n_floor:, 0] = pos[n_floor - 1, 0]
    pos[n_floor + n_trans :, 2] = 0.1 * (t[n_floor + n_trans :] - t[n_floor + n_trans])
    if fall:
        pos[-1] = [0.0, 0.0, 3.0]
    quat = np.array([quaternion_from_attitude(Attitude(0.0, p, 0.1 if p < 1.0 else 0.1)) for p in pitch])
    mode = np.full(n, CLIMB)
    mode[n_floor : n_floor + n_trans] = TRANSITION
    wall = np.zeros(n, dtype=int)
    wall[n_floor:] = 1
    stance = np.zeros((n, 6), dtype=bool)
    stance[:, [0, 3, 4]] = True
    return SimpleNamespace(
        t=t, position=pos, orientation=quat, mode=mode, wall_index=wall, desired_yaw=np.zeros(n),
        q=np.zeros((n, 6)), stance=stance, in_contact=stance.copy(), slip=np.full((n, 6), slip),
        normal_force=np.full((n, 6), 10.0), tangential_force=np.full((n, 6), 3.0),
        thrust=np.full((n, 8), 12.0), saturated=np.zeros((n, 8), dtype=bool),
    )


@pytest.fixture(scope="module")
def setup():
    return load_params(), load_scenario("paper")


def test_kpis_of_a_clean_run(setup) -> None:
    params, scenario = setup
    k = compute(synthetic(), params, scenario)
    assert k["yaw_error_final_rad"] == pytest.approx(0.1, abs=1e-6)
    assert k["yaw_converge_s"] == 0.0
    assert k["transition_start_s"] == pytest.approx(10.0)
    assert k["transition_duration_s"] == pytest.approx(4.0)
    assert k["climb_height_m"] == pytest.approx(0.1 * 299 * 0.02)
    assert k["max_stance_slip_ratio"] == 0.0
    assert k["min_normal_force_margin"] == pytest.approx(1 - 3.0 / (0.6 * 10.0))
    assert k["max_abs_thrust_n"] == 12.0 and k["saturated_fraction"] == 0.0
    assert k["fell_off"] is False
    assert "climb_height_m = 0.598 (bound 1.8)" in k["failures"]
    assert k["success"] is False


def test_slip_is_a_fraction_of_the_travel(setup) -> None:
    params, scenario = setup
    k = compute(synthetic(slip=0.01), params, scenario)
    # 0.01 m/s of slip while the body moves 0.28 m/s on the floor and 0.1 m/s on the wall
    assert 0.05 < k["max_stance_slip_ratio"] < 0.2


def test_falling_off_is_detected(setup) -> None:
    params, scenario = setup
    k = compute(synthetic(fall=True), params, scenario)
    assert k["fell_off"] is True and "fell off" in k["failures"]
