"""The node logic: GaitPlanner (CPG node), ModeSwitcher (mode-switcher node), ThrustPlanner."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from huhr_core import frames
from huhr_core.allocation import ThrustPlanner
from huhr_core.attitude import Attitude, body_attitude, quaternion_from_attitude
from huhr_core.gait import PAPER, UNIFORM
from huhr_core.geometry import thrust_matrix
from huhr_core.mode import CLIMB, TRANSITION, ModeSwitcher
from huhr_core.planner import GaitPlanner

WALL = (0.0, math.pi / 2)


def test_planner_is_a_function_of_the_stamps(params) -> None:
    a, b = GaitPlanner(params), GaitPlanner(params)
    for k in range(200):
        t = 0.02 * k
        oa = a.update(t, 0.0, -1.0, 0.0, False, np.zeros(6), 0.0)
        ob = b.update(t, 0.0, -1.0, 0.0, False, np.zeros(6), 0.0)
    np.testing.assert_array_equal(oa.position, ob.position)
    # a repeated stamp does not advance the oscillators
    again = a.update(t, 0.0, -1.0, 0.0, False, np.zeros(6), 0.0)
    np.testing.assert_array_equal(again.u, oa.u)


def test_planner_targets_are_continuous_and_unwrapped(params) -> None:
    planner = GaitPlanner(params)
    first = prev = planner.update(0.0, 0.0, 0.0, 0.0, False, np.zeros(6), 0.0).position
    for k in range(1, 501):
        q = planner.update(0.02 * k, 0.0, 0.0, 0.0, False, np.zeros(6), 0.0).position
        assert np.all(q - prev > -1e-9) and np.all(q - prev < 0.3)
        prev = q
    # 10 s at omega Hz: 10 omega turns of each hip
    np.testing.assert_allclose(prev - first, 10.0 * params.cpg.omega * 2 * np.pi, atol=1e-3)


@pytest.mark.parametrize("timing", [PAPER, UNIFORM])
def test_support_angle_is_held_over_a_stance_and_the_swing_lands_on_the_next(params, timing: int) -> None:
    """A heading change mid-stance leaves the stance legs' targets alone; the swing legs take
    it, and the targets stay continuous at every touchdown (planner module note)."""
    params = dataclasses.replace(params, gait=dataclasses.replace(params.gait, timing=timing))
    steady, steered = GaitPlanner(params), GaitPlanner(params)
    dt = 0.02
    stance0 = steady.update(0.0, 0.0, 0.0, 0.0, False, np.zeros(6), 0.0).stance
    prev = steered.update(0.0, 0.0, 0.0, 0.0, False, np.zeros(6), 0.0)
    first_stance, checked, touchdowns = True, 0, []
    for k in range(1, int(round(2.0 / params.cpg.omega / dt))):
        heading = 0.3 if k * dt > 0.1 else 0.0  # a yaw error appears just after the start
        a = steady.update(k * dt, 0.0, 0.0, 0.0, False, np.zeros(6), 0.0)
        b = steered.update(k * dt, 0.0, heading, 0.0, False, np.zeros(6), 0.0)
        first_stance = first_stance and np.array_equal(a.stance, stance0)
        if first_stance:
            checked += 1
            np.testing.assert_array_equal(b.position[a.stance], a.position[a.stance])  # held theta_s
            if k * dt > 0.5:
                assert np.all(np.abs(b.position[~a.stance] - a.position[~a.stance]) > 1e-6)  # swing steers
        landed = b.stance & ~prev.stance
        touchdowns.extend(np.abs(b.position - prev.position)[landed])
        prev = b
    assert checked > 10 and len(touchdowns) >= 6
    # No jump where the theta_s changes hands (the paper's mid-stance update of theta_s would move a
    # standing leg by up to (1.3 - 0.78) / 2 rad): in (14) the swing ends and the stance starts at zero
    # speed; on the uniform law both run at the landing stance's rate theta_s phi_dot / pi, so the
    # touchdown step moves the target by at most one step of the fastest stance.
    one_step = params.gait.theta_s_max * 2.0 * params.cpg.omega * dt
    assert max(touchdowns) < (0.02 if timing == PAPER else 1.05 * one_step)


def test_heading_filter_smooths_the_yaw_error_of_eq19(params) -> None:
    planner = GaitPlanner(params)
    rng = np.random.default_rng(0)
    errors = []
    for k in range(500):
        planner.update(0.02 * k, 0.0, float(rng.normal(0.0, np.radians(1.0))), 0.0, False, np.zeros(6), 0.0)
        errors.append(planner.heading_error)
    tau, dt = params.gait.heading_filter, 0.02
    expected = np.radians(1.0) * np.sqrt(dt / (2 * tau))  # RMS of a first-order low-pass of white noise
    assert np.std(errors[100:]) < 1.5 * expected < np.radians(1.0) / 3


def test_planner_steers_by_eq19_and_shifts_by_eq14(params) -> None:
    planner = GaitPlanner(params)
    out = planner.update(0.0, 0.0, 0.5, 0.0, False, np.zeros(6), 0.0)
    assert np.all(out.support_angle[[0, 2, 4]] > out.support_angle[[1, 3, 5]])
    walls = np.array([np.pi / 2, np.pi / 2, 0, 0, 0, 0])
    trans = GaitPlanner(params).update(0.0, 0.3, 0.0, 0.0, True, walls, 0.0)
    np.testing.assert_allclose(trans.delta_theta, walls - 0.3)
    assert trans.support_angle[:2].min() > trans.support_angle[2:].max()  # (11) on the wall


def _drive(switcher: ModeSwitcher, pitches, distances):
    return [switcher.update(0.02 * k, p, d) for k, (p, d) in enumerate(zip(pitches, distances))]


def test_switcher_floor_to_wall(params) -> None:
    s = params.switching
    sw = ModeSwitcher(params, WALL)
    n = 300
    d = np.concatenate([np.linspace(1.0, 0.3, n // 2), np.full(n // 2, 0.3)])
    pitch = np.concatenate([np.zeros(n // 2), np.linspace(0, np.pi / 2, n // 2)])
    outs = _drive(sw, pitch, d)
    modes = np.array([o.mode for o in outs])
    first = int(np.argmax(modes == TRANSITION))
    assert d[first] <= s.distance_threshold and d[first - 1] > s.distance_threshold  # c1 at D
    o = outs[first]
    assert o.wall_index == 1 and o.c1
    np.testing.assert_allclose(o.leg_wall_pitch, [np.pi / 2, np.pi / 2, 0, 0, 0, 0])  # front legs first
    half = next(x for x in outs[first:] if x.leg_wall_pitch[2] > 0)
    assert half.leg_wall_pitch[4] == 0.0  # middle before rear
    end = outs[-1]
    assert end.mode == CLIMB and end.wall_index == 1
    np.testing.assert_allclose(end.leg_wall_pitch, np.pi / 2)
    assert abs(pitch[[o.mode for o in outs].index(CLIMB, first)] - np.pi / 2) <= s.pitch_threshold + 1e-9


def test_switcher_several_planes(params) -> None:
    sw = ModeSwitcher(params, (0.0, np.pi / 4, np.pi / 2))
    seen = set()
    for k in range(600):
        stage = k // 200
        pitch = [0.0, np.pi / 4, np.pi / 2][stage]
        d = 0.1 if (k % 200) > 100 else 3.0
        seen.add((sw.update(0.02 * k, pitch, d).wall_index, sw.mode))
    assert (1, TRANSITION) in seen and (1, CLIMB) in seen and (2, CLIMB) in seen
    assert sw.k == 2


def test_switcher_falls_back_to_pitch_change_without_range(params) -> None:
    sw = ModeSwitcher(params, WALL)
    outs = _drive(sw, np.concatenate([np.zeros(100), np.linspace(0, 0.6, 60)]), [None] * 160)
    modes = [o.mode for o in outs]
    assert modes[99] == CLIMB
    assert TRANSITION in modes[100:]


def test_switcher_ignores_a_bad_range(params) -> None:
    sw = ModeSwitcher(params, WALL)
    for k, d in enumerate([float("nan"), -1.0, float("inf")]):
        assert sw.update(0.02 * k, 0.0, d).mode == CLIMB


@pytest.mark.parametrize(("pitch", "walls"), [(0.0, np.zeros(6)), (np.pi / 2, np.full(6, np.pi / 2))])
def test_thrust_planner_presses_onto_the_plane(params, pitch: float, walls) -> None:
    planner = ThrustPlanner(params)
    q = quaternion_from_attitude(Attitude(0.0, pitch, 0.3))
    att = body_attitude(q, float(walls[0]))
    stance = np.array([1, 0, 0, 1, 1, 0], dtype=bool)
    res = planner.update(np.full(6, 2.0), np.full(6, np.pi), stance, att, walls, transition=False)
    from scipy.spatial.transform import Rotation

    force_world = Rotation.from_quat(q).apply(frames.vector_to_ros((thrust_matrix(params) @ res.thrust)[:3]))
    normal = np.array([-np.sin(walls[0]), 0.0, np.cos(walls[0])])
    assert force_world @ normal < -3 * params.allocation.min_normal_force  # into the plane
    assert np.all(np.abs(res.thrust) <= params.thrusters.limit)


def test_thrust_planner_adds_rear_thrust_in_transition(params) -> None:
    planner = ThrustPlanner(params)
    att = body_attitude(quaternion_from_attitude(Attitude(0.0, 0.4, 0.0)), 0.0)
    walls = np.array([np.pi / 2, np.pi / 2, 0, 0, 0, 0])
    stance = np.zeros(6, dtype=bool)
    climb = planner.update(np.zeros(6), np.full(6, np.pi), stance, att, walls, transition=False)
    trans = planner.update(np.zeros(6), np.full(6, np.pi), stance, att, walls, transition=True)
    np.testing.assert_allclose(trans.requested - climb.requested, thrust_matrix(params) @ planner.rear_preset, atol=1e-9)


def test_a_desired_yaw_step_slews_at_the_rate_limit(params) -> None:
    planner = GaitPlanner(params)
    planner.update(0.0, 0.0, 0.0, 0.0, False, np.zeros(6), 0.0)
    rate, dt = params.gait.desired_yaw_rate, 0.02
    used = []
    for k in range(1, 200):
        planner.update(k * dt, 0.0, 0.0, 1.0, False, np.zeros(6), 0.0)  # the operator asks for 1 rad at once
        used.append(planner.desired_heading)
    steps = np.diff([0.0, *used])
    assert np.max(steps) <= rate * dt + 1e-12
    assert used[-1] == 1.0 and abs(used[int(0.5 / rate / dt)] - 0.5) < rate * dt + 1e-9


def test_a_timing_change_at_runtime_takes_each_leg_at_its_next_switch(params) -> None:
    """gait.timing set mid-run (a ROS parameter set): no leg's target jumps. Applied to every leg
    at once, the swing legs' targets would jump (the laws agree only at the half-cycle ends)."""
    paper = dataclasses.replace(params, gait=dataclasses.replace(params.gait, timing=PAPER))
    uniform = dataclasses.replace(params, gait=dataclasses.replace(params.gait, timing=UNIFORM))
    dt = params.control.period
    switch_k = round(1.2 / dt)  # one tripod mid-swing
    guarded, naive = GaitPlanner(paper), GaitPlanner(paper)
    steady = []
    prev_g = prev_n = None
    jumps_g, jumps_n = [], []
    for k in range(int(round(3.0 / params.cpg.omega / dt))):
        if k == switch_k:
            guarded.params = uniform
            naive.params = uniform
            naive.leg_timing = np.full(6, UNIFORM)  # what switching every leg at once would do
        a = guarded.update(k * dt, 0.0, 0.0, 0.0, False, np.zeros(6), 0.0).position
        b = naive.update(k * dt, 0.0, 0.0, 0.0, False, np.zeros(6), 0.0).position
        if prev_g is not None:
            (jumps_g if k >= switch_k else steady).append(float(np.max(np.abs(a - prev_g))))
            if k >= switch_k:
                jumps_n.append(float(np.max(np.abs(b - prev_n))))
        prev_g, prev_n = a, b
    largest_step = max(steady)  # (14)'s own fastest swing step, 0.27 rad
    assert max(jumps_g) <= largest_step + 1e-9  # never more than a step of the gait itself
    assert np.all(guarded.leg_timing == UNIFORM)  # every leg has switched within a cycle
    assert jumps_n[0] > 1.5 * largest_step  # the unguarded switch jumps (0.55 rad): the test can fail


@pytest.mark.parametrize("pitch", [0.0, 0.7, math.pi / 2])
def test_heading_rate_is_the_derivative_of_the_plane_heading(pitch: float) -> None:
    from huhr_core.attitude import heading_rate, plane_heading, rotation_matrix

    rng = np.random.default_rng(1)
    for _ in range(50):
        q = quaternion_from_attitude(Attitude(roll=rng.uniform(-0.3, 0.3), pitch=pitch + rng.uniform(-0.3, 0.3),
                                              yaw=rng.uniform(-3.0, 3.0)))
        omega, h = rng.normal(0.0, 0.5, 3), 1e-6
        m = rotation_matrix(q)
        turned = Rotation.from_matrix(m) * Rotation.from_rotvec(omega * h)  # omega in the body frame
        fd = math.remainder(plane_heading(turned.as_quat(), pitch) - plane_heading(q, pitch), 2 * math.pi) / h
        assert heading_rate(m, omega, pitch) == pytest.approx(fd, abs=1e-5)


def test_gyro_heading_filter_has_no_lag_and_the_same_noise(params) -> None:
    """A steady turn at 0.2 rad/s: the low-pass of (19)'s error lags by rate x tau; the complementary
    filter (gait.heading_gyro) does not, and rejects the 1 deg RMS noise as well."""
    rate, tau, dt = 0.2, params.gait.heading_filter, 0.02
    rng = np.random.default_rng(0)
    noise = rng.normal(0.0, np.radians(1.0), 600)
    gyro, plain = GaitPlanner(params), GaitPlanner(dataclasses.replace(params, gait=dataclasses.replace(params.gait, heading_gyro=0)))
    lag = {"gyro": [], "plain": [], "none": []}
    nogyro = GaitPlanner(params)
    for k in range(600):
        true = -1.0 + rate * dt * k
        heading = true + noise[k]
        args = (dt * k, 0.0, heading, 0.0, False, np.zeros(6), 0.0)
        gyro.update(*args, rate + rng.normal(0.0, 0.002))
        plain.update(*args, rate)  # heading_gyro = 0: the rate is not used
        nogyro.update(*args)  # no gyro at all
        for name, p in (("gyro", gyro), ("plain", plain), ("none", nogyro)):
            lag[name].append(true - p.heading_error)
    assert lag["plain"] == lag["none"]  # heading_gyro = 0 and a missing gyro: the same low-pass, bit for bit
    plain_lag, gyro_lag = np.mean(lag["plain"][200:]), np.mean(lag["gyro"][200:])
    assert plain_lag == pytest.approx(rate * tau, rel=0.1)  # 0.1 rad behind
    assert abs(gyro_lag) < 0.05 * plain_lag, gyro_lag
    assert np.std(lag["gyro"][200:]) < 1.5 * np.std(lag["plain"][200:])  # no more noise


@pytest.mark.parametrize("degrees", [10.0, 20.0, 30.0])
def test_switcher_sees_a_shallow_slope(params, degrees: float) -> None:
    """A body walking along the floor toward a slope: the range along body +x meets the slope
    h cot(Delta) beyond its foot, yet c1 fires at the crease distance of c1_crease_threshold, and
    c2 comes only once the body has pitched past the rear legs' fraction of the change."""
    from huhr_core.switching import c1_crease_threshold

    s, h = params.switching, params.ride_height
    change = math.radians(degrees)
    sw = ModeSwitcher(params, (0.0, change))
    crease = np.linspace(1.5, -0.3, 361)  # m from the centre of mass to the slope's foot
    pitch = change * np.clip((0.3 - crease) / 0.5, 0.0, 1.0)  # the nose rises once the front legs are on it
    outs = []
    for k, (s0, th) in enumerate(zip(crease, pitch)):
        # the ray along body +x (pitched th above the floor) to the slope: closed form, checked in test_switching
        gap = math.sin(change - float(th))
        d = (h * math.cos(change) + s0 * math.sin(change)) / gap if gap > 0.0 else math.inf  # parallel: no echo
        outs.append(sw.update(0.02 * k, float(th), d))
    modes = np.array([o.mode for o in outs])
    first = int(np.argmax(modes == TRANSITION))
    threshold = c1_crease_threshold(s.distance_threshold, change, params.leg_reach)
    assert first > 0 and crease[first] <= threshold < crease[first - 1]
    assert crease[first] > params.legs.hip_x + params.leg_reach * math.tan(0.5 * change)  # before the front legs touch
    end = next(i for i in range(first, len(outs)) if outs[i].mode == CLIMB)
    assert pitch[end] >= s.rear_legs_at * change - 1e-12
    assert outs[end].wall_index == 1 and np.all(outs[end].leg_wall_pitch == change)


def test_rear_basic_thrust_is_sized_to_the_change_in_pitch(params) -> None:
    """The paper's 4 N on T3, T4 at a wall, sin(Delta) of it on a slope (allocation.py)."""
    planner = ThrustPlanner(params)
    att = body_attitude(quaternion_from_attitude(Attitude(0.0, 0.0, 0.0)), 0.0)
    walls = np.array([0.2, 0.2, 0.0, 0.0, 0.0, 0.0])
    stance = np.zeros(6, dtype=bool)
    args = (np.zeros(6), np.full(6, np.pi), stance, att, walls, True)
    wall = planner.update(*args)
    slope = planner.update(*args, pitch_change=math.radians(10.0))
    diff = np.asarray(wall.thrust) - np.asarray(slope.thrust)
    rear = params.allocation.transition_rear_thrust * (1.0 - math.sin(math.radians(10.0)))
    assert abs(diff[2] - rear) < 0.05 * rear and abs(diff[3] - rear) < 0.05 * rear  # 3.3 N less on each rear thruster
