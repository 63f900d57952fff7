"""``huhr driver-check``: its rules on hand-made samples, and the command against the sim bridge
(it passes) and against a deliberately bad driver (tests/fake_driver.py: it fails, naming each
broken rule).

The command runs as an integrator would run it, as a separate process. Needs the colcon
environment (``make test`` sources it through tools/env.sh).
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

from huhr_bringup import driver_check as dc
from huhr_bringup.driver_check import (
    FAIL,
    PASS,
    SKIP,
    Actuation,
    DiagSample,
    ImuSample,
    JointSample,
    Limits,
    Publisher,
    RangeSample,
    Recording,
)
from huhr_core.params import load_params

LIM = Limits.from_params(load_params())
PERIOD = round(LIM.period_s * 1e9)
NAMES = LIM.joint_names
COV = (1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4)
ROW_RE = re.compile(r"^(?P<rule>\S+(?: \S+)*)\s{2,}(?P<verdict>PASS|FAIL|SKIP)\s{2,}(?P<rest>.*)$")


def imu(k: int, stamp: int | None = None, q=(0.0, 0.0, 0.0, 1.0), w=(0.0, 0.0, 0.0), a=(0.0, 0.0, 9.81), cov_o=COV, cov_w=COV,
        cov_a=COV, frame="base_link") -> ImuSample:
    return ImuSample(k * PERIOD if stamp is None else stamp, frame, q, w, a, cov_o, cov_w, cov_a)


def joints(k: int, stamp: int | None = None, names=NAMES, q=None, dq=None, effort=None) -> JointSample:
    return JointSample(k * PERIOD if stamp is None else stamp, tuple(names), tuple(q or [math.pi] * 6), tuple(dq or [0.0] * 6),
                       tuple(effort or [0.0] * 6))


def rng(k: int, value: float = math.inf, lo: float = 0.02, hi: float = 5.0, radiation: int = 0) -> RangeSample:
    return RangeSample(k * PERIOD, "range_sensor", radiation, 0.3, lo, hi, value)


# --- the passive rules on hand-made samples ----------------------------------------------------

def test_topics_need_imu_and_joint_states_with_their_types_and_one_publisher():
    rec = Recording("/huhr", types={"/huhr/imu": ["sensor_msgs/msg/Imu"], "/huhr/joint_states": ["sensor_msgs/msg/Imu"]},
                    publishers={"/huhr/imu": [Publisher("/a", False), Publisher("/b", False)],
                                "/huhr/joint_states": [Publisher("/a", False)]})
    rows = {r.rule: r for r in dc.rule_topics(rec)}
    assert rows["topic imu"].verdict == FAIL and "2 publisher" in rows["topic imu"].observed
    assert rows["topic joint_states"].verdict == FAIL  # the wrong type
    assert rows["topic wall_distance"].verdict == SKIP and rows["topic /clock"].verdict == SKIP  # optional
    rec = Recording("/huhr", types={}, publishers={})
    assert {r.rule: r.verdict for r in dc.rule_topics(rec)}["topic imu"] == FAIL


def test_a_best_effort_publisher_fails_naming_the_controllers_parameter():
    rec = Recording("/r", publishers={"/r/imu": [Publisher("/r/drv", True)], "/r/joint_states": [Publisher("/r/drv", False)]})
    rows = {r.rule: r for r in dc.rule_qos(rec)}
    assert rows["qos imu"].verdict == FAIL and "imu_reliability:=best_effort" in rows["qos imu"].observed
    assert rows["qos joint_states"].verdict == PASS
    assert rows["qos wall_distance"].verdict == SKIP


def test_rate_and_jitter_against_the_control_period():
    exact = [imu(k) for k in range(100)]
    rate, jitter = dc.rule_rate("imu", exact, LIM)
    assert (rate.verdict, jitter.verdict) == (PASS, PASS) and "median 20.000 ms" in rate.observed
    slow = [imu(0, stamp=k * 25_000_000) for k in range(100)]  # 40 Hz: 25 % off
    assert dc.rule_rate("imu", slow, LIM)[0].verdict == FAIL
    # 4 ms of jitter on every other stamp: |period - median| = 4 ms, under the 5 ms bound; 6 ms: over
    for offset, verdict in ((4_000_000, PASS), (6_000_000, FAIL)):
        jittery = [imu(k, stamp=k * PERIOD + (offset if k % 2 else 0)) for k in range(101)]
        assert dc.rule_rate("imu", jittery, LIM)[1].verdict == verdict
    assert [r.verdict for r in dc.rule_rate("wall_distance", [], LIM, required=False)] == [SKIP, SKIP]
    assert [r.verdict for r in dc.rule_rate("imu", [imu(0)], LIM)] == [FAIL, FAIL]


def test_stamps_must_increase():
    assert dc.rule_stamps_increase("imu", [imu(k) for k in range(10)]).verdict == PASS
    back = [imu(0), imu(1), imu(0, stamp=PERIOD // 2), imu(3)]
    row = dc.rule_stamps_increase("imu", back)
    assert row.verdict == FAIL and row.observed.startswith("1 of 3")
    assert dc.rule_stamps_increase("imu", [imu(1), imu(1)]).verdict == FAIL  # a repeated stamp


def test_stamp_offset_between_imu_and_joint_states():
    a = [imu(k) for k in range(20)]
    row = dc.rule_stamp_offset(a, [joints(k, stamp=k * PERIOD + 4_000_000) for k in range(20)])
    assert row.verdict == PASS and "max 4.000 ms" in row.observed
    every_other = [imu(2 * k) for k in range(10)]  # an imu at half the rate: a joint_states 19 ms from the nearest
    row = dc.rule_stamp_offset(every_other, [joints(k, stamp=k * PERIOD + 1_000_000) for k in range(19)])
    assert row.verdict == FAIL and "max 19.000 ms" in row.observed


def test_joint_names_and_positions():
    assert dc.rule_joint_names([joints(0)], NAMES).verdict == PASS
    row = dc.rule_joint_names([joints(0, names=[f"leg_{i}" for i in range(1, 7)])], NAMES)
    assert row.verdict == FAIL and "no hip_1" in row.observed
    other_order = joints(0, names=list(reversed(NAMES)) + ["gripper"], q=[1.0] * 7, dq=[0.0] * 7, effort=[0.0] * 7)
    assert dc.rule_joint_names([other_order], NAMES).verdict == PASS  # any order, others among them
    assert dc.rule_joint_names([JointSample(0, NAMES, (1.0,) * 5, (), ())], NAMES).verdict == FAIL  # 5 positions for 6 names
    assert dc.rule_joint_positions([joints(0, q=[-3.0, 0, 1, 2, 3, 6.2])], LIM).verdict == PASS  # finite; no range given
    assert dc.rule_joint_positions([joints(0, q=[0, 0, math.nan, 0, 0, 0])], LIM).verdict == FAIL
    ranged = Limits.from_params(load_params(), position_range=(0.0, 2 * math.pi))
    assert dc.rule_joint_positions([joints(0, q=[0, 1, 2, 3, 4, 6.28])], ranged).verdict == PASS
    assert dc.rule_joint_positions([joints(0, q=[0, 1, 2, 3, 4, 2 * math.pi])], ranged).verdict == FAIL  # [lo, hi)


def test_finite_values():
    assert dc.rule_finite("imu", [imu(0)]).verdict == PASS
    row = dc.rule_finite("imu", [imu(0), imu(1, w=(0.0, math.nan, 0.0))])
    assert row.verdict == FAIL and "angular_velocity in 1 of 2" in row.observed
    assert dc.rule_finite("joint_states", [joints(0, dq=[0, 0, math.inf, 0, 0, 0])]).verdict == FAIL
    assert dc.rule_finite("wall_distance", [rng(0, math.inf), rng(1, -math.inf), rng(2, math.nan)]).verdict == PASS  # REP-117


def test_imu_covariance_rep145():
    assert dc.rule_imu_covariance([imu(0)]).verdict == PASS
    not_provided = (-1.0,) + (0.0,) * 8
    row = dc.rule_imu_covariance([imu(0, cov_w=not_provided, cov_a=not_provided)])
    assert row.verdict == PASS and "gyro" in row.observed and "accelerometer" in row.observed
    assert dc.rule_imu_covariance([imu(0, cov_o=not_provided)]).verdict == FAIL  # the controllers need the orientation
    negative = (1e-4, 0, 0, 0, -1e-4, 0, 0, 0, 1e-4)
    row = dc.rule_imu_covariance([imu(0, cov_o=negative)])
    assert row.verdict == FAIL and "negative" in row.observed
    asymmetric = (1e-4, 1e-5, 0, 0, 1e-4, 0, 0, 0, 1e-4)
    assert "not symmetric" in dc.rule_imu_covariance([imu(0, cov_a=asymmetric)]).observed
    assert dc.covariance_problem((0.0,) * 8, required=False) == "8 entries, not 9"


def test_unit_quaternion_and_frame():
    assert dc.rule_quaternion([imu(0, q=(0.0, 0.0, math.sin(0.2), math.cos(0.2)))]).verdict == PASS
    assert dc.rule_quaternion([imu(0, q=(0.0, 0.0, 0.0, 1.0009))]).verdict == PASS
    assert dc.rule_quaternion([imu(0, q=(0.0, 0.0, 0.0, 1.0011))]).verdict == FAIL
    assert dc.rule_quaternion([imu(0, q=(0.0, 0.0, 0.0, math.nan))]).verdict == FAIL
    assert dc.rule_quaternion([imu(0, q=(0.0, 0.0, 0.0, 0.0), cov_o=(-1.0,) + (0.0,) * 8)]).verdict == SKIP  # not provided
    assert dc.rule_imu_frame([imu(0)], "base_link").verdict == PASS
    assert dc.rule_imu_frame([imu(0, frame="imu_link")], "base_link").verdict == FAIL


def test_range_rep117():
    assert dc.rule_range([rng(0, 1.2), rng(1, math.inf), rng(2, -math.inf), rng(3, math.nan)], True).verdict == PASS
    assert dc.rule_range([rng(0, 6.0)], True).verdict == FAIL  # beyond max_range: REP-117 wants +inf
    assert dc.rule_range([rng(0, 1.0, lo=2.0, hi=1.0)], True).verdict == FAIL
    assert dc.rule_range([rng(0, 1.0, radiation=7)], True).verdict == FAIL
    assert dc.rule_range([], False).verdict == SKIP


def test_depth_conventions():
    from huhr_bringup.driver_check import DepthSample

    def depth(k: int, p: float = 121_000.0, frame: str = "depth_sensor", variance: float = 400.0) -> DepthSample:
        return DepthSample(k * PERIOD, frame, p, variance)

    row = dc.rule_depth([depth(k, 121_000.0 + k) for k in range(5)], True)
    assert row.verdict == PASS and "5 samples, 121000 .. 121004 Pa" in row.observed
    assert dc.rule_depth([depth(0, variance=0.0)], True).verdict == PASS  # 0: unknown (sensor_msgs)
    for bad, why in ((depth(0, frame="base_link"), "frame_id 'base_link'"), (depth(0, p=0.0), "fluid_pressure 0 Pa"),
                     (depth(0, p=-3.0), "fluid_pressure -3 Pa"), (depth(0, variance=-1.0), "variance -1")):
        row = dc.rule_depth([depth(1), bad], True)
        assert row.verdict == FAIL and why in row.observed, row
    assert dc.rule_depth([], False).verdict == SKIP
    assert dc.rule_finite("depth", [depth(0), depth(1, p=math.nan)]).verdict == FAIL


def test_gravity_at_rest():
    assert dc.rule_gravity([imu(k, a=(0.0, 0.3, 9.8)) for k in range(10)], LIM).verdict == PASS
    row = dc.rule_gravity([imu(k, a=(0.0, 0.0, 9.81 - 0.6)) for k in range(10)], LIM)
    assert row.verdict == FAIL and "9.210" in row.observed
    assert dc.rule_gravity([imu(k, w=(0.3, 0.0, 0.0)) for k in range(10)], LIM).verdict == SKIP  # turning: not at rest
    assert dc.rule_gravity([imu(k, cov_a=(-1.0,) + (0.0,) * 8) for k in range(10)], LIM).verdict == SKIP


# --- the actuation rules -----------------------------------------------------------------------

def _actuated(hold_effort, scale_of, tail_s: float = 5.6):
    """Samples of a driver commanded for 1 s (steps 0..50), then silent: joint_states with
    effort hold_effort(k, q) after the timeout, and thrust_scale(silence) on /diagnostics."""
    act = Actuation(dc.command_efforts(LIM), dc.command_thrust(LIM), first_ns=0, last_ns=50 * PERIOD)
    js, diags = [], []
    timeout_k = 50 + round(LIM.command_timeout / LIM.period_s)
    q = [math.pi + 0.01 * i for i in range(6)]
    for k in range(0, 50 + round(tail_s / LIM.period_s)):
        effort = list(act.efforts) if k <= timeout_k else hold_effort(k, q)
        js.append(joints(k, q=q, effort=effort))
        if k % 10 == 0:
            silence = max(0.0, (k - 50) * LIM.period_s)
            diags.append(DiagSample(k * PERIOD, "/huhr/drv", {"thrust_scale": repr(scale_of(silence))}))
    return js, diags, act


def test_effort_follows_the_command():
    js, _, act = _actuated(lambda k, q: [0.0] * 6, lambda s: 1.0)
    row = dc.rule_effort_follows(js, act, LIM)
    assert row.verdict == PASS and "[0.8, -0.8, 0.8, -0.8, 0.8, -0.8]" in row.observed
    flipped = [joints(s.stamp_ns // PERIOD, effort=[-e for e in s.effort]) for s in js]
    assert dc.rule_effort_follows(flipped, act, LIM).verdict == FAIL  # the wrong sign
    signs = Limits.from_params(load_params(), joint_signs=(-1, -1, -1, -1, -1, -1))
    assert dc.rule_effort_follows(flipped, act, signs).verdict == PASS  # ... which joint_signs -1 expect
    half = [joints(s.stamp_ns // PERIOD, effort=[e / 2 for e in s.effort]) for s in js]
    assert dc.rule_effort_follows(half, act, LIM).verdict == FAIL  # 0.4 for 0.8: beyond 0.2 x 0.8 + 0.05
    no_effort = [JointSample(s.stamp_ns, s.names, s.position, s.velocity, ()) for s in js]
    assert dc.rule_effort_follows(no_effort, act, LIM).verdict == SKIP
    assert dc.rule_effort_follows(js, Actuation((), (), matched=False), LIM).verdict == FAIL
    misnamed = [joints(s.stamp_ns // PERIOD, names=[f"leg_{i}" for i in range(1, 7)], effort=list(s.effort)) for s in js]
    assert "names" in dc.rule_effort_follows(misnamed, act, LIM).observed and dc.rule_legs_held(misnamed, act, LIM).verdict == SKIP


def test_legs_held_by_the_pd_after_the_timeout():
    # the legs stand still where the hold began: the PD (15) gives 0
    js, _, act = _actuated(lambda k, q: [0.0] * 6, lambda s: 1.0)
    row = dc.rule_legs_held(js, act, LIM)
    assert row.verdict == PASS and "max |effort - PD| = 0 N m" in row.observed
    # a driver that keeps the last command (0.8 N m) on still legs is 0.8 N m off the PD
    js, _, act = _actuated(lambda k, q: list(dc.command_efforts(LIM)), lambda s: 1.0)
    row = dc.rule_legs_held(js, act, LIM)
    assert row.verdict == FAIL and "0.8 N m" in row.observed


def test_legs_held_judges_the_pd_on_moving_legs():
    """Legs pushed off the hold position: the effort must be kp (q_hold - q) - kd dq."""
    act = Actuation(dc.command_efforts(LIM), dc.command_thrust(LIM), first_ns=0, last_ns=0)
    q_hold = [math.pi] * 6
    js = []
    for k in range(300):
        drift = 0.2 * math.sin((k - 10) / 20) if k > 10 else 0.0
        q = [v + drift for v in q_hold]
        dq = [0.2 * math.cos((k - 10) / 20) / 20 / LIM.period_s if k > 10 else 0.0] * 6
        pd = [LIM.kp * (a - b) - LIM.kd * d for a, b, d in zip(q_hold, q, dq)]
        js.append(joints(k, q=q, dq=dq, effort=pd))
    assert dc.rule_legs_held(js, act, LIM).verdict == PASS
    pushed_back = [joints(s.stamp_ns // PERIOD, q=list(s.position), dq=list(s.velocity), effort=[0.0] * 6) for s in js]
    assert dc.rule_legs_held(pushed_back, act, LIM).verdict == FAIL  # no restoring torque: up to kp x 0.2 rad = 0.6 N m


def test_thrust_held_then_ramped():
    _, diags, act = _actuated(lambda k, q: [0.0] * 6, lambda s: dc.expected_thrust_scale(s, LIM))
    row = dc.rule_thrust_held(diags, act, LIM, "/huhr")
    assert row.verdict == PASS, row
    _, diags, act = _actuated(lambda k, q: [0.0] * 6, lambda s: 1.0)  # the last thrust forever
    row = dc.rule_thrust_held(diags, act, LIM, "/huhr")
    assert row.verdict == FAIL and "expected" in row.observed
    _, diags, act = _actuated(lambda k, q: [0.0] * 6, lambda s: dc.expected_thrust_scale(s + 0.5, LIM))  # ramps 0.5 s early
    assert dc.rule_thrust_held(diags, act, LIM, "/huhr").verdict == FAIL
    assert dc.rule_thrust_held([], act, LIM, "/huhr").verdict == SKIP  # not observable
    _, diags, act = _actuated(lambda k, q: [0.0] * 6, lambda s: dc.expected_thrust_scale(s, LIM), tail_s=3.0)
    assert dc.rule_thrust_held(diags, act, LIM, "/huhr").verdict == FAIL  # the ramp's end not observed


def test_expected_thrust_scale_follows_the_contract():
    assert [dc.expected_thrust_scale(s, LIM) for s in (0.0, 2.1, 3.1, 4.1, 9.0)] == pytest.approx([1.0, 1.0, 0.5, 0.0, 0.0], abs=1e-12)


def test_commands_are_small_finite_and_within_limits():
    for values, limit in ((dc.command_efforts(LIM), LIM.effort_limit), (dc.command_thrust(LIM), LIM.thrust_limit)):
        assert all(math.isfinite(v) and abs(v) <= 0.1 * limit for v in values)


# --- the command -------------------------------------------------------------------------------

def _huhr(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    from huhr_ros.testing import ros_test_env

    return subprocess.run([sys.executable, "-m", "huhr_bringup.cli", *args], env=ros_test_env(), capture_output=True, text=True,
                          timeout=timeout)


def _rows(out: str) -> dict[str, str]:
    rows = {}
    for line in out.splitlines():
        m = ROW_RE.match(line)
        if m:
            rows[m["rule"]] = m["verdict"]
    return rows


@pytest.mark.parametrize("args, word", [
    (["--namespace", "huhr"], "--namespace"),
    (["--namespace", "/9robot"], "--namespace"),
    (["--duration", "0"], "--duration"),
    (["--duration", "nan"], "--duration"),
    (["--joint-names", "hip_1,hip_2"], "--joint-names"),
    (["--joint-signs", "1,1,2,1,1,1"], "--joint-signs"),
])
def test_a_usage_error_is_one_line_and_exit_2(args, word):
    res = _huhr("driver-check", *args, timeout=30)
    assert res.returncode == 2, res
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("huhr: error: ") and word in lines[0], res.stderr
    assert "Traceback" not in res.stderr and res.stdout == ""


@pytest.fixture
def bridge(tmp_path):
    from huhr_ros.testing import NodeProcess, ros_test_env, unique_namespace

    ros_test_env()
    ns = unique_namespace("driver_check")
    proc = NodeProcess("huhr_sim_bridge.bridge_node", tmp_path / "bridge.log", ns,
                       {"mode": "realtime", "wait_for_controller": 0.0, "diagnostics_period": 0.2})
    yield ns, proc
    proc.stop()


def test_the_sim_bridge_passes(bridge):
    """The bridge in realtime, without controllers: every passive rule and, with --actuate, the
    response to commands and to their silence PASS (wall_distance and /clock are there too)."""
    ns, proc = bridge
    res = _huhr("driver-check", "--namespace", ns, "--duration", "3", "--actuate", "--position-range", "0", "6.2832")
    rows = _rows(res.stdout)
    assert res.returncode == 0 and FAIL not in rows.values(), res.stdout + res.stderr + proc.output()[-2000:]
    must_pass = ["topic imu", "topic joint_states", "topic wall_distance", "topic /clock", "qos imu", "qos joint_states",
                 "rate imu", "jitter imu", "stamps imu", "rate joint_states", "jitter joint_states", "stamps joint_states",
                 "stamp offset", "joint names", "joint positions", "finite imu", "finite joint_states", "imu covariance",
                 "imu quaternion", "imu frame", "range conventions", "effort follows", "legs held", "thrust held",
                 "topic depth", "qos depth", "rate depth", "jitter depth", "stamps depth", "finite depth", "depth conventions"]
    assert {r: rows.get(r) for r in must_pass} == dict.fromkeys(must_pass, PASS), res.stdout


@pytest.fixture(scope="module")
def fake():
    from huhr_ros.testing import ros_test_env, unique_namespace

    ns = unique_namespace("fake_driver")
    proc = subprocess.Popen([sys.executable, str(Path(__file__).with_name("fake_driver.py")), ns, "120"], env=ros_test_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert proc.stdout.readline().strip() == "READY"
    yield ns
    proc.terminate()
    proc.wait(timeout=10)


def test_the_bad_driver_fails_each_broken_rule(fake):
    res = _huhr("driver-check", "--namespace", fake, "--duration", "2")
    rows = _rows(res.stdout)
    assert res.returncode == 1, res.stdout + res.stderr
    broken = ["joint names", "finite joint_states", "jitter imu", "jitter joint_states", "stamps imu", "stamps joint_states",
              "imu covariance", "imu quaternion", "qos wall_distance"]
    assert {r: rows.get(r) for r in broken} == dict.fromkeys(broken, FAIL), res.stdout
    assert "wall_distance_reliability:=best_effort" in res.stdout
    assert (rows.get("topic depth"), rows.get("depth conventions")) == (SKIP, SKIP), res.stdout  # no depth sensor: optional
    # what it does right
    assert {r: rows.get(r) for r in ("topic imu", "qos imu", "rate imu", "imu frame", "gravity at rest")} == \
        dict.fromkeys(("topic imu", "qos imu", "rate imu", "imu frame", "gravity at rest"), PASS), res.stdout


def test_the_bad_driver_fails_the_command_silence_rule(fake):
    """With its joint names given, the check commands it: its effort follows the command, but in
    the silence it keeps the last command (legs not held) and the last thrust (no ramp)."""
    res = _huhr("driver-check", "--namespace", fake, "--duration", "1", "--actuate",
                "--joint-names", ",".join(f"leg_{i}" for i in range(1, 7)))
    rows = _rows(res.stdout)
    assert res.returncode == 1, res.stdout + res.stderr
    assert (rows.get("joint names"), rows.get("effort follows"), rows.get("legs held"), rows.get("thrust held")) == \
        (PASS, PASS, FAIL, FAIL), res.stdout
