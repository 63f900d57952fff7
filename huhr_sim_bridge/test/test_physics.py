"""Physics of the MuJoCo stand-in, with no controller (tests 1-6).

Every test drives HuhrSim only through its commands (hip efforts, thrusts) and reads ground
truth for evaluation. Hip angles are held by a plain PD on the *encoder* readings, as a driver's
servo loop would.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from huhr_core import frames
from huhr_core.geometry import TRIPOD_A, thrust_matrix
from huhr_core.leg import hip_displacement
from huhr_core.params import load_params
from huhr_sim_bridge.mjcf import initial_height
from huhr_sim_bridge.sim import CommandError, HuhrSim, InitialPose, default_hip_angles, pose_on_plane

WALL = ((0.0, math.pi / 2), (0.0, 3.0), (0.6, 0.6))
A = list(TRIPOD_A)


@pytest.fixture(scope="module")
def params():
    return load_params()


def hold(sim: HuhrSim, q_ref, dq_ref=0.0, kp: float = 10.0, kd: float = 0.1) -> None:
    """PD on the encoders toward q_ref (the paper's angles)."""
    j = sim.joints()
    err = np.mod(np.asarray(q_ref) - j.position + math.pi, 2 * math.pi) - math.pi
    sim.apply_efforts(kp * err + kd * (np.asarray(dq_ref) - j.velocity))


def mid_water(params, roll: float = 0.0) -> HuhrSim:
    return HuhrSim(params, initial_pose=InitialPose.from_euler((0.0, 0.0, 1.5), 0.0, 0.0, roll, default_hip_angles()))


def test_1a_released_with_no_thrust_it_rises_at_net_buoyancy(params) -> None:
    sim = mid_water(params)
    z0 = sim.ground_truth().position[2]
    steps = 15
    for _ in range(steps):
        hold(sim, default_hip_angles())
        sim.step()
    t = sim.time
    accel = 2 * (sim.ground_truth().position[2] - z0) / t**2
    expected = (params.buoyancy - params.weight) / params.total_mass
    assert expected > 0
    assert accel == pytest.approx(expected, rel=0.1)


def test_1b_released_tilted_it_rights_itself(params) -> None:
    sim = mid_water(params, roll=0.4)
    rolls = []
    for _ in range(500):
        hold(sim, default_hip_angles())
        sim.step()
        rolls.append(Rotation.from_quat(sim.ground_truth().orientation_xyzw).as_euler("ZYX")[2])
    rolls = np.abs(np.array(rolls))
    # r_B is straight above the centre of mass: the upright attitude. The swing decays toward it.
    assert rolls[:50].max() > 0.15
    assert rolls[-100:].max() < 0.1
    assert rolls[-100:].max() < 0.5 * rolls[50:150].max()


def test_2_each_thruster_produces_its_ct_column(params) -> None:
    expected = thrust_matrix(params)
    for j in range(8):
        sim = mid_water(params)
        sim.model.opt.gravity[:] = 0.0
        sim.set_buoyancy(0.0)
        command = np.zeros(8)
        command[j] = 10.0
        sim.apply_thrust(command)
        for _ in range(15):  # 0.3 s: six thruster time constants
            sim.step()
        d = sim.data
        rot = Rotation.from_quat(sim.ground_truth().orientation_xyzw)
        qfrc = d.qfrc_actuator  # only the thruster acts: no gravity, buoyancy off, hips unpowered
        force_body = rot.inv().apply(qfrc[0:3])  # free joint: world-frame force
        torque_body = np.array(qfrc[3:6])  # free joint: body-frame torque about base_link
        measured = frames.wrench_to_paper(np.concatenate([force_body, torque_body])) / 10.0
        column = expected[:, j]
        assert np.linalg.norm(measured - column) <= 0.02 * np.linalg.norm(column), j


def test_3_one_tripod_rolls_the_body_forward_without_slip(params) -> None:
    """Pressed onto the floor, tripod {1, 4, 5} sweeps a stance of theta_s0 at constant speed."""
    half = params.gait.theta_s0 / 2
    q0 = np.array(default_hip_angles())
    q0[A] = math.pi - half
    height = initial_height(params) - params.legs.radius * (1 - math.cos(half))
    sim = HuhrSim(params, initial_pose=InitialPose.from_euler((0.0, 0.0, height), 0.0, 0.0, 0.0, q0))
    sim.apply_thrust([7.5, 7.5, 7.5, 7.5, 0, 0, 0, 0])  # 30 N onto the floor
    for _ in range(50):
        hold(sim, q0)
        sim.step()
    x0 = sim.ground_truth().position[0]
    omega, slip, t0 = 1.0, 0.0, sim.time
    dq = np.zeros(6)
    dq[A] = omega
    q_ref = q0
    for _ in range(int(round(2 * half / omega / sim.control_period))):
        q_ref = q0.copy()
        q_ref[A] = math.pi - half + omega * (sim.time - t0 + sim.control_period)
        hold(sim, q_ref, dq)
        sim.step()
        c = sim.leg_contacts()
        slip += float(np.mean(c.slip_speed[A] * c.in_contact[A])) * sim.control_period
    for _ in range(25):
        hold(sim, q_ref)
        sim.step()
    rolled = sim.ground_truth().position[0] - x0
    l_x, _ = hip_displacement(params.gait.theta_s0, params.legs.radius)
    assert rolled > 0.8 * l_x  # the body moves forward by about a stance length (2)
    assert slip < 0.05 * rolled
    assert abs(sim.ground_truth().position[1]) < 0.1 * rolled  # and straight


@pytest.mark.parametrize(("factor", "holds"), [(1.5, True), (0.5, False)])
def test_4_friction_holds_on_a_vertical_wall_only_above_the_net_weight(factor: float, holds: bool) -> None:
    """With B < G, pressed with mu N = factor x (G - B), the robot holds still or slides."""
    p = load_params(overrides={"hydro.buoyancy_ratio": 0.8})
    net_weight = p.weight - p.buoyancy
    mu = WALL[2][1]
    pose = pose_on_plane(p, *WALL[:2], plane=1, along=1.5, yaw=0.0)
    stand = tuple([math.pi] * 6)
    pose = pose.with_hip_angles(stand)
    sim = HuhrSim(p, *WALL, initial_pose=pose)
    sim.apply_thrust([factor * net_weight / mu / 4] * 4 + [0.0] * 4)
    for _ in range(25):
        hold(sim, stand)
        sim.step()
    z0 = sim.ground_truth().position[2]
    ratio = []
    for _ in range(100):
        hold(sim, stand)
        sim.step()
        c = sim.leg_contacts()
        if c.normal_force.sum() > 1.0:
            ratio.append(c.tangential_force.sum() / c.normal_force.sum())
    drop = z0 - sim.ground_truth().position[2]
    if holds:
        assert drop < 0.02
        assert np.mean(ratio) < mu
    else:
        assert drop > 0.3
        assert np.mean(ratio) == pytest.approx(mu, rel=0.15)  # sliding: Coulomb, |f| = mu N


def test_5_same_inputs_same_trajectory_bit_for_bit_on_one_machine(params) -> None:
    runs = []
    for _ in range(2):
        sim = HuhrSim(params, *WALL, seed=7)
        trace = []
        for k in range(100):
            hold(sim, np.array(default_hip_angles()) + 0.02 * k)
            sim.apply_thrust([5.0 * math.sin(0.1 * k)] * 8)
            sim.step()
            trace.append(np.concatenate([sim.data.qpos, sim.imu().orientation_xyzw, sim.joints().position]))
        runs.append(np.array(trace))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_5b_another_seed_changes_only_the_noise(params) -> None:
    a, b = HuhrSim(params, seed=1), HuhrSim(params, seed=2)
    assert not np.array_equal(a.imu().orientation_xyzw, b.imu().orientation_xyzw)
    np.testing.assert_array_equal(a.data.qpos, b.data.qpos)


@pytest.mark.parametrize(
    ("call", "bad"),
    [
        ("apply_efforts", [0.0] * 5),
        ("apply_efforts", [float("nan")] * 6),
        ("apply_thrust", [0.0] * 9),
        ("apply_thrust", [0.0] * 7 + [float("inf")]),
        ("apply_thrust", "forty"),
    ],
)
def test_6_malformed_commands_are_rejected_and_the_sim_runs_on(params, call: str, bad) -> None:
    sim = HuhrSim(params)
    sim.apply_thrust([1.0] * 8)
    ctrl_before = sim.data.ctrl.copy()
    with pytest.raises(CommandError):
        getattr(sim, call)(bad)
    np.testing.assert_array_equal(sim.data.ctrl, ctrl_before)  # nothing reached MuJoCo
    sim.step()
    assert np.all(np.isfinite(sim.data.qpos))


def test_commands_are_clamped_to_the_limits(params) -> None:
    sim = HuhrSim(params)
    assert np.max(sim.apply_thrust([1e6] * 8)) == params.thrusters.limit
    assert np.min(sim.apply_efforts([-1e6] * 6)) == -params.hip_motor.effort_limit


def test_water_current_carries_the_floating_robot(params) -> None:
    still = mid_water(params)
    drift = HuhrSim(params, current=(0.3, 0.0, 0.0), initial_pose=still.default_pose)
    for _ in range(100):
        for sim in (still, drift):
            hold(sim, default_hip_angles())
            sim.step()
    dx = drift.ground_truth().position[0] - still.ground_truth().position[0]
    assert 0.01 < dx < 0.3 * drift.time  # pushed downstream by drag, never faster than the water
