"""``huhr replay`` on the golden bags (bags/golden/): fresh controller nodes, fed the recorded
sensors step by step, publish exactly what the recorded run's nodes published, bit for bit: as
processes over DDS, and (``--in-process``) in the replay's own process without DDS.

A changed gain is caught: with hip_motor.kp 10 % higher the replay exits 1 and names
hip_efforts.effort, while the outputs upstream of the PD (gait_mode, cpg_state, hip_targets) stay
exactly equal, since the replay is open loop (the sensors come from the bag). A missing or
damaged bag is a user mistake: exit 2 and one line naming the file, no traceback.

After an intended behaviour change: ``make golden`` (``huhr golden regenerate``), then commit.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from huhr_bringup.bagdata import OUTPUTS, read_run
from huhr_bringup.golden import BUDGET_BYTES, bag_bytes
from huhr_ros.testing import ros_test_env

GOLDEN = Path(__file__).resolve().parents[1] / "bags" / "golden"
NAMES = sorted(d.name for d in GOLDEN.iterdir() if (d / "scenario.yaml").is_file()) if GOLDEN.is_dir() else []
REPLAY_TIMEOUT = 240.0


def _huhr(*args: str, timeout: float = REPLAY_TIMEOUT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "huhr_bringup.cli", *args], env=ros_test_env(), capture_output=True, text=True,
                          timeout=timeout)


def _modes(name: str) -> list[tuple[int, int]]:
    from rclpy.serialization import deserialize_message

    from huhr_msgs.msg import GaitMode

    run = read_run(GOLDEN / name)
    return [(m.mode, m.wall_index) for m in (deserialize_message(run.stepped["gait_mode"][s], GaitMode) for s in run.steps)]


def test_the_golden_set_is_the_floor_the_transition_the_climb_and_a_yaw_step() -> None:
    assert NAMES == ["climb", "floor", "transition", "yaw_step"]
    sizes = {n: bag_bytes(GOLDEN / n / "bag") for n in NAMES}
    total = sum(sizes.values())
    print("\ngolden bags: " + ", ".join(f"{n} {b / 1e6:.2f} MB" for n, b in sizes.items()) + f"; total {total / 1e6:.2f} MB")
    assert total < BUDGET_BYTES
    floor, transition, climb = _modes("floor"), _modes("transition"), _modes("climb")
    assert all(m == (0, 0) for m in floor)  # CLIMB on plane 0: walking on the floor throughout
    assert (1, 1) in transition  # TRANSITION toward plane 1, the wall
    assert (0, 0) in climb and climb[-1] == (0, 1)  # from the floor to climbing the wall
    run = read_run(GOLDEN / "yaw_step")
    assert [topic for _, topic, _ in run.operator] == ["desired_yaw"]  # one operator command, at its step
    log_time = run.operator[0][0]
    assert log_time in run.stepped["imu"] and 10.0 <= log_time / 1e9 <= 11.0


MODES = {"processes": (), "in_process": ("--in-process",)}
"""The nodes as processes over DDS (the default), and in the replay's process without DDS."""


@pytest.mark.parametrize("mode", sorted(MODES))
@pytest.mark.parametrize("name", NAMES)
def test_a_golden_bag_replays_bit_for_bit(name: str, mode: str, tmp_path: Path) -> None:
    proc = _huhr("replay", str(GOLDEN / name), "--out", str(tmp_path), *MODES[mode])
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    summary = json.loads((tmp_path / "replay.json").read_text())
    print(f"\n{name} ({mode}): {summary['steps']} steps, {summary['sim_s']:.2f} s of sim in {summary['wall_s']:.1f} s "
          f"({summary['speed']:.2f}x real time)")
    assert summary["ok"] and summary["tolerance"] == 0.0 and summary["in_process"] == (mode == "in_process")
    assert set(summary["topics"]) == set(OUTPUTS)
    for topic, t in summary["topics"].items():
        assert t["expected"] == t["actual"] == summary["steps"], topic  # one message per step, none lost or extra
        assert t["max_abs"] and all(v == 0.0 for v in t["max_abs"].values()), (topic, t["max_abs"])
    assert "max |diff|" in proc.stdout and "bit for bit" in proc.stdout


@pytest.mark.parametrize("mode", sorted(MODES))
def test_a_perturbed_gain_fails_the_replay_and_names_the_field(mode: str, tmp_path: Path) -> None:
    from huhr_core.params import load_params

    motor = load_params().hip_motor
    proc = _huhr("replay", str(GOLDEN / "floor"), "--set", f"hip_motor.kp={motor.kp * 1.1!r}", "--out", str(tmp_path), *MODES[mode])
    assert proc.returncode == 1, proc.stdout[-4000:] + proc.stderr[-4000:]
    assert "hip_efforts.effort" in proc.stderr and "Traceback" not in proc.stderr
    topics = json.loads((tmp_path / "replay.json").read_text())["topics"]
    effort = topics["hip_efforts"]["max_abs"]["effort"]
    # tau = kp e + ...: 10 % more kp changes tau by 0.1 kp |e|, |e| <= pi, within the clamp
    assert 0.0 < effort <= min(0.1 * motor.kp * math.pi, 2 * motor.effort_limit) + 1e-9
    for upstream in ("gait_mode", "cpg_state", "hip_targets"):  # open loop: the sensors are the bag's
        assert all(v == 0.0 for v in topics[upstream]["max_abs"].values()), (upstream, topics[upstream])


def _one_line_error(proc: subprocess.CompletedProcess, *names: str) -> None:
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert all(n in lines[0] for n in names), lines[0]


def test_a_missing_bag_is_one_line_and_exit_2(tmp_path: Path) -> None:
    _one_line_error(_huhr("replay", str(tmp_path / "no_such_bag"), timeout=60), "no_such_bag")


def test_a_damaged_bag_is_one_line_naming_the_file_and_exit_2(tmp_path: Path) -> None:
    bag = tmp_path / "damaged"
    shutil.copytree(GOLDEN / "floor", bag)
    mcap = next((bag / "bag").glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])  # cut mid-chunk, as a full disk would
    _one_line_error(_huhr("replay", str(bag), timeout=60), mcap.name)
    mcap.write_bytes(b"not an mcap file at all" * 10)
    _one_line_error(_huhr("replay", str(bag), timeout=60), mcap.name)


def test_a_bag_without_its_scenario_asks_for_one(tmp_path: Path) -> None:
    shutil.copytree(GOLDEN / "floor" / "bag", tmp_path / "bag")
    _one_line_error(_huhr("replay", str(tmp_path / "bag"), timeout=60), "scenario.yaml", "--scenario")


def test_a_bad_override_is_one_line_and_exit_2() -> None:
    _one_line_error(_huhr("replay", str(GOLDEN / "floor"), "--set", "hip_motor.kp=-1.0", timeout=60), "hip_motor.kp")
    _one_line_error(_huhr("replay", str(GOLDEN / "floor"), "--set", "hip_motor.kpp=1.0", timeout=60), "hip_motor.kpp")


def test_the_steps_include_dropout_ticks_and_what_each_step_waits_for(tmp_path: Path) -> None:
    """RunBag.steps and replay.due_outputs on a run whose IMU is missing at one tick: the tick is
    a step; it waits only for the outputs the bag has at it; a step with an IMU waits for all."""
    from huhr_bringup.bagdata import RunBag
    from huhr_bringup.replay import due_outputs

    run = RunBag(path=tmp_path, run_dir=None, namespace="/huhr")
    run.stepped = {"imu": {0: b"", 2: b"", 3: b""}, "hip_efforts": {1: b"", 2: b""}, "thrust": {2: b""}}
    run.clock = {0: b"", 1: b"", 2: b"", 3: b"", 4: b""}  # 4: after the last IMU, not a step
    outputs = ["hip_efforts", "thrust"]
    assert run.steps == [0, 1, 2, 3] and not run.sensed(1) and run.sensed(3)
    assert due_outputs(run, 1, outputs) == ["hip_efforts"]  # a dropout tick: what the bag has
    assert due_outputs(run, 2, outputs) == outputs
    assert due_outputs(run, 3, outputs) == outputs  # sensed, nothing recorded: every output is due
    run.stepped["hip_efforts"].pop(1)
    assert due_outputs(run, 1, outputs) == []  # a dropout tick with nothing recorded waits for nothing
