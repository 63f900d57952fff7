"""Scenario faults and the CPG resume file (huhr_core.resume)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from huhr_core import resume
from huhr_core.errors import ResumeError, ScenarioError
from huhr_core.params import load_params
from huhr_core.planner import GaitPlanner
from huhr_core.scenario import load_scenario

BASE = {"planes": [{"pitch_deg": 0.0, "mu": 0.6}], "duration": 10.0}


def _scenario(tmp_path: Path, faults: object) -> Path:
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump({**BASE, "faults": faults}))
    return f


def test_shipped_fault_scenarios_load() -> None:
    s = load_scenario("sensor_dropout")
    assert s.dropped("imu", 12.0) and s.dropped("imu", 13.99) and not s.dropped("imu", 14.0) and not s.dropped("joint_states", 13.0)
    assert s.dropped("joint_states", 17.5) and not s.kills()
    kills = load_scenario("node_crashes").kills()
    assert [f.target for f in kills] == ["allocator", "mode_switcher", "cpg", "recorder"]
    assert [f.at for f in kills] == sorted(f.at for f in kills)


@pytest.mark.parametrize(("faults", "key", "words"), [
    ({"drop": "imu"}, "faults", "must be a list"),
    ([{"drop": "imu", "at": 1.0}], "faults[0]", "{drop: TOPIC, at: S, duration: S}"),
    ([{"drop": "gps", "at": 1.0, "duration": 1.0}], "faults[0].drop", "must be one of imu, joint_states, wall_distance"),
    ([{"kill": "sim_bridge", "at": 1.0}], "faults[0].kill", "must be one of"),
    ([{"kill": "cpg", "at": -1.0}], "faults[0].at", "must be >= 0"),
    ([{"drop": "imu", "at": 1.0, "duration": 0.0}], "faults[0].duration", "must be > 0"),
    ([{"kill": "cpg", "at": "soon"}], "faults[0].at", "must be a finite number"),
])
def test_bad_faults_name_the_key(tmp_path: Path, faults: object, key: str, words: str) -> None:
    with pytest.raises(ScenarioError) as err:
        load_scenario(str(_scenario(tmp_path, faults)))
    assert err.value.key == key and words in err.value.rule


def _planner_after(steps: int) -> GaitPlanner:
    p = load_params()
    planner = GaitPlanner(p)
    for k in range(steps):
        planner.update(0.02 * k, 0.0, 0.1, 0.0, False, np.zeros(6), 0.0)
    return planner


def _values(out) -> dict:
    """What huhr run saves of one step's cpg_state and hip_targets."""
    return {k: getattr(out, k) for k in (*resume.FLOAT_KEYS, *resume.SCALAR_KEYS, "stance", "cycle")}


def test_resume_repeats_the_saved_targets_and_goes_on_like_the_original(tmp_path: Path) -> None:
    original = _planner_after(120)
    out = original.update(2.4, 0.0, 0.1, 0.0, False, np.zeros(6), 0.0)
    path = tmp_path / "resume.yaml"
    resume.write(path, 2_400_000_000, 0.25, _values(out))
    saved = resume.load(path)
    assert saved.stamp_ns == 2_400_000_000 and saved.desired_yaw == 0.25

    fresh = GaitPlanner(load_params())
    held = resume.apply(saved, fresh)
    np.testing.assert_array_equal(held.position, out.position)  # no jump at the restart
    assert not np.any(held.velocity)
    np.testing.assert_array_equal(fresh.network.state, original.network.state)
    np.testing.assert_array_equal(fresh.network.cycles, original.network.cycles)
    # one step on, the restarted planner is the original, bit for bit: the network, the held
    # support angles, the heading filter and the slew of psi_d all went on from the saved state
    a = original.update(2.42, 0.0, 0.1, 0.0, False, np.zeros(6), 0.0)
    b = fresh.update(2.42, 0.0, 0.1, 0.0, False, np.zeros(6), 0.0)
    for key in (*resume.FLOAT_KEYS, *resume.SCALAR_KEYS, "stance", "cycle"):
        np.testing.assert_array_equal(getattr(b, key), getattr(a, key), err_msg=key)


def test_a_restart_mid_turn_goes_on_with_the_turn(tmp_path: Path) -> None:
    """An operator turn of 1 rad slews psi_d at gait.desired_yaw_rate; a restart halfway through
    takes psi_d and the filtered error of (19) from the file, instead of jumping to the command."""
    p = load_params()
    original = _planner_after(120)
    for k in range(121, 121 + 50):  # 1 s of the turn: psi_d is half way (0.5 rad/s)
        out = original.update(0.02 * k, 0.0, 0.1, 1.0, False, np.zeros(6), 0.0)
    assert 0.3 < out.desired_heading < 0.9 and out.desired_heading == pytest.approx(p.gait.desired_yaw_rate * 0.98, abs=0.03)
    path = tmp_path / "resume.yaml"
    resume.write(path, round(out.t * 1e9), 1.0, _values(out))
    fresh = GaitPlanner(p)
    resume.apply(resume.load(path), fresh)
    t = out.t + 0.02
    a, b = original.update(t, 0.0, 0.1, 1.0, False, np.zeros(6), 0.0), fresh.update(t, 0.0, 0.1, 1.0, False, np.zeros(6), 0.0)
    assert b.desired_heading == a.desired_heading < 1.0 and b.heading_error == a.heading_error
    np.testing.assert_array_equal(b.position, a.position)
    # what the restart did before: psi_d at the command at once, the filter from the raw error
    cold = GaitPlanner(p)
    cold.network.set_state(np.column_stack([out.u, out.v]), out.cycle)
    cold.was_stance, cold.held_support, cold.last_t = out.stance.copy(), out.support_angle.copy(), out.t
    c = cold.update(t, 0.0, 0.1, 1.0, False, np.zeros(6), 0.0)
    assert c.desired_heading == 1.0 and abs(c.heading_error - a.heading_error) > 0.3


@pytest.mark.parametrize(("edit", "key"), [
    (lambda d: d.pop("u"), "u"),
    (lambda d: d.__setitem__("v", [0.0] * 5), "v"),
    (lambda d: d.__setitem__("position", [float("nan")] * 6), "position"),
    (lambda d: d.__setitem__("stance", [1] * 6), "stance"),
    (lambda d: d.__setitem__("cycle", [-1] * 6), "cycle"),
    (lambda d: d.__setitem__("stamp_ns", 1.5), "stamp_ns"),
    (lambda d: d.__setitem__("desired_yaw", "north"), "desired_yaw"),
    (lambda d: d.pop("heading_error"), "heading_error"),
    (lambda d: d.__setitem__("desired_heading", 7.0), "desired_heading"),
])
def test_bad_resume_files_name_the_key(tmp_path: Path, edit, key: str) -> None:
    out = _planner_after(3).update(0.06, 0.0, 0.0, 0.0, False, np.zeros(6), 0.0)
    path = tmp_path / "r.yaml"
    resume.write(path, 60_000_000, 0.0, _values(out))
    doc = yaml.safe_load(path.read_text())
    edit(doc)
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(ResumeError) as err:
        resume.load(path)
    assert err.value.key == key and str(path) in str(err.value)


def test_missing_and_broken_resume_files(tmp_path: Path) -> None:
    with pytest.raises(ResumeError, match="no such file"):
        resume.load(tmp_path / "none.yaml")
    (tmp_path / "b.yaml").write_text("u: [1, 2\n")
    with pytest.raises(ResumeError, match="not valid YAML"):
        resume.load(tmp_path / "b.yaml")


def test_the_mode_switcher_resumes_on_its_wall(tmp_path: Path) -> None:
    from huhr_core.mode import CLIMB, TRANSITION, ModeSwitcher

    pitches = load_scenario("paper").pitches
    path = tmp_path / "mode.yaml"
    resume.write_mode(path, 12_000_000_000, CLIMB, 1, [pitches[1]] * 6)
    switcher = ModeSwitcher(load_params(), pitches)
    switcher.resume(*resume.load_mode(path))
    out = switcher.update(12.02, pitches[1] - 0.01, None)
    assert out.mode == CLIMB and out.wall_index == 1 and np.all(out.leg_wall_pitch == pitches[1])  # not back on the floor
    with pytest.raises(ValueError, match="does not fit"):
        switcher.resume(TRANSITION, 2, [pitches[1]] * 6)  # a transition beyond the last plane
    with pytest.raises(ValueError, match="planes' pitches"):
        switcher.resume(CLIMB, 1, [0.3] * 6)
    path.write_text("mode: 0\nwall_index: -1\nleg_wall_pitch: [0, 0, 0, 0, 0, 0]\n")
    with pytest.raises(ResumeError) as err:
        resume.load_mode(path)
    assert err.value.key == "wall_index"
