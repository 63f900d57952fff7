"""The simulated plant differs from the controllers' parameter file where the plant file says, and only there."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from huhr_core import frames
from huhr_core.geometry import thrust_matrix
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_sim_bridge.mjcf import build_mjcf
from huhr_sim_bridge.plant import (
    Plant,
    PlantError,
    added_inertia,
    load_plant,
    shipped_plants,
    true_buoyancy,
    true_weight,
    virtual_inertia,
)
from huhr_sim_bridge.sim import HuhrSim, InitialPose, default_hip_angles


@pytest.fixture(scope="module")
def params():
    return load_params()


@pytest.fixture(scope="module")
def realistic() -> Plant:
    return load_plant("realistic")


def hold(sim: HuhrSim) -> None:
    """PD on the encoders toward the default hip angles, as a driver's servo loop would."""
    j = sim.joints()
    err = np.mod(np.asarray(default_hip_angles()) - j.position + math.pi, 2 * math.pi) - math.pi
    sim.apply_efforts(10.0 * err - 0.1 * j.velocity)


def mid_water(params, plant: Plant) -> HuhrSim:
    return HuhrSim(params, initial_pose=InitialPose.from_euler((0.0, 0.0, 1.5), 0.0, 0.0, 0.0, default_hip_angles()), plant=plant)


def test_the_nominal_plant_builds_exactly_the_nominal_model(params) -> None:
    s = load_scenario("paper")
    world = (s.terrain, s.current)
    assert build_mjcf(params, *world, Plant()) == build_mjcf(params, *world)
    assert load_plant("nominal").nominal and load_plant(None).nominal and load_plant("").nominal
    assert "nominal" in shipped_plants() and "realistic" in shipped_plants()


def test_realistic_is_a_plant_that_is_not_the_model(realistic) -> None:
    assert not realistic.nominal and realistic.name == "realistic"
    assert realistic.buoyancy_ratio is not None and realistic.added_mass


def test_the_realistic_thrusters_are_not_the_controllers_ct(params, realistic) -> None:
    """Each thruster's measured wrench column, forward and reverse, against C_T of (1) from the
    parameter file: scaled by its gain (and the reverse ratio), turned a little by the centre of
    mass the controllers do not know."""
    expected = thrust_matrix(params)
    ratios = []
    for j in range(8):
        for command in (10.0, -10.0):
            sim = mid_water(params, realistic)
            sim.model.opt.gravity[:] = 0.0
            sim.set_buoyancy(0.0)
            thrust = np.zeros(8)
            thrust[j] = command
            sim.apply_thrust(thrust)
            for _ in range(30):  # 0.6 s: six of the plant's thruster time constants
                sim.step()
            rot = Rotation.from_quat(sim.ground_truth().orientation_xyzw)
            qfrc = sim.data.qfrc_actuator
            measured = frames.wrench_to_paper(np.concatenate([rot.inv().apply(qfrc[0:3]), qfrc[3:6]])) / command
            column = expected[:, j]
            gain = realistic.thrust_gain[j] * (1.0 if command > 0 else realistic.reverse_ratio)
            assert measured[:3] == pytest.approx(gain * column[:3], abs=0.02 * gain), (j, command)
            ratios.append(np.linalg.norm(measured[:3]) / np.linalg.norm(column[:3]))
    assert min(ratios) < 0.75 and max(ratios) > 1.05  # up to 28 % off the controller's C_T


def test_the_realistic_deadband_swallows_a_small_command(params, realistic) -> None:
    sim = mid_water(params, realistic)
    sim.apply_thrust(np.full(8, 0.5 * realistic.deadband))
    assert not np.any(sim.data.ctrl[sim._thruster])


def test_the_realistic_buoyancy_is_not_the_controllers_b_over_g(params, realistic) -> None:
    """Released in mid water with the legs held, the robot rises at its true net buoyancy; the
    controllers assume (B - G) from the parameter file, which is a different force."""
    sim = mid_water(params, realistic)
    mass = float(sim.model.body_subtreemass[sim.model.body("base_link").id])
    z0 = sim.ground_truth().position[2]
    for _ in range(15):
        hold(sim)
        sim.step()
    accel = 2 * (sim.ground_truth().position[2] - z0) / sim.time**2
    net = accel * mass
    # the water moved along weighs nothing: its inertia counts, its weight does not
    assert net == pytest.approx(true_buoyancy(params, realistic) - true_weight(params, realistic), rel=0.1)
    assumed = params.buoyancy - params.weight
    assert net > 1.5 * assumed  # 4.2 N against the 2.4 N the allocator compensates
    sim_ratio = true_buoyancy(params, realistic) / true_weight(params, realistic)
    assert sim_ratio == pytest.approx(realistic.buoyancy_ratio, rel=1e-12) and abs(sim_ratio - params.hydro.buoyancy_ratio) > 0.01


def test_added_mass_makes_the_hull_slower_to_accelerate(params, realistic) -> None:
    m_a, i_a = virtual_inertia((0.3, 0.3, 0.3), 1000.0)  # a sphere carries half its displaced water
    assert m_a == pytest.approx((1000.0 * 4 / 3 * math.pi * 0.027 / 2,) * 3, rel=1e-6) and max(i_a) == 0.0
    m_a, _ = virtual_inertia(tuple(0.5 * s for s in params.hull.size), 1000.0)
    assert m_a[0] < m_a[1] < m_a[2]  # least along the hull's length, most along its normal
    nominal = HuhrSim(params, plant=Plant())
    heavy = HuhrSim(params, plant=Plant(added_mass=True))
    mass = [float(s.model.body_subtreemass[s.model.body("base_link").id]) for s in (nominal, heavy)]
    assert mass[1] - mass[0] == pytest.approx(added_inertia(params, Plant(added_mass=True))[0], rel=1e-7)
    assert 'fluidshape="ellipsoid"' in heavy.xml and "fluidshape" not in nominal.xml


def test_the_realistic_sensors_carry_bias_and_offsets(params, realistic) -> None:
    sim = HuhrSim(params, plant=realistic)
    true = sim._true_hip_angles()
    offset = np.mod(sim.joints().position - true + math.pi, 2 * math.pi) - math.pi
    quantum = math.radians(params.sensors.encoder_resolution_deg)
    assert np.abs(offset - np.radians(realistic.encoder_offset_deg)).max() <= quantum
    gyro = []
    for _ in range(200):  # standing still on the floor, legs unpowered: the gyro averages to its bias
        gyro.append(sim.imu().angular_velocity - sim.ground_truth().angular_velocity)
        sim.step()
    walk = realistic.gyro_random_walk * math.sqrt(200 * sim.control_period)
    assert np.mean(gyro, axis=0) == pytest.approx(realistic.gyro_bias, abs=3 * walk + 4 * params.sensors.gyro_noise / math.sqrt(200))


def test_the_realistic_planes_are_slipperier_than_the_allocator_assumes(params, realistic) -> None:
    s = load_scenario("paper")
    sim = HuhrSim.from_scenario(params, s, plant=realistic)
    friction = [float(sim.model.geom_friction[sim.model.geom(f"plane_{k}").id][0]) for k in range(len(s.pitches))]
    assert friction == pytest.approx([mu * realistic.friction_scale for mu in s.frictions])
    assert max(friction) < params.allocation.mu


@pytest.mark.parametrize(
    ("text", "key", "rule"),
    [
        ("plant: {name: x, thrusters: {gain: [1, 1]}}", "plant.thrusters.gain", "list of 8 numbers"),
        ("plant: {name: x, thrusters: {reverse_ratio: 1.5}}", "plant.thrusters.reverse_ratio", "(0, 1]"),
        ("plant: {name: x, hull: {mass_scale: -1}}", "plant.hull.mass_scale", "> 0"),
        ("plant: {name: x, hull: {mass_scale: .nan}}", "plant.hull.mass_scale", "finite"),
        ("plant: {name: x, hull: {weight: 2}}", "plant.hull.weight", "not a key of hull"),
        ("plant: {name: x, wings: {}}", "plant.wings", "not a section"),
        ("plant: {name: x, hydro: {added_mass: 1}}", "plant.hydro.added_mass", "true or false"),
        ("plant: {thrusters: {}}", "plant.name", "non-empty string"),
        ("plant: [", "<file>", "line 1"),
        ("robot: {}", "<file>", "one mapping 'plant:'"),
    ],
)
def test_a_bad_plant_file_is_named(tmp_path: Path, text: str, key: str, rule: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(PlantError) as err:
        load_plant(path)
    assert err.value.key == key and rule in err.value.rule and str(path) in str(err.value)


def test_an_unknown_plant_name_lists_the_shipped_ones() -> None:
    with pytest.raises(PlantError, match="realistic"):
        load_plant("realstic")
    with pytest.raises(PlantError, match="no such file"):
        load_plant("/nonexistent/plant.yaml")


def test_a_directory_or_binary_file_is_named_not_a_traceback(tmp_path: Path) -> None:
    with pytest.raises(PlantError, match="cannot be read"):
        load_plant(tmp_path)
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xff\xfe\x00plant")
    with pytest.raises(PlantError, match="not UTF-8"):
        load_plant(binary)
