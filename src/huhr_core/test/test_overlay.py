"""Parameter overlays: a params file with only some keys, put over the parameter file."""

from __future__ import annotations

from pathlib import Path

import pytest

from huhr_core.errors import ParameterError
from huhr_core.params import load_params, overlay_params, params_to_flat, write_params


def _overlay(tmp_path: Path, body: str, name: str = "overlay.yaml") -> Path:
    path = tmp_path / name
    path.write_text("/**:\n  ros__parameters:\n" + body)
    return path


def test_an_overlay_changes_its_keys_and_nothing_else(tmp_path: Path, params) -> None:
    path = _overlay(tmp_path, "    cpg:\n      omega: 0.4\n    gait:\n      timing: 0\n")
    merged = load_params(overlay=path)
    base, over = params_to_flat(params), params_to_flat(merged)
    assert {k for k in base if base[k] != over[k]} == {"cpg.omega", "gait.timing"}
    assert (merged.cpg.omega, merged.gait.timing) == (0.4, 0)
    assert str(path) in merged.source and params.source in merged.source
    assert overlay_params(params, path) == merged


@pytest.mark.parametrize(
    ("body", "key", "rule"),
    [
        ("    gait:\n      timng: 0\n", "gait.timng", "not a known parameter"),
        ("    hip_motor:\n      kp: -1.0\n", "hip_motor.kp", "must be >= 0"),
        ("    gait:\n      stance_hold: 2\n", "gait.stance_hold", "must be <= 1"),
        ("    gait:\n      timing: 0.5\n", "gait.timing", "must be an integer"),
        ("    cpg: 3\n", "cpg", "not a known parameter"),
    ],
)
def test_a_bad_overlay_key_is_named_with_the_overlay_file(tmp_path: Path, body: str, key: str, rule: str) -> None:
    path = _overlay(tmp_path, body)
    with pytest.raises(ParameterError) as err:
        load_params(overlay=path)
    assert err.value.source == str(path) and err.value.key == key and rule in err.value.rule


def test_an_overlay_that_breaks_a_cross_rule_is_named_with_both_files(tmp_path: Path) -> None:
    path = _overlay(tmp_path, "    gait:\n      theta_s_min: 1.0\n")
    with pytest.raises(ParameterError, match="gait.theta_s0") as err:
        load_params(overlay=path)
    assert str(path) in err.value.source


def test_an_unknown_overlay_name_lists_the_profiles() -> None:
    with pytest.raises(ParameterError, match=r"neither a file nor a shipped profile \(profiles: .*paper_strict"):
        load_params(overlay="no_such_profile")


def test_overrides_go_over_the_overlay(tmp_path: Path) -> None:
    path = _overlay(tmp_path, "    cpg:\n      omega: 0.4\n")
    assert load_params(overlay=path, overrides={"cpg.omega": 0.3}).cpg.omega == 0.3


def test_merged_parameters_write_a_file_that_loads_back_equal(tmp_path: Path) -> None:
    merged = load_params(overlay="paper_strict")
    written = write_params(merged, tmp_path / "run" / "params.yaml")
    assert written.source == str(tmp_path / "run" / "params.yaml")
    assert params_to_flat(written) == params_to_flat(merged)
    assert isinstance(written.hip_motor.kp, float) and isinstance(written.gait.timing, int)  # the types a ROS node declares
