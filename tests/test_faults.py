"""System tests: faults during a climb, on the full multi-process stack (`huhr run`).

- sensor_dropout: the IMU is silent for 2 s mid-climb. The nodes go to their safe states (gait
  frozen, hip targets held, adhesion thrust held, ERROR on /diagnostics); the robot stays on the
  wall, then climbs on. Later the hip encoders are silent for 1 s: the hip PD stops, the driver
  (the bridge) holds the legs, the allocator holds the thrust, and the robot again stays, then
  climbs on.
- node_crashes: SIGKILL to the allocator, the mode switcher, the cpg node, then the recorder.
  The supervisor restarts each; the allocator is back within 1 s of sim time; the mode switcher
  resumes on the wall; the cpg node resumes from the last cpg_state with no jump in hip_targets;
  the recorder's bag up to the kill recovers with `huhr bag recover`; the robot does not fall
  and the run completes.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from huhr_bringup.run import FAULT_STEP_WALL
from huhr_core import resume
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_ros.testing import PERIOD_NS

ERROR = 2
RESUME_STEP_BOUND = 0.35
"""rad: the largest change of any hip target per 20 ms step in the first second after a cpg restart (docs/faults.md)."""


def _huhr(*args: str, timeout: float) -> subprocess.CompletedProcess:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.run([sys.executable, "-m", "huhr_bringup.cli", *args], capture_output=True, text=True, timeout=timeout, env=env)


def _run(tmp_path_factory, scenario: str) -> Path:
    out = tmp_path_factory.mktemp(scenario) / "run"
    proc = _huhr("run", "--scenario", scenario, "--out", str(out), "--no-report", timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out


def _height(run: dict, t: float) -> float:
    """Height up the vertical wall (world z, ground truth) at sim time t."""
    i = int(np.searchsorted(run["t"], t))
    return float(run["position"][min(i, len(run["t"]) - 1), 2])


def _read(bag: Path, topics: tuple[str, ...]) -> dict[str, list]:
    from rosbags.highlevel import AnyReader

    out: dict[str, list] = {t: [] for t in topics}
    with AnyReader([bag]) as reader:
        cons = [c for c in reader.connections if c.topic in topics]
        for c, _, raw in reader.messages(connections=cons):
            out[c.topic].append(reader.deserialize(raw, c.msgtype))
    return out


def _stamp(m) -> int:
    return m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec


@pytest.fixture(scope="module")
def dropout(tmp_path_factory) -> Path:
    return _run(tmp_path_factory, "sensor_dropout")


@pytest.fixture(scope="module")
def crashes(tmp_path_factory) -> Path:
    return _run(tmp_path_factory, "node_crashes")


def test_imu_dropout_freezes_holds_the_wall_and_climbs_on(dropout: Path) -> None:
    fault = load_scenario("sensor_dropout").faults[0]
    assert fault.target == "imu"
    start, end = fault.at, fault.at + fault.duration
    kpis = json.loads((dropout / "kpis.json").read_text())
    assert kpis["fell_off"] is False
    run = dict(np.load(dropout / "run.npz"))
    before, during_end, final = _height(run, start), _height(run, end), _height(run, run["t"][-1])
    assert before > 0.3, "the dropout must come mid-climb"
    assert abs(during_end - before) < 0.05, (before, during_end)  # frozen: held on the wall, it neither climbs nor slides
    assert final - during_end > 0.3, (during_end, final)  # and it climbs on

    msgs = _read(dropout / "bag", ("/huhr/hip_targets", "/huhr/imu", "/diagnostics"))
    assert not [m for m in msgs["/huhr/imu"] if start <= _stamp(m) / 1e9 < end - 1e-9]  # the bridge really dropped it
    stamps = [_stamp(m) for m in msgs["/huhr/hip_targets"]]
    assert len(stamps) == len(set(stamps)), "one hip_targets per stamp"
    targets = {_stamp(m): m for m in msgs["/huhr/hip_targets"]}
    timeout = load_params().safety.watchdog_timeout  # the first step judged silent: the last imu is older than this
    frozen = [targets[s] for s in sorted(targets) if start + timeout - 1e-9 <= s / 1e9 < end]
    assert len(frozen) == round((fault.duration - timeout) * 1e9 / PERIOD_NS)  # a target at every step of the silence
    first = np.asarray(frozen[0].position)
    assert all(np.array_equal(np.asarray(m.position), first) and not np.any(m.velocity) for m in frozen)
    levels = {}
    for m in msgs["/diagnostics"]:
        for s in m.status:
            if s.name in ("/huhr/cpg", "/huhr/allocator", "/huhr/hip_pd"):
                values = {kv.key: kv.value for kv in s.values}
                levels.setdefault(s.name, []).append((s.level, values.get("safe_state")))
    assert (ERROR, "true") in levels["/huhr/cpg"] and (ERROR, "true") in levels["/huhr/allocator"]
    assert levels["/huhr/cpg"][-1][1] == "false"  # and back to normal operation


@pytest.mark.parametrize("mode", [(), ("--in-process",)], ids=["processes", "in_process"])
def test_the_dropout_bag_replays_bit_for_bit_on_the_machine_that_recorded_it(dropout: Path, mode: tuple[str, ...],
                                                                             tmp_path: Path) -> None:
    """CI on a fault bag, recorded and replayed here (so --exact holds): the IMU dropout's steps
    have /clock ticks and no IMU; the replay sends the ticks too, so the nodes' watchdogs trip at
    the same steps and every safe output comes back. Where a sensor comes back, the bridge and the
    replay both wait for its acknowledgement before the next tick (huhr_core.silence), so the step
    after it is decided the same way in the run and in the replay, whatever DDS's timing."""
    proc = _huhr("replay", str(dropout), "--out", str(tmp_path), "--exact", *mode, timeout=300)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    summary = json.loads((tmp_path / "replay.json").read_text())
    assert summary["ok"] and summary["comparison"] == "exact" and summary["timeouts_s"] == []
    assert summary["steps"] == round(load_scenario("sensor_dropout").duration * 1e9 / PERIOD_NS) + 1  # the ticks of the dropout too
    hip = summary["topics"]["hip_targets"]
    assert hip["expected"] == hip["actual"] >= summary["steps"] - round(load_params().safety.watchdog_timeout * 1e9 / PERIOD_NS)
    assert "bit for bit" in proc.stdout


def test_encoder_dropout_the_driver_holds_the_legs_and_the_robot_climbs_on(dropout: Path) -> None:
    fault = load_scenario("sensor_dropout").faults[1]
    assert fault.target == "joint_states"
    start, end = fault.at, fault.at + fault.duration
    run = dict(np.load(dropout / "run.npz"))
    assert abs(_height(run, end) - _height(run, start)) < 0.05
    assert _height(run, run["t"][-1]) - _height(run, end) > 0.15
    msgs = _read(dropout / "bag", ("/huhr/hip_efforts", "/huhr/thrust", "/diagnostics"))
    efforts = [_stamp(m) / 1e9 for m in msgs["/huhr/hip_efforts"]]
    assert not [t for t in efforts if start + 1e-9 < t < end - 1e-9]  # no encoders: no PD
    held_thrust = [np.asarray(m.thrust) for m in msgs["/huhr/thrust"] if start + 0.15 <= _stamp(m) / 1e9 < end]
    assert len(held_thrust) >= 40 and all(np.array_equal(x, held_thrust[0]) for x in held_thrust)  # the allocator holds it
    bridge = [{kv.key: kv.value for kv in s.values} for m in msgs["/diagnostics"] for s in m.status if s.name == "/huhr/sim_bridge"]
    held = [v for v in bridge if v.get("legs_held") == "true"]
    assert held and all(v["thrust_held"] == "false" for v in held)  # the driver holds the legs; the thrust keeps coming
    assert int(bridge[-1]["legs_held_steps"]) >= round((fault.duration - 0.15) * 1e9 / PERIOD_NS)
    assert bridge[-1]["legs_held"] == "false"


def test_killed_allocator_is_back_within_a_second_and_the_robot_holds(crashes: Path) -> None:
    faults = json.loads((crashes / "faults.json").read_text())
    assert [k["process"] for k in faults["killed"]] == ["allocator", "mode_switcher", "cpg", "recorder"]
    restarts = {r["process"]: r for r in faults["restarts"]}
    assert set(restarts) == {"allocator", "mode_switcher", "cpg", "recorder"} and faults["still_down"] == []
    alloc = restarts["allocator"]
    assert alloc["killed_by_scenario"] and alloc["status"] == -9 and alloc["attempt"] == 1
    assert 0 < alloc["sim_to_back_s"] <= 1.0, alloc
    run = dict(np.load(crashes / "run.npz"))
    kpis = json.loads((crashes / "kpis.json").read_text())
    assert kpis["fell_off"] is False
    died, back = alloc["died_at"], alloc["back_at"]
    assert _height(run, died) > 0.3, "the kill must come mid-climb"
    assert _height(run, back) > _height(run, died) - 0.03  # it did not slide down while the allocator was away
    assert _height(run, run["t"][-1]) > _height(run, restarts["cpg"]["back_at"]) + 0.3  # climbing on after both restarts
    assert (crashes / "logs" / "allocator.1.log").is_file() and (crashes / "logs" / "cpg.1.log").is_file()


def test_killed_mode_switcher_resumes_on_the_wall(crashes: Path) -> None:
    restart = {r["process"]: r for r in json.loads((crashes / "faults.json").read_text())["restarts"]}["mode_switcher"]
    assert 0 < restart["sim_to_back_s"] <= 1.0, restart
    run = dict(np.load(crashes / "run.npz"))
    before = run["wall_index"][run["t"] < restart["died_at"]]
    after = run["wall_index"][run["t"] >= restart["back_at"]]
    assert before[-1] == 1 and len(after) > 100 and np.all(after == 1)  # still on the wall, not back on the floor
    assert np.all(run["mode"][run["t"] >= restart["back_at"]] == 0)  # climbing (CLIMB = 0)


def test_killed_cpg_resumes_its_oscillators_without_a_jump(crashes: Path, tmp_path: Path) -> None:
    cpg = {r["process"]: r for r in json.loads((crashes / "faults.json").read_text())["restarts"]}["cpg"]
    assert cpg["sim_to_back_s"] <= 2.0, cpg
    # the supervisor's own record of every step (the recorder, killed later, may lag behind)
    run = dict(np.load(crashes / "run.npz"))
    pos = {round(t * 1e9): q for t, q in zip(run["t"], run["q_desired"])}
    stamps = sorted(pos)
    died_ns, back_ns = round(cpg["died_at"] * 1e9), round(cpg["back_at"] * 1e9)
    last_before = max(s for s in stamps if s <= died_ns)
    first_after = min(s for s in stamps if s > died_ns)
    # Nothing of the killed process is stamped after died_at (the bridge's step when huhr run found it
    # dead), and huhr run has the restart back at the first step after it that it received whole:
    # the first of run.npz. In between the cpg was down, or its restart not yet heard.
    assert first_after == back_ns
    # The bound at the restart: no jump at all from the last targets it published (what huhr run saved
    # for the resume). run.npz keeps only steps every topic completed: SIGKILL can land between a
    # publish's deliveries, so the last published step may miss downstream outputs, one step later.
    saved = resume.load(crashes / "logs" / "cpg_resume.1.yaml")
    assert saved.stamp_ns in (last_before, last_before + PERIOD_NS), (saved.stamp_ns, last_before)
    np.testing.assert_array_equal(pos[first_after], saved.values["position"])
    assert np.abs(pos[first_after] - pos[last_before]).max() <= RESUME_STEP_BOUND
    climbing = [s for s in stamps if 5e9 <= s < last_before]
    normal = max(np.abs(pos[b] - pos[a]).max() for a, b in zip(climbing, climbing[1:]) if b - a == PERIOD_NS)
    after = [s for s in stamps if s >= first_after][:50]
    largest = max(np.abs(pos[b] - pos[a]).max() for a, b in zip(after, after[1:]) if b - a == PERIOD_NS)
    # then it moves as the gait does: within the documented bound (docs/faults.md), which lies above the climbing gait's own steps
    assert 0 < largest <= RESUME_STEP_BOUND and normal < RESUME_STEP_BOUND, (largest, normal)
    stance = run["stance"]
    i, j = stamps.index(last_before), stamps.index(first_after)
    np.testing.assert_array_equal(stance[j], stance[i])  # re-synchronised: the same legs in stance


def test_killed_recorder_bag_recovers_and_recording_goes_on(crashes: Path, tmp_path: Path) -> None:
    from huhr_bag.doctor import doctor

    killed_at = {k["process"]: k["sim_time"] for k in json.loads((crashes / "faults.json").read_text())["killed"]}["recorder"]
    status, lines = doctor(crashes / "bag")
    assert status == 1, lines  # killed: not finalized
    recovered = tmp_path / "recovered"
    assert _huhr("bag", "recover", str(crashes / "bag"), "--out", str(recovered), timeout=120).returncode == 0
    assert doctor(recovered)[0] == 0
    imu = [_stamp(m) / 1e9 for m in _read(recovered, ("/huhr/imu",))["/huhr/imu"]]  # the bridge's: one every step
    steps = np.round(np.asarray(imu) / (PERIOD_NS / 1e9)).astype(int)
    assert imu[0] == 0.0 and np.array_equal(steps, np.arange(len(steps)))  # every step from 0 on, no gap
    # up to the kill, less what it had not written yet: its last chunk (<= 1 s) and its backlog on a loaded machine
    assert killed_at - 5.0 <= max(imu) <= killed_at + 0.1, (max(imu), killed_at)
    later = [_stamp(m) / 1e9 for m in _read(crashes / "bag.1", ("/huhr/thrust",))["/huhr/thrust"]]
    end = load_scenario("node_crashes").duration
    assert later and min(later) > killed_at and max(later) >= end - 0.1  # the restarted recorder took over to the end
    # The bridge was paced while it was away (one step per FAULT_STEP_WALL wall seconds, from the kill
    # until it had recorded thrust): the gap is a few steps per wall second of the restart, however
    # slow the machine. (A bound in sim seconds held on an idle machine and failed on a loaded one.)
    restart = next(e for e in json.loads((crashes / "faults.json").read_text())["restarts"] if e["process"] == "recorder")
    period = PERIOD_NS / 1e9
    assert killed_at < min(later) <= restart["back_at"] + period, (min(later), restart)
    paced_steps = restart["wall_to_back_s"] / FAULT_STEP_WALL
    assert (min(later) - killed_at) / period <= paced_steps + 10, (min(later), killed_at, restart)
    # the robot is unaffected: from before the kill to the end, every step has every output
    run = dict(np.load(crashes / "run.npz"))
    t = run["t"][run["t"] >= killed_at - 1.0]
    assert np.allclose(np.diff(t), PERIOD_NS / 1e9) and t[-1] >= end - 0.02
