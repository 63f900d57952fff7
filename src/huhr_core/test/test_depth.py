"""huhr_core.depth: the hydrostatic law of the tank and its inverse, base_link's height from the
depth sensor's pressure and the orientation; bad inputs are DepthError with one reason. Pure,
well under a second."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from huhr_core.depth import DepthError, DepthModel, vertical_offset
from huhr_core.params import default_params_file, load_params


@pytest.fixture(scope="module")
def model() -> DepthModel:
    return DepthModel.from_params(load_params())


def test_the_model_is_the_parameter_file(model: DepthModel) -> None:
    p = load_params()
    assert model.density == p.hydro.water_density and model.gravity == p.hydro.gravity
    assert model.surface_pressure == p.hydro.surface_pressure and model.surface_z == p.hydro.surface_z
    assert model.offset == p.sensors.depth_sensor_position
    assert model.pascal_per_metre == pytest.approx(9810.0)  # fresh water: about 1 bar per 10.2 m


def test_the_pressure_is_the_surface_pressure_at_the_surface_and_grows_by_rho_g_per_metre(model: DepthModel) -> None:
    assert model.pressure(model.surface_z) == model.surface_pressure
    assert model.pressure(model.surface_z - 1.0) - model.surface_pressure == pytest.approx(model.density * model.gravity)
    # the floor of the tank (z = 0) lies surface_z under the surface
    assert model.pressure(0.0) == pytest.approx(model.surface_pressure + model.pascal_per_metre * model.surface_z)
    for z in (-1.0, 0.0, 0.7, 2.5):
        assert model.sensor_z(model.pressure(z)) == pytest.approx(z, abs=1e-12)


def test_the_sensor_offset_turns_with_the_body(model: DepthModel) -> None:
    r = np.array(model.offset)
    level = (0.0, 0.0, 0.0, 1.0)
    assert model.sensor_height_above_base(level) == pytest.approx(r[2])
    # nose up by 90 deg (facing up a wall): the rear face, at x = -0.30, is 0.30 m under the centre of mass
    up = Rotation.from_euler("ZYX", [0.0, -math.pi / 2, 0.0]).as_quat()
    assert model.sensor_height_above_base(up) == pytest.approx((Rotation.from_quat(up).apply(r))[2], abs=1e-12)
    assert model.sensor_height_above_base(up) == pytest.approx(-0.30, abs=1e-12)
    rng = np.random.default_rng(3)
    for q in Rotation.random(50, random_state=4).as_quat():
        offset = rng.normal(size=3)
        assert vertical_offset(q, offset) == pytest.approx(Rotation.from_quat(q).apply(offset)[2], abs=1e-12)


def test_base_z_inverts_the_pressure_at_any_pose(model: DepthModel) -> None:
    """The pressure at the sensor site of a pose gives back base_link's z (exactly, without noise)."""
    for q, z in zip(Rotation.random(40, random_state=5).as_quat(), np.linspace(-0.5, 2.8, 40)):
        site_z = z + Rotation.from_quat(q).apply(model.offset)[2]
        assert model.base_z(model.pressure(site_z), q) == pytest.approx(z, abs=1e-9)


def test_the_height_from_noisy_pressure_is_within_the_noise(model: DepthModel) -> None:
    """sensors.depth_noise Pa RMS is depth_noise / (rho g) m RMS in z: 2 mm at the shipped 20 Pa."""
    sigma_p = load_params().sensors.depth_noise
    sigma_z = model.base_z_std(sigma_p)
    assert sigma_z == pytest.approx(sigma_p / 9810.0) and 0.001 < sigma_z < 0.003
    rng = np.random.default_rng(11)
    q = Rotation.from_euler("ZYX", [0.3, -0.4, 0.05]).as_quat()
    z = 1.2
    p_true = model.pressure(z + Rotation.from_quat(q).apply(model.offset)[2])
    heights = np.array([model.base_z(p, q) for p in p_true + rng.normal(scale=sigma_p, size=4000)])
    assert abs(float(np.mean(heights)) - z) < 4 * sigma_z / math.sqrt(heights.size)
    assert float(np.std(heights)) == pytest.approx(sigma_z, rel=0.05)


@pytest.mark.parametrize(("call", "reason"), [
    (lambda m: m.sensor_z(math.nan), "pressure = nan is not finite"),
    (lambda m: m.sensor_z(-5.0), "pressure = -5 Pa: an absolute pressure must be > 0"),
    (lambda m: m.sensor_z(0.0), "pressure = 0 Pa: an absolute pressure must be > 0"),
    (lambda m: m.base_z(1.0e5, (0.0, 0.0, math.inf, 1.0)), "orientation[2] = inf is not finite"),
    (lambda m: m.base_z(1.0e5, (0.0, 0.0, 0.0)), "orientation: expected 4 values, got 3"),
    (lambda m: m.base_z(1.0e5, (0.0, 0.0, 0.0, 0.1)), "orientation: norm 0.1 is not a unit quaternion"),
    (lambda m: m.pressure(math.inf), "z = inf is not finite"),
    (lambda m: dataclasses.replace(m, density=0.0), "density = 0 kg/m^3"),
    (lambda m: dataclasses.replace(m, offset=(0.0, math.nan, 0.0)), "offset[1] = nan is not finite"),
])
def test_a_bad_input_is_one_reason(model: DepthModel, call, reason: str) -> None:
    with pytest.raises(DepthError) as info:
        call(model)
    assert str(info.value).startswith(reason) and "\n" not in str(info.value)


def test_a_file_without_the_depth_keys_loads(tmp_path) -> None:
    """The copies of the parameter file beside recorded bags have no depth sensor keys: such a file
    loads, the sensor at base_link's origin and noise-free, the surface of the paper's pool."""
    doc = yaml.safe_load(default_params_file().read_text())
    node = doc["/**"]["ros__parameters"]
    del node["sensors"]["depth_sensor_position"], node["sensors"]["depth_noise"]
    del node["hydro"]["surface_pressure"], node["hydro"]["surface_z"]
    old = tmp_path / "recorded.params.yaml"
    old.write_text(yaml.safe_dump(doc))
    p = load_params(old)
    assert p.sensors.depth_sensor_position == (0.0, 0.0, 0.0) and p.sensors.depth_noise == 0.0
    assert p.hydro.surface_pressure == 101325.0 and p.hydro.surface_z == 0.0
