"""The operator tools against a running stack: ``huhr topics``, ``huhr echo`` and ``huhr yaw``,
each from a separate process, as an operator would run them.

The stack is the sim bridge in lockstep and the four controller nodes on a short climb (the
paper's vertical wall 0.55 m ahead). Lockstep runs as fast as the nodes compute, so for the yaw
command the test does what ``huhr run`` does: the bridge pauses itself at t = YAW_AT_S (its
``pause_at``; the robot has been climbing since 5.7 s), the test runs ``huhr yaw 0.4`` and resumes
the bridge. The command then lands at the same step of the same deterministic run every time,
however long the tool takes to start (it used to pause at a wall-clock moment, 14-18 s of sim
time, and the turn 6-9 s later was once too slow for the bound); on a real robot it lands
whenever it comes. The ground-truth heading on the wall (in the wall plane: 0 = straight up)
must follow: after settling, its mean error to 0.4 rad is under 0.2 rad.

``huhr topics`` and ``huhr echo`` run after that, while the robot climbs on: the bridge has no
``duration`` and no pause ahead, so the topics flow for as long as the tools take, on a fast
machine or a loaded one.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys

import numpy as np
import pytest

from huhr_ros.msgs import stamp_ns
from huhr_ros.testing import PERIOD_NS, DiagnosticsWatch, Graph, NodeProcess, ros_test_env, unique_namespace

YAW = 0.4
WALL_AT = 0.55
SCENARIO = f"""\
name: operator_climb
planes:
  - {{pitch_deg: 0.0, mu: 0.6}}
  - {{pitch_deg: 90.0, distance: {WALL_AT}, mu: 0.6}}
start: {{yaw: 0.0}}
desired_yaw: 0.0
duration: 60.0
"""
YAW_AT_S = 20.0
"""Sim seconds at which the bridge pauses (pause_at) and ``huhr yaw`` is sent."""
CLIMB_BEFORE_S = 1.0
"""Sim seconds of climbing (CLIMB on plane 1) at least before the yaw command."""
SETTLE_S = 6.0
MEASURE_S = 3.0
"""The heading error is averaged over [t_cmd + SETTLE_S, t_cmd + SETTLE_S + MEASURE_S]."""
TOPICS_WINDOW_S = 2.0
"""Wall seconds ``huhr topics`` listens to each topic for."""
START_TIMEOUT = 90.0
RUN_TIMEOUT = 300.0


def _huhr(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    """Run a huhr command; one that outlives ``timeout`` comes back with returncode None and what
    it had printed, so that the assertion on it says how far it got."""
    cmd = [sys.executable, "-m", "huhr_bringup.cli", *args]
    try:
        return subprocess.run(cmd, env=ros_test_env(), capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        def text(out: str | bytes | None) -> str:
            return out.decode(errors="replace") if isinstance(out, bytes) else (out or "")
        return subprocess.CompletedProcess(cmd, None, text(e.stdout), text(e.stderr) + f"\n[killed after {timeout:g} s]")


def _popen(*args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "huhr_bringup.cli", *args], env=ros_test_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


@pytest.fixture(scope="module")
def stack(tmp_path_factory):
    """Run the stack; ``huhr topics`` and ``huhr echo`` while it walks, ``huhr yaw`` on the wall."""
    from nav_msgs.msg import Odometry
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    from std_srvs.srv import Trigger

    from huhr_bringup.run import CONSUMERS
    from huhr_core.graph import controller_inputs
    from huhr_msgs.msg import GaitMode
    from huhr_ros.processes import connected, start_controllers

    env = ros_test_env()
    tmp = tmp_path_factory.mktemp("operator_tools")
    scenario = tmp / "operator_climb.yaml"
    scenario.write_text(SCENARIO)
    ns = unique_namespace("operator")
    graph = Graph("operator_tools_test")
    truth: dict[int, np.ndarray] = {}
    modes: dict[int, tuple[int, int]] = {}
    graph.collect(Odometry, f"{ns}/sim/ground_truth", fn=lambda m: truth.__setitem__(stamp_ns(m.header.stamp), np.array(
        [m.pose.pose.orientation.x, m.pose.pose.orientation.y, m.pose.pose.orientation.z, m.pose.pose.orientation.w])))
    graph.collect(GaitMode, f"{ns}/gait_mode", fn=lambda m: modes.__setitem__(stamp_ns(m.header.stamp), (m.mode, m.wall_index)))
    diags = {name: DiagnosticsWatch(graph, f"{ns}/{name}") for name in controller_inputs()}
    bridge = NodeProcess("huhr_sim_bridge.bridge_node", tmp / "bridge.log", ns, {
        "scenario": str(scenario), "mode": "lockstep", "duration": 0.0, "lockstep_timeout": 60.0, "wait_for_controller": 0.0}, env)
    procs = {"sim_bridge": bridge}
    helpers: list[subprocess.Popen] = []
    try:
        clients = {name: graph.node.create_client(Trigger, f"{ns}/{name}") for name in ("reset", "pause", "resume")}

        def call(name: str) -> None:
            future = clients[name].call_async(Trigger.Request())
            assert graph.spin_until(future.done, 20.0) and future.result().success, bridge.output()

        assert graph.spin_until(lambda: clients["reset"].service_is_ready() or not bridge.running(), START_TIMEOUT), bridge.output()
        procs.update(start_controllers(tmp, ns, {"scenario": str(scenario)}, env))
        expected = {**CONSUMERS, "gait_mode": CONSUMERS["gait_mode"] + 1, "sim/ground_truth": 1}
        up = graph.spin_until(lambda: connected(graph, diags, ns, expected) or not all(p.running() for p in procs.values()),
                              START_TIMEOUT)
        assert up and all(p.running() for p in procs.values()), {n: p.output()[-2000:] for n, p in procs.items()}
        graph.spin_for(1.0)
        truth.clear()
        modes.clear()
        call("reset")
        # The bridge pauses itself at a fixed step (its pause_at, as huhr run does for an operator
        # command), so that the command lands at the same step of a deterministic run every time.
        set_params = graph.node.create_client(SetParameters, f"{ns}/sim_bridge/set_parameters")
        future = set_params.call_async(SetParameters.Request(parameters=[Parameter(
            name="pause_at", value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=YAW_AT_S))]))
        assert graph.spin_until(future.done, 20.0) and future.result().results[0].successful, bridge.output()

        def climbing_since() -> int | None:
            on = [s for s, m in modes.items() if m == (0, 1)]
            return min(on) if on else None

        paused_at = round(YAW_AT_S * 1e9) - PERIOD_NS  # the last step before pause_at
        assert graph.spin_until(lambda: max(truth, default=0) >= paused_at or not bridge.running(), RUN_TIMEOUT), \
            bridge.output()[-2000:]
        graph.spin_for(0.5)
        t_cmd = max(truth)
        assert t_cmd == paused_at, (t_cmd, paused_at)  # held there
        since = climbing_since()
        assert since is not None and since + CLIMB_BEFORE_S * 1e9 <= t_cmd, \
            f"not climbing {CLIMB_BEFORE_S} s before t = {YAW_AT_S} s: {sorted(set(modes.values()))}"
        yaw = _huhr("yaw", repr(YAW), "--namespace", ns, "--timeout", "30")
        confirmed = graph.spin_until(lambda: diags["cpg"].latest.get("desired_yaw") == repr(YAW), 10.0)
        call("resume")
        end = t_cmd + (SETTLE_S + MEASURE_S) * 1e9
        assert graph.spin_until(lambda: max(truth) >= end or not bridge.running(), RUN_TIMEOUT), bridge.output()[-2000:]
        # while it climbs on (no pause ahead, no end): huhr topics and huhr echo, each its own process
        helpers = [_popen("topics", "--window", str(TOPICS_WINDOW_S)), _popen("echo", "gait_mode", "--namespace", ns, "--count", "3",
                                                                                "--timeout", "30")]
        assert graph.spin_until(lambda: all(h.poll() is not None for h in helpers) or not bridge.running(), 120.0)
        assert bridge.running(), bridge.output()[-2000:]
        topics_out, echo_out = (h.communicate() for h in helpers)
        yield {"ns": ns, "truth": dict(truth), "modes": dict(modes), "t_cmd": t_cmd, "yaw": yaw, "confirmed": confirmed,
               "topics": topics_out, "topics_rc": helpers[0].returncode, "echo": echo_out, "echo_rc": helpers[1].returncode,
               "climbing_since": climbing_since()}
    finally:
        for h in helpers:
            if h.poll() is None:
                h.kill()
        for p in procs.values():
            p.stop()
        graph.close()


def _rates(text: str) -> dict[str, tuple[str, int, int, float | None, float | None]]:
    """topic -> (type, publishers, subscribers, rate, stamped rate) from ``huhr topics``' table (None for '-')."""
    out = {}
    for line in text.splitlines():
        m = re.match(r"^(/\S+)\s+(\S+)\s+(\d+)\s+(\d+)\s+([0-9.]+|-)\s+([0-9.]+|-)$", line)
        if m:
            out[m[1]] = (m[2], int(m[3]), int(m[4]), *(None if v == "-" else float(v) for v in (m[5], m[6])))
    return out


def test_huhr_topics_lists_types_and_rates(stack) -> None:
    out, err = stack["topics"]
    assert stack["topics_rc"] == 0, err
    rows = _rates(out)
    ns = stack["ns"]
    print("\n" + "\n".join(line for line in out.splitlines() if ns in line or "topic" in line))
    assert rows[f"{ns}/imu"][:2] == ("sensor_msgs/msg/Imu", 1)
    assert rows[f"{ns}/thrust"][:2] == ("huhr_msgs/msg/ThrusterCommand", 1)
    assert rows[f"{ns}/imu"][2] >= 3  # mode_switcher, cpg, allocator
    assert rows["/clock"][0] == "rosgraph_msgs/msg/Clock"
    (imu, imu_stamped), (thrust, thrust_stamped) = rows[f"{ns}/imu"][3:], rows[f"{ns}/thrust"][3:]
    # Lockstep: one IMU sample and one thrust command per control step, each stamped with its
    # step, so that per second of their stamps both come at exactly 1 / control.period (the
    # parameter file's), to the table's 0.1 Hz, however fast or slow the machine runs the steps.
    control_hz = 1e9 / PERIOD_NS
    assert imu_stamped is not None and abs(imu_stamped - control_hz) <= 0.05 + 1e-9, (imu_stamped, control_hz)
    assert thrust_stamped is not None and abs(thrust_stamped - control_hz) <= 0.05 + 1e-9, (thrust_stamped, control_hz)
    # Per wall second both come as fast as the machine runs the steps: a figure of its load, not of
    # the controller, and not the same in two windows (each topic's opens with its first message).
    assert imu is not None and thrust is not None and imu > 0 and thrust > 0, (imu, thrust)


def test_topic_rates_count_from_the_first_to_the_last_message() -> None:
    from huhr_bringup.operator_tools import Sample, rates

    ms = 1_000_000

    def one_writer(seqs, stamp_period_ns=20 * ms):  # published every 10 ms of wall time, stamped every 20 ms
        return [Sample(1_000 * ms + q * 10 * ms, 1_000 * ms + q * 10 * ms + 3 * ms, q, q * stamp_period_ns) for q in seqs]

    assert rates(one_writer(range(5, 106)), 1) == (100.0, 50.0)  # where the window starts (late matching) does not enter
    assert rates(one_writer([5, 6, 9, 50, 105]), 1) == (100.0, 50.0)  # the sequence numbers count what was lost on the way
    assert rates(one_writer([5]), 1) == (None, None) and rates([], 1) == (None, None)
    reset = one_writer(range(5, 106))
    reset[50] = reset[50]._replace(stamp_ns=0)  # the sim clock went back: no stamp rate
    assert rates(reset, 1) == (100.0, None)
    unstamped = [s._replace(stamp_ns=None) for s in one_writer(range(10))]
    assert rates(unstamped, 1) == (100.0, None)
    # several writers: what came, on this machine's reception times; no stamp rate
    two = [Sample(0, 1_000 * ms + i * 5 * ms, i // 2 + (1000 * (i % 2)), i * ms) for i in range(21)]
    assert rates(two, 2) == (200.0, None)
    no_seq = [s._replace(seq=None) for s in one_writer(range(0, 21))]  # no sequence numbers: the messages received count
    assert rates(no_seq, 1) == (100.0, 50.0)


def test_each_topic_is_listened_to_for_a_window_from_its_first_message() -> None:
    from huhr_bringup.operator_tools import Sample, _Listened

    s, window, drain = 1_000_000_000, 2_000_000_000, 500_000_000
    late = _Listened(since_ns=10 * s)  # subscribed at 10 s; its publisher matched this tool at 13 s
    assert not late.done(11 * s, window, drain) and late.done(12 * s, window, drain)  # silent for a window so far
    late.samples.extend(Sample(t, t, i, None) for i, t in enumerate(range(13 * s, 16 * s, s // 10)))
    kept = late.in_window(window)
    assert kept[0].received_ns == 13 * s and kept[-1].received_ns < 15 * s and len(kept) == 20  # [13 s, 15 s)
    assert late.done(16 * s, window, drain)  # one message after the window: all of those in it are in
    quiet = _Listened(since_ns=0)
    quiet.samples.append(Sample(s, s, 1, None))
    assert not quiet.done(3 * s, window, drain) and quiet.done(3 * s + drain, window, drain)  # nothing after it: DRAIN_S


def test_huhr_echo_prints_the_messages_as_yaml(stack) -> None:
    out, err = stack["echo"]
    assert stack["echo_rc"] == 0, err
    assert out.count("\n---") == 3
    assert "GaitMode" in err
    modes = [int(v) for v in re.findall(r"^mode: (\d+)$", out, flags=re.M)]
    assert len(modes) == 3 and set(modes) <= {0, 1}
    pitches = re.findall(r"^leg_wall_pitch: \[(.*)\]$", out, flags=re.M)
    assert len(pitches) == 3 and all(len(p.split(",")) == 6 for p in pitches)


def test_huhr_yaw_mid_climb_turns_the_robot_on_the_wall(stack) -> None:
    from huhr_core.angles import wrap_to_pi
    from huhr_core.attitude import plane_heading

    yaw = stack["yaw"]
    assert yaw.returncode == 0, yaw.stdout + yaw.stderr
    assert f"{stack['ns']}/cpg" in yaw.stdout and "acknowledged" in yaw.stdout
    assert stack["confirmed"]  # the cpg node reports the new desired yaw on /diagnostics
    t_cmd = stack["t_cmd"]
    stamps = np.array(sorted(stack["truth"]))
    heading = np.array([plane_heading(stack["truth"][s], math.pi / 2) for s in stamps])
    before = heading[(stamps > t_cmd - 1e9) & (stamps <= t_cmd)]
    after = heading[stamps >= t_cmd + SETTLE_S * 1e9][: round(MEASURE_S / 0.02)]
    error = np.abs(wrap_to_pi(after - YAW))
    print(f"\nclimbing from t = {stack['climbing_since'] / 1e9:.2f} s; huhr yaw {YAW} at t = {t_cmd / 1e9:.2f} s: heading "
          f"{before.mean():+.3f} rad before, {after.mean():+.3f} rad {SETTLE_S:g}-{SETTLE_S + MEASURE_S:g} s after; mean error "
          f"{error.mean():.3f} rad, max {error.max():.3f} rad")
    assert after.size >= MEASURE_S / 0.02 - 1
    assert float(error.mean()) < 0.2
    assert float(after.mean() - before.mean()) > YAW / 2  # it turned toward the command


def test_huhr_yaw_refuses_a_non_finite_value() -> None:
    for value in (["nan"], ["inf"], ["--", "-inf"]):  # `--`: argparse takes a leading '-' other than -0.5 for an option
        proc = _huhr("yaw", "--namespace", "/nobody_here", "--timeout", "1", *value)
        assert proc.returncode == 2 and "not finite" in proc.stderr, proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr


def test_huhr_yaw_and_echo_without_a_robot_are_one_line_and_exit_2() -> None:
    proc = _huhr("yaw", "0.1", "--namespace", "/nobody_here", "--timeout", "1")
    assert proc.returncode == 2 and "/nobody_here/desired_yaw" in proc.stderr and "no subscriber" in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    proc = _huhr("echo", "imu", "--namespace", "/nobody_here", "--timeout", "1")
    assert proc.returncode == 2 and "/nobody_here/imu" in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr

