"""Sec. IV figure by figure (huhr_eval.sec4): each KPI on synthetic arrays with a known answer, the
judging of the table, and one in-process run of paper_sec4 (c1 where the paper's is)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from huhr_core.geometry import N_LEGS
from huhr_core.mode import CLIMB, TRANSITION
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_eval import inprocess, kpis, sec4

DT = 0.02
WALL = math.pi / 2


def body(plane_pitch: float, heading: float = 0.0, roll: float = 0.0) -> np.ndarray:
    """base_link-in-ENU quaternion (x, y, z, w) of a body on a plane of pitch ``plane_pitch`` (planes
    along +x) with ``heading`` in it (huhr_core.attitude.plane_heading) and ``roll`` about its forward axis."""
    r = Rotation.from_rotvec([0.0, -plane_pitch, 0.0]) * Rotation.from_rotvec([0.0, 0.0, heading]) * Rotation.from_rotvec([roll, 0.0, 0.0])
    return r.as_quat()


def matrices(quats: list[np.ndarray]) -> np.ndarray:
    return Rotation.from_quat(np.array(quats)).as_matrix()


@pytest.fixture(scope="module")
def params():
    return load_params()


# --- the quantities ----------------------------------------------------------------------------------


def test_plane_angle_is_the_plane_pitch_whatever_the_heading() -> None:
    quats = [body(0.0, 0.7), body(0.4, -0.3), body(WALL, 0.3), body(WALL + 0.05, 0.0)]
    np.testing.assert_allclose(sec4.plane_angle(matrices(quats)), [0.0, 0.4, WALL, WALL + 0.05], atol=1e-12)
    # asin(x_b . up) would give pi/2 - 0.3 on the wall at heading 0.3 and fold back past pi/2


def test_roll_is_the_lean_about_the_forward_axis_between_planes() -> None:
    pitches = np.array([0.0, math.pi / 4, WALL, 1.0])
    quats = [body(p, 0.0, 0.15) for p in pitches[:3]] + [body(1.0, 0.2, -0.1)]
    rot = matrices(quats)
    roll = sec4.plane_roll(rot)
    np.testing.assert_allclose(roll[:3], 0.15, atol=1e-12)  # the nearer plane's normal would give 0.15 cos(pi/4) at 45 deg
    assert roll[3] == pytest.approx(-0.1, abs=1e-12)  # on a plane with a heading: the roll of (16)


def ramp(t: np.ndarray, t0: float, duration: float, top: float) -> np.ndarray:
    return top * np.clip((t - t0) / duration, 0.0, 1.0)


def test_a_pitch_ramp_of_6_s_gives_6_s_monotone_without_overshoot() -> None:
    t = np.arange(1500) * DT
    angle = ramp(t, 10.0, 6.0, WALL)
    c1 = int(round(10.0 / DT))
    rise, drop = sec4.pitch_rise(t, angle, c1, 0.0, WALL)
    assert rise == pytest.approx(6.0, abs=1e-9) and drop == 0.0
    # the pitch starts to rise 1 s before c1 (a late pitch-rise detector): the rise is still the ramp's
    assert sec4.pitch_rise(t, angle, c1 + 50, 0.0, WALL)[0] == pytest.approx(6.0, abs=1e-9)


def test_a_dip_in_the_rise_is_its_depth() -> None:
    t = np.arange(1500) * DT
    angle = np.minimum(ramp(t, 10.0, 2.0, 0.8), 0.8) + ramp(t, 13.0, 3.0, WALL - 0.8)  # a 1 s hold at 0.8 rad
    hold = (t > 12.0) & (t < 13.0)
    angle[hold] -= 0.12 * np.sin(np.pi * (t[hold] - 12.0))  # sinks 0.12 rad at 12.5 s and comes back
    rise, drop = sec4.pitch_rise(t, angle, 500, 0.0, WALL)
    assert drop == pytest.approx(0.12, abs=1e-9)
    assert rise > 6.0  # the hold lengthens the ramp: 6 s from 10 s, 0.8 rad at 12 s, 1.57 at 16 s


def test_crossing_time_interpolates_between_steps() -> None:
    t = np.array([0.0, 1.0, 2.0, 3.0])
    x = np.array([0.0, 0.0, 1.0, 1.0])
    assert sec4.crossing_time(t, x, 0.25, 0) == pytest.approx(1.25)
    assert math.isnan(sec4.crossing_time(t, x, 2.0, 0))


def test_thrust_split_and_pitch_moment_on_the_wall_and_ahead_of_it(params) -> None:
    from huhr_core.geometry import thrust_matrix

    c_t = thrust_matrix(params)
    rot = matrices([body(WALL), body(WALL), body(0.0)])
    thrust = np.array([[10, 10, 10, 10, 0, 0, 0, 0], [8, 8, 12, 12, 0, 0, 0, 0], [10, 10, 10, 10, 0, 0, 10, 10]], dtype=float)
    press_v, press_l, moment = sec4.press_and_moment(rot, thrust, c_t, np.array([WALL, WALL, WALL]))
    # on the wall T1-T4 push along -Y_p, into the wall; the rear pair pushing harder lifts the nose
    np.testing.assert_allclose(press_v[:2], [40.0, 40.0], atol=1e-9)
    np.testing.assert_allclose(press_l[:2], 0.0, atol=1e-9)
    assert moment[0] == pytest.approx(0.0, abs=1e-9)
    assert moment[1] == pytest.approx(params.thrusters.l2 / 2 * (12 + 12 - 8 - 8))
    # level on the floor in front of the wall: T1-T4 press on the floor, not on the wall; T7, T8 push forward, into it
    assert press_v[2] == pytest.approx(0.0, abs=1e-9)
    assert press_l[2] == pytest.approx(2 * 10 * math.sqrt(0.5))


def q_desired_of(t: np.ndarray, delta: np.ndarray, theta_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(stance, unwrapped q_d) of a tripod at 0.5 Hz by (14), with the timing uniform in phase and
    Delta theta_i = ``delta[:, i]``."""
    phase = 2 * np.pi * 0.5 * t[:, None] + np.where(np.isin(np.arange(N_LEGS), (1, 2, 5)), np.pi, 0.0)[None, :]
    local = np.mod(phase, 2 * np.pi)
    stance = local >= np.pi  # v <= 0
    s = (local - np.pi) / np.pi  # 0..1 through the stance
    q_stance = np.pi - delta - theta_s / 2 + theta_s * s
    q_swing = np.pi - delta + theta_s / 2 + (2 * np.pi - theta_s) * (local / np.pi)
    cycles = np.floor(phase / (2 * np.pi))
    return stance, np.where(stance, q_stance, q_swing - 2 * np.pi) + 2 * np.pi * cycles


def test_stance_windows_shift_by_minus_delta_theta() -> None:
    t = np.arange(int(30 / DT)) * DT
    delta = np.zeros((len(t), N_LEGS))
    in_transition = (t >= 10.0) & (t < 16.0)
    delta[in_transition, 0:2] = 0.5  # legs 1, 2 on wall 2: Delta theta = theta_bar(2) - theta > 0 (9)
    delta[in_transition, 4:6] = -0.3  # legs 5, 6 on wall 1: Delta theta = 0 - theta < 0
    stance, q = q_desired_of(t, delta, 0.78)
    windows = sec4.stance_windows(stance, q)
    floor = [w for w in windows if w.end * DT <= 10.0]
    assert floor and all(abs(w.mean) < 1e-2 and w.touchdown == pytest.approx(-0.39, abs=0.02) for w in floor)
    s = SimpleNamespace(windows=tuple(windows), floor_shift=np.array([np.median([w.mean for w in floor if w.leg == i]) for i in range(6)]),
                        c1=int(10.0 / DT), settle=int(16.0 / DT), wall_from=int(16.0 / DT))
    k = sec4.stance_shifts(s)
    assert k["sec4_stance_shift_front_rad"] == pytest.approx(-0.5, abs=0.01)
    assert k["sec4_stance_shift_rear_rad"] == pytest.approx(0.3, abs=0.01)
    assert k["sec4_stance_shift_wall_rad"] < 0.01
    assert k["sec4_stance_shift_rad"][2] == pytest.approx(0.0, abs=0.01)  # the middle legs stay


# --- a whole synthetic run through kpis.compute ------------------------------------------------------------


def synthetic_run(v_floor=0.2816, v_climb=0.1, v_lateral=0.01, t_floor=10.0, t_trans=4.0, t_wall=6.0, roll_peak=0.15):
    """Floor at v_floor along x at heading 0.1, up to 0.184 m short of the wall of `paper`; then a
    pitch ramp of t_trans to the wall (heading 0, a roll bump of roll_peak); then the wall from the
    settle on: v_climb up, v_lateral along y, heading -0.05. T1-T4 = 10 N on the floor; in the
    transition T7, T8 = 6 +- 5 N; on the wall T1, T2 = 8 and T3, T4 = 12, each +- 0.5 N."""
    n = int(round((t_floor + t_trans + t_wall) / DT))
    t = np.arange(n) * DT
    angle = ramp(t, t_floor, t_trans, WALL)
    settle = int(np.flatnonzero(angle >= WALL - sec4.SETTLE_RAD)[0])
    heading = np.where(t < t_floor, 0.1, np.where(t < t_floor + t_trans, 0.0, -0.05))
    roll = np.where((t >= t_floor) & (t < t_floor + t_trans), roll_peak * np.sin(np.pi * (t - t_floor) / t_trans), 0.0)
    quats = [body(a, h, r) for a, h, r in zip(angle, heading, roll)]
    pos = np.zeros((n, 3))
    pos[:, 0] = v_floor * np.minimum(t, t_floor)
    after = np.maximum(t - t[settle], 0.0)
    pos[:, 2] = v_climb * after
    pos[:, 1] = v_lateral * after
    mode = np.where((t >= t_floor) & (np.arange(n) < settle), TRANSITION, CLIMB)
    wall = (t >= t_floor).astype(int)
    thrust = np.zeros((n, 8))
    thrust[:, :4] = 10.0
    wobble = np.sin(np.arange(n))
    thrust[settle:, :2], thrust[settle:, 2:4] = 8.0, 12.0
    thrust[settle:, :4] += 0.5 * wobble[settle:, None]
    in_transition = mode == TRANSITION
    thrust[in_transition, 6:] = 6.0 + 5.0 * wobble[in_transition, None]  # T7, T8 push forward, toward the wall
    stance = np.zeros((n, 6), dtype=bool)
    stance[:, [0, 3, 4]] = True
    run = SimpleNamespace(t=t, position=pos, orientation=np.array(quats), mode=mode, wall_index=wall, desired_yaw=np.zeros(n),
                          q=np.zeros((n, 6)), stance=stance, in_contact=stance.copy(), slip=np.zeros((n, 6)),
                          normal_force=np.full((n, 6), 10.0), tangential_force=np.full((n, 6), 3.0), thrust=thrust,
                          saturated=np.zeros((n, 8), dtype=bool))
    return run, settle


def test_the_sec4_keys_of_a_synthetic_run(params) -> None:
    scenario = load_scenario("paper")
    run, settle = synthetic_run()
    k = kpis.compute(run, params, scenario)
    t_settle = float(run.t[settle])
    assert k["sec4_settle_s"] == pytest.approx(10.0 + 4.0 * (1 - sec4.SETTLE_RAD / WALL), abs=DT)
    assert k["sec4_heading_max_error_rad"] == pytest.approx(0.1, abs=1e-9)
    assert k["sec4_heading_max_error_floor_rad"] == pytest.approx(0.1, abs=1e-9)
    assert k["sec4_heading_max_error_transition_rad"] == pytest.approx(0.0, abs=1e-9)
    assert k["sec4_heading_max_error_wall_rad"] == pytest.approx(0.05, abs=1e-9)
    assert k["sec4_approach_speed_mps"] == pytest.approx(0.2816, rel=1e-9)
    assert k["sec4_climb_speed_mps"] == pytest.approx(0.1, rel=1e-9)
    assert k["sec4_speed_ratio"] == pytest.approx(0.1 / 0.2816, rel=1e-9)
    assert k["sec4_pitch_rise_s"] == pytest.approx(4.0, abs=1e-6)
    assert k["sec4_pitch_max_drop_rad"] == pytest.approx(0.0, abs=1e-12)
    assert k["sec4_pitch_overshoot_rad"] == pytest.approx(0.0, abs=1e-12)
    assert k["sec4_roll_peak_transition_rad"] == pytest.approx(0.15, abs=1e-3)  # the bump peaks at 12 s, before the settle
    assert k["sec4_roll_peak_floor_rad"] == pytest.approx(0.0, abs=1e-12)
    # a constant lateral velocity on the wall gives its drift, per metre climbed v_lateral / v_climb
    assert k["sec4_wall_drift_m"] == pytest.approx(0.01 * (run.t[-1] - t_settle), rel=1e-9)
    assert k["sec4_wall_drift_per_m"] == pytest.approx(0.1, rel=1e-9)
    assert k["sec4_wall_vertical_press_share"] == pytest.approx(1.0, abs=1e-9)
    assert k["sec4_wall_pitch_moment_nm"] == pytest.approx(params.thrusters.l2 / 2 * 8.0)
    assert k["sec4_wall_pitch_moment_positive_share"] == 1.0
    assert 0.1 < k["sec4_transition_lateral_press_share"] < 1.0
    # spread: T7, T8 at 5 / sqrt 2 in the transition, T1-T4 at 0.5 / sqrt 2 on the wall: (2 x 5) / (4 x 0.5)
    assert k["sec4_thrust_fluctuation_ratio"] == pytest.approx(5.0, rel=0.05)
    assert all(math.isnan(x) for x in k["sec4_stance_shift_rad"])  # no q_desired in this record: no windows


def test_the_existing_kpis_are_the_same_with_sec4(params) -> None:
    scenario = load_scenario("paper")
    run, _ = synthetic_run()
    k = kpis.compute(run, params, scenario)
    first_sec4 = list(k).index("sec4_heading_max_error_rad")
    assert list(k)[first_sec4 - 1] == "success" and all(key.startswith("sec4_") for key in list(k)[first_sec4:])
    assert k["transition_start_s"] == pytest.approx(10.0) and k["yaw_error_final_rad"] == pytest.approx(0.1, abs=1e-9)


# --- the table ---------------------------------------------------------------------------------------------


def test_rows_judge_against_the_paper(params) -> None:
    pitches = (0.0, WALL)
    end = sec4.paper_end()
    good = {"climb_height_m": 1.8, "sec4_climb_speed_mps": 0.06, "sec4_approach_speed_mps": sec4.gait_speed(params),
            "sec4_speed_ratio": 1.0, "sec4_wall_drift_per_m": 0.1, "sec4_heading_max_error_rad": 0.2, "transition_start_s": 34.0,
            "transition_duration_s": 6.0, "sec4_pitch_rise_s": 6.0, "sec4_pitch_max_drop_rad": 0.0, "sec4_pitch_overshoot_rad": 0.0,
            "sec4_roll_peak_transition_rad": 0.1, "sec4_stance_shift_front_rad": -0.5, "sec4_stance_shift_rear_rad": 0.5,
            "sec4_stance_shift_wall_rad": 0.0, "sec4_wall_vertical_press_share": 1.0, "sec4_wall_pitch_moment_positive_share": 1.0,
            "sec4_transition_lateral_press_share": 0.3, "sec4_thrust_fluctuation_ratio": 3.0}
    rows = sec4.rows(good, params, pitches, end)
    assert len(rows) == len(good) and all(r.verdict == "pass" for r in rows), [r for r in rows if r.verdict != "pass"]
    assert sec4.failures(good, params, pitches, end) == []
    bad = dict(good, transition_start_s=20.36, sec4_stance_shift_rear_rad=-0.2, sec4_speed_ratio=1.42)
    failing = sec4.failures(bad, params, pitches, end)
    assert len(failing) == 3 and any("transition_start_s" in f for f in failing)
    assert all(r.verdict == "n/a" for r in sec4.rows({}, params, pitches, end))
    floor_only = sec4.rows(good, params, (0.0,), end)  # a scenario of one plane: only the floor's rows are judged
    assert sorted(r.verdict for r in floor_only) == ["n/a"] * (len(good) - 2) + ["pass"] * 2


def test_the_paper_climbing_speed_is_1_8_m_from_40_s_to_the_end() -> None:
    speed, low, high = sec4.paper_climb_speed(70.0)
    assert speed == pytest.approx(0.06) and low == pytest.approx(1.8 / 40) and high == pytest.approx(1.8 / 20)


# --- the scenario ----------------------------------------------------------------------------------------


def test_paper_sec4_starts_the_transition_at_34_s(params, tmp_path) -> None:
    """One in-process run of paper_sec4, 45 of its 70 s (about 5 s on one core): c1 within 1 s of the
    paper's 34 s (seeds 0-7 give 33.9-34.1 s), every Sec. IV key finite, the signs the paper's
    Figs. 15 and 16 show, the report's row of c1 and the three figures."""
    from PIL import Image

    from huhr_eval.report import sec4_table

    scenario = load_scenario("paper_sec4")
    trace = inprocess.run(params, scenario, duration=45.0, seed=0)
    k = kpis.compute(trace, params, scenario)
    assert abs(k["transition_start_s"] - sec4.PAPER_C1_S) <= 1.0, k["transition_start_s"]
    assert f"| Fig. 14 | transition starts, c1 (transition_start_s) | 34 s (text of Fig. 14); pass: within one gait period, " \
           f"2 s | {k['transition_start_s']:.3f} s | pass |" in sec4_table(k, params, scenario)
    for path in kpis.sec4_figures(trace, params, scenario, k, tmp_path):
        with Image.open(path) as image:
            assert image.size[0] >= 600 and image.size[1] >= 300 and path.stat().st_size > 20_000, path.name
    values = [v for key, v in k.items() if key.startswith("sec4_") and key != "sec4_failures"]
    flat = [x for v in values for x in (v if isinstance(v, list) else [v])]
    assert all(math.isfinite(x) for x in flat), {key: v for key, v in k.items() if key.startswith("sec4_")}
    assert k["sec4_stance_shift_front_rad"] < -sec4.SHIFT_MIN_RAD and k["sec4_stance_shift_rear_rad"] > sec4.SHIFT_MIN_RAD
    assert k["sec4_wall_vertical_press_share"] > 0.9 and k["sec4_wall_pitch_moment_nm"] > 0.0
    assert k["sec4_pitch_rise_s"] < sec4.PAPER_TRANSITION_S


def test_a_scenario_may_bound_a_sec4_key(params) -> None:
    from dataclasses import replace

    run, _ = synthetic_run(roll_peak=0.15)
    tight = replace(load_scenario("paper"), expect=(("sec4_roll_peak_transition_rad", 0.1), ("sec4_stance_shift_rear_rad", 0.1)))
    k = kpis.compute(run, params, tight)
    # a roll of 0.15 rad is over a bound of 0.1 (bounded from above); no stance windows: no shift to bound
    assert k["failures"] == ["sec4_roll_peak_transition_rad = 0.15 (bound 0.1)", "sec4_stance_shift_rear_rad = nan (bound 0.1)"]
    loose = replace(tight, expect=(("sec4_roll_peak_transition_rad", 0.2),))
    assert kpis.compute(run, params, loose)["failures"] == []
