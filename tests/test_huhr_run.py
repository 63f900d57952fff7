"""`huhr run`: the supervisor starts the bridge, the four nodes and the recorder as processes,
runs a scenario to its end in lockstep, and writes kpis.json, the logs and a lossless bag. Bad
input never starts anything."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

SCENARIO = """\
name: run_smoke
planes:
  - {pitch_deg: 0, mu: 0.6}
  - {pitch_deg: 90, distance: 1.2, mu: 0.6}
start: {yaw: 0.0}
desired_yaw: 0.0
duration: 16.0
expect: {transition_duration_s: 10.0, climb_height_m: 0.3}
"""


def _huhr(*args: str, timeout: float) -> subprocess.CompletedProcess:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.run([sys.executable, "-m", "huhr_bringup.cli", *args], capture_output=True, text=True, timeout=timeout, env=env)


def test_huhr_run_closes_the_loop_and_writes_kpis(tmp_path: Path) -> None:
    scenario = tmp_path / "run_smoke.yaml"
    scenario.write_text(SCENARIO)
    out = tmp_path / "run"
    proc = _huhr("run", "--scenario", str(scenario), "--out", str(out), timeout=240)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    kpis = json.loads((out / "kpis.json").read_text())
    assert kpis["success"] is True, kpis["failures"]
    assert kpis["steps_evaluated"] >= 790  # 16 s of 20 ms steps, each joined across all topics
    assert 3.0 < kpis["transition_start_s"] < 12.0
    assert kpis["climb_height_m"] >= 0.3 and kpis["fell_off"] is False
    for name in ("sim_bridge", "mode_switcher", "cpg", "hip_pd", "allocator"):
        assert (out / "logs" / f"{name}.log").is_file()
    assert (out / "fig14_yaw_pitch.png").is_file()
    # the recording is lossless: every step of every stepped topic, 0 .. 16 s
    from rosbags.highlevel import AnyReader

    with AnyReader([out / "bag"]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    from huhr_core.params import load_params

    steps = round(16.0 / load_params().control.period) + 1
    for topic in ("imu", "joint_states", "wall_distance", "gait_mode", "cpg_state", "hip_targets", "hip_efforts", "thrust"):
        assert counts[f"/huhr/{topic}"] == steps, (topic, counts)
    # ... and its 3-D scene (huhr_bag.scene; tests/test_scene.py checks it against the MJCF): a pose per ground
    # truth message, the legs per joint reading, an arrow set per thrust command, the static ones once
    assert counts["/tf"] == counts["/huhr/sim/ground_truth"] + counts["/huhr/joint_states"] and counts["/tf"] >= 2 * steps
    assert counts["/huhr/thrust_markers"] == counts["/huhr/thrust"]
    assert [counts[t] for t in ("/tf_static", "/robot_description", "/huhr/planes")] == [1, 1, 1]
    from huhr_bag.doctor import doctor

    status, lines = doctor(out / "bag")  # finalized on SIGINT: summary, index, metadata.yaml all agree
    assert status == 0, lines
    report = (out / "report" / "report.md").read_text()  # huhr run ends with huhr report
    assert f"(`climb_height_m`) | {kpis['climb_height_m']:.3f} m |" in report
    assert (out / "report" / "snapshot_wall.png").stat().st_size > 5000


def test_huhr_run_refuses_a_bad_scenario_before_starting_anything(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("planes: [{pitch_deg: 0, mu: -1}]\nduration: 5\n")
    proc = _huhr("run", "--scenario", str(bad), "--out", str(tmp_path / "out"), timeout=60)
    assert proc.returncode == 2
    assert "planes[0].mu" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "out").exists()


def test_two_runs_of_one_scenario_on_one_machine_write_identical_kpis(tmp_path: Path) -> None:
    """Determinism: the nodes compute from stamped inputs only, so two runs of a scenario give the
    same kpis.json byte for byte (wall time and real-time factor live in timing.json)."""
    scenario = tmp_path / "run_twice.yaml"
    scenario.write_text(SCENARIO.replace("duration: 16.0", "duration: 6.0").replace("name: run_smoke", "name: run_twice")
                        .replace("expect: {transition_duration_s: 10.0, climb_height_m: 0.3}", ""))
    texts = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        proc = _huhr("run", "--scenario", str(scenario), "--out", str(out), "--no-record", "--no-report", timeout=180)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        texts.append((out / "kpis.json").read_text())
        timing = json.loads((out / "timing.json").read_text())
        assert timing["real_time_factor"] > 0 and timing["wall_time_s"] > 0
    assert texts[0] == texts[1]
    kpis = json.loads(texts[0])
    assert kpis["steps_evaluated"] >= 290 and "wall_time_s" not in kpis
