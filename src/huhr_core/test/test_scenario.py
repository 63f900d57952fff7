"""Scenario files: the shipped ones load, bad ones name the file, the key and the rule."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from huhr_core.errors import ScenarioError
from huhr_core.scenario import load_scenario


def test_paper_scenario_is_the_experiment() -> None:
    s = load_scenario("paper")
    assert [p.pitch for p in s.planes] == pytest.approx([0.0, math.pi / 2])
    assert s.start_yaw == pytest.approx(-1.08)
    assert s.desired_yaw == pytest.approx(0.0)
    assert all(p.mu == pytest.approx(0.6) for p in s.planes)


def test_ramp_then_wall_accumulates_distances() -> None:
    s = load_scenario("ramp_then_wall")
    assert [round(math.degrees(p.pitch)) for p in s.planes] == [0, 45, 90]
    assert [p.start for p in s.planes] == pytest.approx([0.0, 2.0, 3.5])


@pytest.mark.parametrize(
    ("body", "key", "rule"),
    [
        ("planes: []\nduration: 1\n", "planes", "at least one"),
        ("planes: [{pitch_deg: 5, mu: 0.6}]\nduration: 1\n", "planes[0].pitch_deg", "floor"),
        ("planes: [{pitch_deg: 0, mu: 0.6}, {pitch_deg: 120, distance: 1, mu: 0.6}]\nduration: 1\n",
         "planes[1].pitch_deg", "rises 120 deg from the plane before: one edge changes the pitch by at most 90 deg"),
        ("planes: [{pitch_deg: 0, mu: 0.6, length: 2}, {pitch_deg: -100, mu: 0.6}]\nduration: 1\n",
         "planes[1].pitch_deg", "[-90, 180]"),
        ("planes: [{pitch_deg: 0, mu: 0.6, length: 2}, {pitch_deg: 0, mu: 0.6}]\nduration: 1\n",
         "planes[1].pitch_deg", "merge them"),
        ("planes: [{pitch_deg: 0, mu: 0.6, length: 2}, {pitch_deg: 90, distance: 1, mu: 0.6}]\nduration: 1\n",
         "planes[1].distance", "give one"),
        ("planes: [{pitch_deg: 0, mu: 0.6}, {pitch_deg: 90, distance: 1, mu: 0.6}, {pitch_deg: 0, distance: 1, mu: 0.6}]\n"
         "duration: 1\n", "planes[2].distance", "give planes[1].length"),
        ("planes: [{pitch_deg: 0, mu: 0.6, length: 1}, {pitch_deg: 0.0, mu: 0.6, length: -1}]\nduration: 1\n",
         "planes[1].length", "> 0 m"),
        ("planes: [{pitch_deg: 0, mu: 0.6}]\nturn_deg: 50\nduration: 1\n", "turn_deg", "[-45, 45]"),
        # up a 2 m wall, back over it on a 1 m top, down its far side and back under itself onto the floor
        ("planes: [{pitch_deg: 0, mu: 0.6, length: 3}, {pitch_deg: 90, mu: 0.6, length: 2}, {pitch_deg: 180, mu: 0.6, length: 1},"
         " {pitch_deg: 90, mu: 0.6, length: 1}, {pitch_deg: 0, mu: 0.6, length: 1}, {pitch_deg: -90, mu: 0.6}]\nduration: 1\n",
         "planes[5]", "crosses plane 0: the profile folds onto itself"),
        ("planes: [{pitch_deg: 0, mu: 0}]\nduration: 1\n", "planes[0].mu", "> 0"),
        ("planes: [{pitch_deg: 0, mu: 0.6}, {pitch_deg: 90, mu: 0.6}]\nduration: 1\n",
         "planes[1]", "needs a distance (along x from where planes[0] begins) or planes[0].length"),
        ("planes: [{pitch_deg: 0, mu: 0.6}, {pitch_deg: 90, distance: .nan, mu: 0.6}]\nduration: 1\n",
         "planes[1].distance", "finite number"),
        ("planes: [{pitch_deg: 0, mu: 0.6, slope: 3}]\nduration: 1\n", "planes[0].slope", "not a known key"),
        ("planes: [{pitch_deg: 0, mu: 0.6}]\nduration: -4\n", "duration", "> 0"),
    ],
)
def test_bad_scenarios(tmp_path: Path, body: str, key: str, rule: str) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text(body)
    with pytest.raises(ScenarioError) as err:
        load_scenario(str(f))
    assert err.value.key == key
    assert rule in str(err.value)
    assert str(f) in str(err.value)


def test_unknown_name_lists_the_known_ones() -> None:
    with pytest.raises(ScenarioError, match="paper"):
        load_scenario("no_such_scenario")


def test_shipped_scenarios_load() -> None:
    for name in ("paper", "slope45", "slope60", "ramp_then_wall", "yaw_step"):
        s = load_scenario(name)
        assert s.duration > 0 and dict(s.expect)


def test_yaw_commands_take_effect_at_their_time() -> None:
    s = load_scenario("yaw_step")
    assert s.desired_yaw_at(34.98) == pytest.approx(0.0)
    assert s.desired_yaw_at(35.0) == pytest.approx(0.4)


@pytest.mark.parametrize(
    ("body", "key"),
    [
        ("yaw_commands: [{t: 5, yaw: 0.1}, {t: 2, yaw: 0.2}]\n", "yaw_commands[1].t"),
        ("yaw_commands: [{t: 5}]\n", "yaw_commands[0]"),
        ("current: [0, 0]\n", "current"),
        ("seed: -3\n", "seed"),
        ("speed: 3\n", "speed"),
    ],
)
def test_bad_extras(tmp_path: Path, body: str, key: str) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text("planes: [{pitch_deg: 0, mu: 0.6}]\nduration: 1\n" + body)
    with pytest.raises(ScenarioError) as err:
        load_scenario(str(f))
    assert err.value.key == key
