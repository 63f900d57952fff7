"""HuhrSim.depth(): the depth sensor's absolute pressure at its site gives back the true height of
base_link within the noise (huhr_core.depth), on the floor and pitched on a wall; its noise comes
from a generator of its own, so the other sensors read the same with and without it. About a
second, no ROS."""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.depth import DepthModel
from huhr_core.params import load_params
from huhr_sim_bridge.sim import HuhrSim, InitialPose, default_hip_angles, pose_on_plane

STEPS = 250
"""Control steps (5 s) per run: 250 readings."""


@pytest.fixture(scope="module")
def params():
    return load_params()


def _errors(sim: HuhrSim, model: DepthModel, steps: int = STEPS) -> tuple[np.ndarray, float]:
    """base_z from each step's pressure (with the true orientation) minus the true z of base_link,
    and the largest |dz/dt| of base_link (m/s)."""
    out, speed = [], 0.0
    for _ in range(steps):
        sim.step()
        truth = sim.ground_truth()
        out.append(model.base_z(sim.depth().pressure, truth.orientation_xyzw) - float(truth.position[2]))
        speed = max(speed, abs(float(truth.linear_velocity[2])))
    return np.array(out), speed


@pytest.mark.parametrize("where", ["mid_water", "on_a_wall"])
def test_the_pressure_gives_base_links_height_within_the_noise(params, where: str) -> None:
    if where == "mid_water":  # drifting up slowly (B > G), rolled a little
        pose = InitialPose.from_euler((0.0, 0.0, 1.5), 0.2, 0.0, 0.1, default_hip_angles())
        sim = HuhrSim(params, initial_pose=pose)
    else:  # standing on a vertical wall, nose up: the sensor on the rear face is 0.30 m below base_link
        pitches, starts = (0.0, math.pi / 2), (0.0, 3.0)
        sim = HuhrSim(params, pitches, starts, (0.6, 0.6), initial_pose=pose_on_plane(params, pitches, starts, 1, 0.8, 0.0))
    model = DepthModel.from_params(params)
    sigma_z = model.base_z_std(params.sensors.depth_noise)
    err, speed = _errors(sim, model)
    print(f"\n{where}: base_z - z over {err.size} readings: mean {err.mean() * 1e3:+.3f} mm, std {err.std() * 1e3:.3f} mm "
          f"(noise {sigma_z * 1e3:.3f} mm RMS), worst {np.abs(err).max() * 1e3:.3f} mm")
    # the site is where the last physics step began (MuJoCo's kinematics come before the integration,
    # as for the other sensors): |dz/dt| times one physics step behind, 0.3 mm at 0.13 m/s
    lag = speed * params.sim.timestep
    assert abs(float(err.mean())) < 4 * sigma_z / math.sqrt(err.size) + lag
    assert float(err.std()) == pytest.approx(sigma_z, rel=0.15)
    assert float(np.abs(err).max()) < 5 * sigma_z
    reading = sim.depth()
    assert reading.variance == params.sensors.depth_noise ** 2


def test_the_depth_noise_leaves_the_other_sensors_as_they_are(params) -> None:
    """Two runs of one seed, one of them reading the depth sensor each step: the same IMU and range readings, bit for bit."""
    def run(with_depth: bool) -> tuple[np.ndarray, np.ndarray]:
        sim = HuhrSim(params, seed=5)
        imu, ranges = [], []
        for _ in range(60):
            sim.step()
            r = sim.imu()
            imu.append(np.concatenate([r.orientation_xyzw, r.angular_velocity, r.linear_acceleration]))
            ranges.append(sim.wall_distance().range)
            if with_depth:
                sim.depth()
        return np.array(imu), np.array(ranges)

    imu_a, range_a = run(False)
    imu_b, range_b = run(True)
    np.testing.assert_array_equal(imu_a, imu_b)
    np.testing.assert_array_equal(range_a, range_b)


def test_the_depth_noise_is_seeded_and_restarts_with_reset(params) -> None:
    sim = HuhrSim(params, seed=2)
    first = [sim.depth().pressure for _ in range(5)]
    sim.reset()
    assert [sim.depth().pressure for _ in range(5)] == first
    other = HuhrSim(params, seed=3)
    assert [other.depth().pressure for _ in range(5)] != first
