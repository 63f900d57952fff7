"""Bad configuration and files: each gives one clear line that names the file, the key and
the rule, exit status 2, no traceback, and nothing is started (no output directory, no process)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from huhr_core.params import default_params_file


def _huhr(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.run([sys.executable, "-m", "huhr_bringup.cli", *args], capture_output=True, text=True, timeout=120, env=env)


def _params_with(tmp_path: Path, section: str, key: str, value: object, delete: bool = False) -> Path:
    doc = yaml.safe_load(default_params_file().read_text())
    body = doc["/**"]["ros__parameters"]
    if delete:
        del body[section][key]
    else:
        body[section][key] = value
    path = tmp_path / "bad.params.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def _assert_refused(proc: subprocess.CompletedProcess, out: Path, *words: str) -> None:
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, proc.stderr  # one clear line
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert "Traceback" not in proc.stderr + proc.stdout
    assert not out.exists()  # nothing was started: huhr run makes OUT first thing once the inputs are valid


@pytest.mark.parametrize(
    ("section", "key", "value", "delete", "words"),
    [
        ("allocation", "mu", 0.0, False, ("allocation.mu", "> 0")),
        ("gait", "theta_s0", 3.5, False, ("gait.theta_s0", "< 3.14")),
        ("legs", "radius", None, True, ("legs.radius", "missing")),
        ("hip_motor", "kp", "ten", False, ("hip_motor.kp", "number")),
    ],
    ids=["mu_not_positive", "theta_s0_outside_0_pi", "missing_geometry_value", "wrong_type"],
)
def test_invalid_parameters_are_refused_before_anything_starts(tmp_path: Path, section, key, value, delete, words) -> None:
    params = _params_with(tmp_path, section, key, value, delete)
    out = tmp_path / "out"
    proc = _huhr("run", "--scenario", "paper", "--params", str(params), "--out", str(out))
    _assert_refused(proc, out, "bad.params.yaml", *words)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("planes: [{pitch_deg: 0, mu: 0.6}, {pitch_deg: 120, distance: 2, mu: 0.6}]\nduration: 5\n",
         ("planes[1].pitch_deg", "one edge changes the pitch by at most 90 deg")),
        ("planes: [{pitch_deg: 0, mu: 0.6}]\nduration: -1\n", ("duration", "> 0")),
        ("planes: [{pitch_deg: 0, mu: 0.6}]\nduration: 5\nspeed: 3\n", ("speed", "not a known key")),
        ("planes: [oops\n", ("not valid YAML",)),
    ],
    ids=["pitch_out_of_range", "negative_duration", "unknown_key", "not_yaml"],
)
def test_an_invalid_scenario_is_refused_before_anything_starts(tmp_path: Path, text: str, words) -> None:
    scenario = tmp_path / "bad_scenario.yaml"
    scenario.write_text(text)
    out = tmp_path / "out"
    _assert_refused(_huhr("run", "--scenario", str(scenario), "--out", str(out)), out, "bad_scenario.yaml", *words)


def test_a_missing_scenario_names_the_file(tmp_path: Path) -> None:
    out = tmp_path / "out"
    _assert_refused(_huhr("run", "--scenario", str(tmp_path / "nowhere.yaml"), "--out", str(out)), out, "nowhere.yaml")


@pytest.mark.parametrize("damage", ["missing", "corrupt"])
def test_a_missing_or_corrupt_bag_is_refused(tmp_path: Path, damage: str) -> None:
    bag = tmp_path / "bag"
    if damage == "corrupt":
        bag.mkdir()
        (bag / "bag_0.mcap").write_bytes(b"this is not an mcap file" * 10)
    out = tmp_path / "replay_out"
    proc = _huhr("replay", str(bag), "--out", str(out))
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert str(bag) in proc.stderr and "Traceback" not in proc.stderr + proc.stdout
    assert len([line for line in proc.stderr.splitlines() if line.strip()]) == 1
    doctor = _huhr("bag", "doctor", str(bag))  # 2: not a bag at all; 1: a bag directory with a damaged file
    assert doctor.returncode == (2 if damage == "missing" else 1) and "Traceback" not in doctor.stderr + doctor.stdout
