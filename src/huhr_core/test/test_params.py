"""The parameter file loads, and every rule names the file, the key and the rule."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from huhr_core.errors import ParameterError
from huhr_core.params import default_params_file, load_params, parameter_specs


def _write(tmp_path: Path, mutate) -> Path:
    doc = yaml.safe_load(default_params_file().read_text())
    mutate(doc["/**"]["ros__parameters"])
    out = tmp_path / "bad.params.yaml"
    out.write_text(yaml.safe_dump(doc))
    return out


def test_default_file_loads_with_paper_values(params) -> None:
    assert params.gait.theta_s0 == pytest.approx(0.78)
    assert params.gait.k == pytest.approx(0.2)
    assert params.gait.k_psi == pytest.approx(4.0)
    assert params.control.k_phi == pytest.approx(10.0)
    # hip_motor.kp / kd are not the paper's 10 / 0 but chosen for the simulated leg (docs/decisions.md, "Against stance slip")
    assert params.control.period == pytest.approx(0.02)
    assert params.allocation.mu == pytest.approx(0.6)
    assert params.allocation.transition_rear_thrust == pytest.approx(4.0)


def test_derived_quantities(params) -> None:
    assert params.total_mass == pytest.approx(params.hull.mass + 6 * params.legs.mass)
    assert params.buoyancy > params.weight  # B slightly larger than G (Sec. II-D)
    assert params.hip_span == pytest.approx(2 * params.legs.hip_x)


def test_every_spec_key_is_in_the_file() -> None:
    doc = yaml.safe_load(default_params_file().read_text())["/**"]["ros__parameters"]
    for key in parameter_specs():
        section, name = key.split(".")
        assert name in doc[section], key


@pytest.mark.parametrize(
    ("mutate", "key", "rule"),
    [
        (lambda d: d["allocation"].__setitem__("mu", 0.0), "allocation.mu", "must be > 0"),
        (lambda d: d["allocation"].__setitem__("mu", -0.3), "allocation.mu", "must be > 0"),
        (lambda d: d["gait"].__setitem__("theta_s0", 3.5), "gait.theta_s0", "must be <"),
        (lambda d: d["gait"].__setitem__("theta_s0", 0.0), "gait.theta_s0", "must be > 0"),
        (lambda d: d["legs"].pop("radius"), "legs.radius", "missing"),
        (lambda d: d["cpg"].__setitem__("omega", "fast"), "cpg.omega", "must be a number"),
        (lambda d: d["legs"].__setitem__("segments", 8.5), "legs.segments", "must be an integer"),
        (lambda d: d["legs"].__setitem__("segments", 4), "legs.segments", "must be >= 8"),
        (lambda d: d["hull"].__setitem__("size", [0.6, 0.4]), "hull.size", "3 elements"),
        (lambda d: d["hull"].__setitem__("mass", True), "hull.mass", "must be a number"),
        (lambda d: d["cpg"].__setitem__("omgea", 1.0), "cpg.omgea", "not a known parameter"),
        (lambda d: d["hydro"].__setitem__("gravity", float("nan")), "hydro.gravity", "finite"),
        (lambda d: d["gait"].__setitem__("theta_s_min", 1.0), "gait.theta_s0", "must lie in"),
    ],
)
def test_bad_values_are_rejected_with_file_key_and_rule(tmp_path: Path, mutate, key: str, rule: str) -> None:
    bad = _write(tmp_path, mutate)
    with pytest.raises(ParameterError) as err:
        load_params(bad)
    assert err.value.key == key
    assert rule in str(err.value)
    assert str(bad) in str(err.value)


def test_missing_and_malformed_files(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="no such file"):
        load_params(tmp_path / "nope.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("/**: {ros__parameters: [unclosed\n")
    with pytest.raises(ParameterError, match="not valid YAML"):
        load_params(broken)
    flat = tmp_path / "flat.yaml"
    flat.write_text("hull: {mass: 1.0}\n")
    with pytest.raises(ParameterError, match="ros__parameters"):
        load_params(flat)


def test_overrides_go_through_the_same_rules() -> None:
    p = load_params(overrides={"cpg.omega": 0.25})
    assert p.cpg.omega == 0.25
    with pytest.raises(ParameterError, match="cpg.omega"):
        load_params(overrides={"cpg.omega": -1.0})
    with pytest.raises(ParameterError, match="not a known parameter"):
        load_params(overrides={"cpg.bogus": 1.0})


def test_specs_carry_units_and_types() -> None:
    specs = parameter_specs()
    assert specs["legs.radius"]["unit"] == "m"
    assert specs["legs.segments"]["type"] == "int"
    assert specs["hydro.center_of_buoyancy"]["type"] == "float_array"
    assert specs["gait.theta_s0"]["lt"] == pytest.approx(math.pi)
