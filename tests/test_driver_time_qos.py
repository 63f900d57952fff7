"""A controller node as a real driver meets it: on wall time (no /clock), sensors best effort.

- QoS: a best-effort IMU and joint_states (rclpy's ``qos_profile_sensor_data``, the usual driver
  QoS) reach a mode_switcher whose ``imu_reliability`` is best_effort and a hip_pd whose
  joint_states subscription is made best effort by rclpy's QoS override parameter: each computes
  a step for (nearly) every sample. A mode_switcher left at the default (reliable) receives
  nothing from that publisher and says why, on /diagnostics and in its log, naming RELIABILITY.
- Time: a cpg node with default parameters (``use_sim_time`` false) fed at 50 Hz by a fake driver
  whose stamps are its own wall clock (this machine's, or 100 s ahead of it). When the feed
  stops, the hip targets freeze (target velocity 0) after safety.watchdog_timeout and within
  SLACK_PERIODS more periods (one period is the tick's granularity; the rest is margin for a
  loaded machine, where a timer fires late), measured on this machine's steady clock and on the
  output stamps; when the feed resumes, walking targets come again within SLACK_PERIODS periods.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from huhr_core.mode import ModeSwitcher
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_ros.msgs import fill_gait_mode, stamp_ns
from huhr_ros.testing import DiagnosticsWatch, Graph, NodeProcess, imu_msg, joint_state_msg, ros_test_env, stamped, unique_namespace

START_TIMEOUT = 30.0
PARAMS = load_params()
PERIOD_S = PARAMS.control.period
TIMEOUT_S = PARAMS.safety.watchdog_timeout
SLACK_PERIODS = 5
"""Periods a wall-time tick may come late (the granularity is one; the rest is margin for load)."""
Q_LEVEL = (0.0, 0.0, 0.0, 1.0)


@pytest.fixture()
def graph():
    ros_test_env()
    g = Graph("driver_time_qos_test")
    yield g
    g.close()


def _feed(graph: Graph, steps: int, send, offset_ns: int = 0) -> list[tuple[int, float]]:
    """Call ``send(k, stamp)`` every control period for ``steps`` steps, the stamp the driver's wall
    clock (this machine's plus ``offset_ns``); returns (stamp, steady time just before sending) per step."""
    sent = []
    next_at = time.monotonic()
    for k in range(steps):
        graph.spin_until(lambda due=next_at: time.monotonic() >= due, 1.0)
        at, t = time.monotonic(), time.time_ns() + offset_ns
        send(k, t)
        sent.append((t, at))
        next_at += PERIOD_S
    return sent


def test_best_effort_inputs_are_received_and_a_reliable_one_reports_the_mismatch(graph: Graph, tmp_path) -> None:
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Imu, JointState

    from huhr_msgs.msg import GaitMode, HipEfforts, HipTargets

    ns, ns_default = unique_namespace("be"), unique_namespace("reliable")
    env = ros_test_env()
    common = {"scenario": "paper", "diagnostics_period": 0.1, "use_range": False}
    procs = {
        "mode": NodeProcess("huhr_cpg.mode_switcher_node", tmp_path / "mode.log", ns, {**common, "imu_reliability": "best_effort"}, env),
        "pd": NodeProcess("huhr_cpg.hip_pd_node", tmp_path / "pd.log", ns, {
            "diagnostics_period": 0.1, f"qos_overrides.{ns}/joint_states.subscription.reliability": "best_effort"}, env),
        "default": NodeProcess("huhr_cpg.mode_switcher_node", tmp_path / "default.log", ns_default, common, env),
    }
    try:
        modes: dict[str, set[int]] = {ns: set(), ns_default: set()}
        for n in modes:
            graph.collect(GaitMode, f"{n}/gait_mode", fn=lambda m, n=n: modes[n].add(stamp_ns(m.header.stamp)))
        efforts: dict[int, np.ndarray] = {}
        graph.collect(HipEfforts, f"{ns}/hip_efforts", fn=lambda m: efforts.__setitem__(stamp_ns(m.header.stamp), np.asarray(m.effort)))
        imu = {n: graph.node.create_publisher(Imu, f"{n}/imu", qos_profile_sensor_data) for n in modes}
        joints = graph.node.create_publisher(JointState, f"{ns}/joint_states", qos_profile_sensor_data)
        targets = graph.publisher(HipTargets, f"{ns}/hip_targets")
        diag = {"mode": DiagnosticsWatch(graph, f"{ns}/mode_switcher"), "pd": DiagnosticsWatch(graph, f"{ns}/hip_pd"),
                "default": DiagnosticsWatch(graph, f"{ns_default}/mode_switcher")}
        ready = lambda: (diag["mode"].count("publishers_imu") and diag["pd"].count("publishers_joint_states")  # noqa: E731
                         and diag["pd"].count("publishers_hip_targets") and diag["default"].count("incompatible_qos_imu")
                         and graph.matched())
        assert graph.spin_until(lambda: ready() or not all(p.running() for p in procs.values()), START_TIMEOUT), \
            {k: p.output() for k, p in procs.items()}
        graph.spin_for(0.3)

        q = np.pi + np.array([0.0, np.pi, np.pi, 0.0, 0.0, np.pi])
        qd = q + 0.1  # 0.1 rad behind the targets: the PD pushes with kp * 0.1

        def send(k: int, t: int) -> None:
            msg = HipTargets()
            msg.position, msg.velocity = qd, np.zeros(6)
            targets.publish(stamped(msg, t))
            joints.publish(joint_state_msg(np.mod(q, 2 * np.pi), np.zeros(6), t))
            for pub in imu.values():
                pub.publish(imu_msg(Q_LEVEL, t))

        sent = [t for t, _ in _feed(graph, 50, send)]
        last = sent[-1]
        graph.spin_until(lambda: last in modes[ns] and last in efforts, 5.0)
        graph.spin_for(0.3)
        received_modes = len(modes[ns] & set(sent))
        received_efforts = len(efforts.keys() & set(sent))
        assert received_modes >= 45 and received_efforts >= 45, (received_modes, received_efforts)  # best effort on loopback
        kp, limit = PARAMS.hip_motor.kp, PARAMS.hip_motor.effort_limit
        for tau in efforts.values():
            np.testing.assert_allclose(tau, np.clip(kp * 0.1, -limit, limit), rtol=1e-9)
        assert modes[ns_default] == set()
        d = diag["default"].latest
        assert int(d["incompatible_qos_imu"]) >= 1 and d["incompatible_qos_policy_imu"] == "RELIABILITY", d
        assert int(d["steps"]) == 0
        assert diag["mode"].latest["incompatible_qos_imu"] == "0" and int(diag["mode"].latest["steps"]) >= 45
        log = procs["default"].output()
        line = next((ln for ln in log.splitlines() if "incompatible" in ln), "")
        assert f"{ns_default}/imu" in line and "RELIABILITY" in line and "imu_reliability:=best_effort" in line, log
    finally:
        for p in procs.values():
            p.stop()


@pytest.mark.parametrize("offset_s", [0, 100], ids=["synchronised", "driver_clock_100s_ahead"])
def test_on_wall_time_the_watchdog_follows_the_drivers_stamps(graph: Graph, tmp_path, offset_s: int) -> None:
    from sensor_msgs.msg import Imu, JointState

    from huhr_msgs.msg import GaitMode, HipTargets, ThrusterCommand

    ns = unique_namespace("wall")
    proc = NodeProcess("huhr_cpg.cpg_node", tmp_path / "cpg.log", ns, {"scenario": "paper", "diagnostics_period": 0.05}, ros_test_env())
    try:
        out: list[tuple[int, bool, float]] = []  # (stamp, frozen: target velocity 0, steady time received)
        graph.collect(HipTargets, f"{ns}/hip_targets",
                      fn=lambda m: out.append((stamp_ns(m.header.stamp), not np.any(m.velocity), time.monotonic())))
        pubs = {name: graph.publisher(t, f"{ns}/{name}") for name, t in
                (("imu", Imu), ("gait_mode", GaitMode), ("joint_states", JointState), ("thrust", ThrusterCommand))}
        diag = DiagnosticsWatch(graph, f"{ns}/cpg")
        assert graph.spin_until(lambda: graph.matched() or not proc.running(), START_TIMEOUT) and proc.running(), proc.output()
        graph.spin_for(0.5)
        switcher = ModeSwitcher(PARAMS, load_scenario("paper").pitches)

        def send(k: int, t: int) -> None:
            pubs["gait_mode"].publish(stamped(fill_gait_mode(GaitMode(), switcher.update(k * PERIOD_S, 0.0, None)), t))
            pubs["joint_states"].publish(joint_state_msg(np.zeros(6), np.zeros(6), t))
            pubs["thrust"].publish(stamped(ThrusterCommand(), t))
            pubs["imu"].publish(imu_msg(Q_LEVEL, t))

        offset = offset_s * 1_000_000_000
        before = _feed(graph, 75, send, offset)
        last_stamp, stopped_at = before[-1]
        graph.spin_for(0.5)  # the feed stops: 0.5 s of silence
        after = _feed(graph, 25, lambda k, t: send(75 + k, t), offset)
        first_stamp, resumed_at = after[0]
        graph.spin_until(lambda: any(s >= after[-1][0] for s, _, _ in out), 5.0)
        graph.spin_for(0.2)

        stamps = [s for s, _, _ in out]
        assert stamps == sorted(set(stamps)), "one output per stamp, in stamp order"
        fed = {s for s, _ in before}
        walking = [(s, frozen) for s, frozen, _ in out if s in fed and s > before[10][0]]
        assert len(walking) >= 60 and not any(frozen for _, frozen in walking), "walking targets while the feed runs"
        safe = [(s, at) for s, frozen, at in out if frozen and last_stamp < s < first_stamp]
        assert safe, f"no safe output in the silence: {proc.output()}"
        safe_stamp, safe_at = safe[0]
        delay = safe_at - stopped_at
        assert TIMEOUT_S < delay <= TIMEOUT_S + SLACK_PERIODS * PERIOD_S, f"the safe output came {delay:.3f} s after the last sample"
        assert TIMEOUT_S < (safe_stamp - last_stamp) / 1e9 <= TIMEOUT_S + SLACK_PERIODS * PERIOD_S  # at the driver's time then
        silence_s = (first_stamp - last_stamp) / 1e9
        assert len(safe) >= (silence_s - TIMEOUT_S) / PERIOD_S - 3, (len(safe), silence_s)  # one every period
        back = next(at for s, frozen, at in out if not frozen and s >= first_stamp)
        assert back - resumed_at <= SLACK_PERIODS * PERIOD_S, f"walking again {back - resumed_at:.3f} s after the feed resumed"
        print(f"safe output {delay * 1e3:.1f} ms after the last sample (stamped {(safe_stamp - last_stamp) / 1e6:.1f} ms after it), "
              f"{len(safe)} safe outputs in {silence_s:.3f} s of silence, walking again {(back - resumed_at) * 1e3:.1f} ms after resuming")
        assert diag.latest.get("watchdog_trips") == "2", diag.latest  # the silence, and the end of the feed
        assert int(diag.latest.get("rejected_imu", "0")) == 0
    finally:
        proc.stop()
