"""``huhr replay`` on the golden bags (bags/golden/): fresh controller nodes, fed the recorded
sensors step by step, publish what the recorded run's nodes published, within the portable
bounds of huhr_eval.compare, on this machine's CPU and on an emulated older one: as processes
over DDS, and (``--in-process``) in the replay's own process without DDS. The discrete fields
(flags, modes, indices, counts) are equal exactly. Bit for bit (``--exact``) is a claim about the
machine that recorded a bag: a bag recorded here under another set of CPU features replays under
this one within the bounds, and bit for bit under its own.

A changed gain is caught: with hip_motor.kp 10 % higher the replay exits 1 and names
hip_efforts.effort, at a million times its bound, while the outputs upstream of the PD stay
within theirs (the replay is open loop: the sensors come from the bag). A decision flipped
within rounding noise is named on the first line. A missing or damaged bag is a user mistake:
exit 2 and one line naming the file, no traceback.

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

from huhr_bag.reader import OUTPUTS, read_run
from huhr_eval.golden import BUDGET_BYTES, bag_bytes
from huhr_ros.testing import older_cpu_env, other_cpu_env, ros_test_env

GOLDEN = Path(__file__).resolve().parents[1] / "bags" / "golden"
NAMES = sorted(d.name for d in GOLDEN.iterdir() if (d / "scenario.yaml").is_file()) if GOLDEN.is_dir() else []
REPLAY_TIMEOUT = 240.0


def _huhr(*args: str, timeout: float = REPLAY_TIMEOUT, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "huhr_bringup.cli", *args], env=env or ros_test_env(), capture_output=True,
                          text=True, timeout=timeout)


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
CPUS = {"native": ros_test_env, "older_cpu": older_cpu_env}
"""This machine's CPU features, and an emulated older CPU (numpy on its baseline, OpenBLAS one
generation down): the golden bags were recorded on some machine and must replay on any."""


def _fields(summary: dict) -> list[tuple[str, str, str, float, float]]:
    return [(topic, name, t["kind"][name], t["max_abs"][name], t["bound"][name])
            for topic, t in summary["topics"].items() for name in t["max_abs"]]


CASES = [("processes", "native"), ("in_process", "native"), ("in_process", "older_cpu")]
"""The transport (DDS or none) and the CPU features, each against the other's default: the node
classes and their arithmetic are the same in both modes, so the emulated older CPU, which only
changes the arithmetic's last bits, runs in process, and DDS runs on this machine's features."""


@pytest.mark.parametrize(("mode", "cpu"), CASES, ids=[f"{m}-{c}" for m, c in CASES])
@pytest.mark.parametrize("name", NAMES)
def test_a_golden_bag_replays_within_the_portable_bounds(name: str, mode: str, cpu: str, tmp_path: Path) -> None:
    proc = _huhr("replay", str(GOLDEN / name), "--out", str(tmp_path), *MODES[mode], env=CPUS[cpu]())
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    summary = json.loads((tmp_path / "replay.json").read_text())
    fields = _fields(summary)
    worst = max((d / b for _, _, _, d, b in fields if b > 0), default=0.0)
    print(f"\n{name} ({mode}, {cpu}): {summary['steps']} steps, {summary['sim_s']:.2f} s of sim in {summary['wall_s']:.1f} s "
          f"({summary['speed']:.2f}x real time); the largest difference is {worst:.2g} of its bound")
    assert summary["ok"] and summary["comparison"] == "portable" and summary["in_process"] == (mode == "in_process")
    assert summary["tolerance"] == {"atol": 1e-9, "rtol": 1e-9, "exact": False}
    assert set(summary["topics"]) == set(OUTPUTS)
    for topic, t in summary["topics"].items():
        assert t["expected"] == t["actual"] == summary["steps"], topic  # one message per step, none lost or extra
        assert not t["beyond"], (topic, t["beyond"])
    assert all(d == 0.0 for _, _, kind, d, _ in fields if kind == "discrete")  # flags, modes, indices: exact anywhere
    assert all(d <= b for _, _, _, d, b in fields)
    assert worst < 1e-2  # the drift between CPUs is far inside the bounds (measured: below 1e-3 of them)
    assert "comparison: portable" in proc.stdout and "within the portable bounds" in proc.stdout


@pytest.mark.parametrize("mode", sorted(MODES))
def test_a_perturbed_gain_is_caught_far_beyond_the_bounds_and_noise_is_not_reported(mode: str, tmp_path: Path) -> None:
    """Under an older CPU the upstream outputs differ in their last bits; the changed gain moves
    hip_efforts (and the thrust, which depends on it) by orders of magnitude more than their
    bounds, and only those fields are reported."""
    from huhr_core.params import load_params

    motor = load_params().hip_motor
    proc = _huhr("replay", str(GOLDEN / "floor"), "--set", f"hip_motor.kp={motor.kp * 1.1!r}", "--out", str(tmp_path), *MODES[mode],
                 env=older_cpu_env())
    assert proc.returncode == 1, proc.stdout[-4000:] + proc.stderr[-4000:]
    assert "Traceback" not in proc.stderr
    summary = json.loads((tmp_path / "replay.json").read_text())
    topics = summary["topics"]
    assert summary["first_difference"].startswith("first difference: hip_efforts.effort")
    first = [line for line in proc.stdout.splitlines() if line.startswith("replay:")][0]
    assert first == f"replay: {summary['first_difference']}"  # the first line of the verdict names it
    effort, bound = topics["hip_efforts"]["max_abs"]["effort"], topics["hip_efforts"]["bound"]["effort"]
    # tau = kp e + ...: 10 % more kp changes tau by 0.1 kp |e|, |e| <= pi, within the clamp
    assert 1e6 * bound < effort <= min(0.1 * motor.kp * math.pi, 2 * motor.effort_limit) + 1e-9
    assert topics["hip_efforts"]["beyond"] == ["effort"]
    assert set(topics["thrust"]["beyond"]) <= {"thrust", "saturated", *(f"{w}.{a}.{x}" for w in ("requested", "unallocated")
                                                                         for a in ("force", "torque") for x in "xyz")}
    for upstream in ("gait_mode", "cpg_state", "hip_targets"):  # open loop: the sensors are the bag's
        assert topics[upstream]["beyond"] == [], (upstream, topics[upstream])
        assert all(v <= topics[upstream]["bound"][k] for k, v in topics[upstream]["max_abs"].items())
    assert "cpg_state" not in proc.stderr and "hip_efforts.effort" in proc.stderr


def test_a_decision_flipped_within_noise_is_named_on_the_first_line(tmp_path: Path) -> None:
    """c2 of (21) comes closest to vartheta once in yaw_step, on the wall, where c2 only reports.
    With vartheta moved to a few ULP on the other side of that step's |theta - theta_bar|, c2
    flips there and nowhere else (every other step lies farther from vartheta), as a CPU's last
    bits could flip it: the replay's first line names the decision, the step and its margin,
    instead of a table of differences."""
    from huhr_core.params import load_params
    from huhr_core.scenario import load_scenario
    from huhr_eval.edges import Edges

    scenario = load_scenario(str(GOLDEN / "yaw_step" / "scenario.yaml"))
    c2 = [e for e in Edges(read_run(GOLDEN / "yaw_step"), load_params(), scenario.pitches).closest() if e.decision.startswith("c2")][0]
    assert c2.margin > 1e-6 and c2.t_ns > 10 * 10**9  # well clear of rounding, on the wall
    vartheta = c2.value - 3e-15 if c2.value < c2.threshold else c2.value + 3e-15
    proc = _huhr("replay", str(GOLDEN / "yaw_step"), "--in-process", "--set", f"switching.pitch_threshold={vartheta!r}",
                 "--out", str(tmp_path))
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stdout[-4000:] + proc.stderr[-4000:]
    verdict = [line for line in proc.stdout.splitlines() if line.startswith("replay:")]
    assert verdict[0].startswith(f"replay: c2 of (21) flipped at t = {c2.t_ns / 1e9:.2f} s (gait_mode.c2)"), verdict
    margin = float(verdict[0].split("its input was ")[1].split(" ")[0])
    assert 1e-15 < margin < 1e-14 and "rounding noise" in verdict[0]
    summary = json.loads((tmp_path / "replay.json").read_text())
    beyond = {topic: t["beyond"] for topic, t in summary["topics"].items() if t["beyond"]}
    assert beyond == {"gait_mode": ["c2"]}  # on the wall c2 only reports: nothing else follows from it


def test_every_golden_bag_stays_clear_of_the_edges_of_its_decisions() -> None:
    """``huhr golden list`` prints each bag's closest decision edge; none lies within reach of
    rounding (a bag that did would replay differently on some CPU)."""
    proc = _huhr("golden", "list", "--dir", str(GOLDEN), timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = [line for line in proc.stdout.splitlines() if "closest edge:" in line]
    assert [line.split()[0] for line in lines] == NAMES
    for line in lines:
        margin = float(line.split("closest edge: ")[1].split()[0])
        assert margin > 1e-9 and "ROUNDING NOISE" not in line, line
    assert "stance flag" in proc.stdout and "c2 of (21)" in proc.stdout


CROSS_CPU = """\
name: cross_cpu
planes:
  - {pitch_deg: 0.0, mu: 0.6}
  - {pitch_deg: 90.0, distance: 0.55, mu: 0.6}
start: {x: 0.0, y: 0.0, yaw: -0.3}
desired_yaw: 0.0
seed: 0
duration: 3.0
"""


@pytest.fixture(scope="module")
def other_cpu() -> dict[str, str]:
    """The environment of another CPU feature set than this process's (huhr_ros.testing)."""
    env = other_cpu_env()
    if env is None:
        pytest.skip("this CPU offers numpy no SIMD target beyond its baseline: there is no other feature set to record under")
    return env


@pytest.fixture(scope="module")
def other_cpu_bag(tmp_path_factory, other_cpu: dict[str, str]) -> Path:
    """A short run recorded by ``huhr run`` with every process on the other CPU feature set."""
    d = tmp_path_factory.mktemp("cross_cpu")
    (d / "cross_cpu.yaml").write_text(CROSS_CPU)
    proc = _huhr("run", "--scenario", str(d / "cross_cpu.yaml"), "--out", str(d / "run"), "--no-report", env=other_cpu)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    return d / "run"


@pytest.mark.parametrize("mode", sorted(MODES))
def test_a_bag_recorded_under_other_cpu_features_replays_here_within_the_bounds(other_cpu_bag: Path, mode: str,
                                                                                 tmp_path: Path) -> None:
    proc = _huhr("replay", str(other_cpu_bag), "--out", str(tmp_path), *MODES[mode])
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    summary = json.loads((tmp_path / "replay.json").read_text())
    fields = _fields(summary)
    assert summary["ok"] and summary["steps"] >= 150
    assert all(d == 0.0 for _, _, kind, d, _ in fields if kind == "discrete")
    moved = [(topic, name, d) for topic, name, kind, d, _ in fields if kind != "discrete" and d > 0.0]
    assert moved, "the emulated CPU changed no bit: the test would prove nothing"
    assert all(d <= 1e-3 * b for _, _, _, d, b in fields if b > 0)  # the drift: at most a thousandth of the bounds
    print(f"\nother CPU features -> these ({mode}): {len(moved)} fields differ, the largest by {max(d for *_, d in moved):.2g}")


def test_the_same_bag_replays_bit_for_bit_under_the_cpu_that_recorded_it(other_cpu_bag: Path, other_cpu: dict[str, str],
                                                                          tmp_path: Path) -> None:
    """``--exact`` holds for one machine and one set of CPU features: those of the recording."""
    proc = _huhr("replay", str(other_cpu_bag), "--exact", "--in-process", "--out", str(tmp_path), env=other_cpu)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    summary = json.loads((tmp_path / "replay.json").read_text())
    assert summary["ok"] and summary["comparison"] == "exact"
    assert all(d == 0.0 for *_, d, _ in _fields(summary))
    assert "comparison: exact" in proc.stdout and "bit for bit (on this machine)" in proc.stdout


def test_regenerate_reports_what_changed_between_two_recordings() -> None:
    """huhr golden regenerate's comparison of the old and the new bag (exact: every change shows)."""
    from huhr_eval.golden import changes

    _, same = changes(GOLDEN / "floor" / "bag", GOLDEN / "floor" / "bag")
    assert same.startswith("unchanged: every field of 9 topics is equal")  # the controllers' 5 outputs, 4 sensors
    diffs, text = changes(GOLDEN / "transition" / "bag", GOLDEN / "climb" / "bag")
    head = text.splitlines()[0]
    assert "fields changed, first at t = 0.00 s" in head and "imu: 401 -> 601 messages" in head
    assert any(not d.ok() for d in diffs) and "max ULP" in text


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
    from huhr_bag.reader import RunBag
    from huhr_eval.replay import due_outputs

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
