"""The controller nodes' watchdogs, one node at a time, fed from this test on sim time.

- cpg: imu goes silent for 0.4 s while /clock goes on. After safety.watchdog_timeout the node
  publishes, at every step, the last targets again with target velocity 0 (the gait frozen) and
  /diagnostics is ERROR; when imu is back the targets go on with no jump.
- allocator: hip_efforts goes silent (the hip PD died). After the timeout every step, also
  those with no hip_efforts at all, gets the last thrust command again; then normal thrust.
- mode_switcher: wall_distance goes silent while its publisher stays. The node does not wait for
  it (huhr run's join_timeout is 30 s): every step gets its gait mode, from the pitch fallback.
Each node publishes exactly one output per stamp, in stamp order.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.attitude import Attitude, quaternion_from_attitude
from huhr_core.mode import ModeSwitcher
from huhr_core.params import load_params
from huhr_core.planner import GaitPlanner
from huhr_core.scenario import load_scenario
from huhr_ros.msgs import fill_cpg_state, fill_gait_mode, stamp_ns, time_from_ns
from huhr_ros.testing import (
    PERIOD_NS,
    DiagnosticsWatch,
    Graph,
    NodeProcess,
    imu_msg,
    joint_state_msg,
    ros_test_env,
    stamped,
    unique_namespace,
)

START_TIMEOUT = 30.0
ACK_TIMEOUT_S = 10.0


def _delivered(*pubs) -> None:
    """Until every reader has acknowledged what ``pubs`` sent: it is in the node before anything
    sent after this (DDS orders one topic's samples, not two topics'), so what a test sends next
    comes after it, whatever the machine's load (huhr_core.silence)."""
    from rclpy.duration import Duration

    assert all(p.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S)) for p in pubs), "a sample was not acknowledged"
SILENT_FROM, SILENT_TO = 60, 80  # steps without the input: 0.4 s
STEPS = 130
ERROR = 2


def _clock(t_ns: int):
    from rosgraph_msgs.msg import Clock

    return Clock(clock=time_from_ns(t_ns))


def _q(t: float) -> np.ndarray:
    return quaternion_from_attitude(Attitude(roll=0.0, pitch=0.01 * math.sin(3 * t), yaw=0.2))


@pytest.fixture()
def graph():
    ros_test_env()
    g = Graph("watchdog_test")
    yield g
    g.close()


def _start(graph: Graph, module: str, tag: str, tmp_path, ns: str) -> NodeProcess:
    return NodeProcess(module, tmp_path / f"{tag}.log", ns, {"scenario": "paper", "diagnostics_period": 0.05, "use_sim_time": True},
                       ros_test_env())


def test_cpg_freezes_on_a_silent_imu_and_resumes_without_a_jump(graph: Graph, tmp_path) -> None:
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState

    from huhr_msgs.msg import GaitMode, HipTargets, ThrusterCommand

    ns = unique_namespace("wd_cpg")
    proc = _start(graph, "huhr_cpg.cpg_node", "cpg", tmp_path, ns)
    try:
        targets: dict[int, object] = {}
        stamps: list[int] = []
        graph.collect(HipTargets, f"{ns}/hip_targets", fn=lambda m: (stamps.append(stamp_ns(m.header.stamp)),
                                                                      targets.__setitem__(stamp_ns(m.header.stamp), m)))
        pubs = {name: graph.publisher(t, f"{ns}/{name}") for name, t in
                (("imu", Imu), ("gait_mode", GaitMode), ("joint_states", JointState), ("thrust", ThrusterCommand))}
        clock = graph.publisher(Clock, "/clock")
        diag = DiagnosticsWatch(graph, f"{ns}/cpg")
        assert graph.spin_until(lambda: graph.matched() or not proc.running(), START_TIMEOUT) and proc.running(), proc.output()
        graph.spin_for(0.5)
        params = load_params()
        switcher = ModeSwitcher(params, load_scenario("paper").pitches)
        levels_in_silence: list[int] = []
        timeout_steps = round(params.safety.watchdog_timeout * 1e9 / PERIOD_NS)
        for k in range(STEPS):
            t_ns = k * PERIOD_NS
            t = t_ns / 1e9
            clock.publish(_clock(t_ns))
            pubs["gait_mode"].publish(stamped(fill_gait_mode(GaitMode(), switcher.update(t, 0.0, None)), t_ns))
            pubs["joint_states"].publish(joint_state_msg(np.zeros(6), np.zeros(6), t_ns))
            pubs["thrust"].publish(stamped(ThrusterCommand(), t_ns))
            silent = SILENT_FROM <= k < SILENT_TO
            if not silent:
                pubs["imu"].publish(imu_msg(_q(t), t_ns))
            if k == SILENT_TO:  # back: the node has it before the next tick
                _delivered(pubs["imu"])
            if silent and k <= SILENT_FROM + timeout_steps:  # not yet judged silent: no output can come
                graph.spin_for(0.15)
                continue
            assert graph.spin_until(lambda t_ns=t_ns: t_ns in targets or not proc.running(), 5.0), f"no targets at step {k}"
            if silent:
                graph.spin_for(0.06)
                levels_in_silence.append(diag.levels[-1] if diag.levels else -1)
        assert stamps == sorted(set(stamps)), "one output per stamp, in stamp order"
        pos = {s: np.asarray(m.position) for s, m in targets.items()}
        vel = {s: np.asarray(m.velocity) for s, m in targets.items()}
        last_normal = (SILENT_FROM - 1) * PERIOD_NS
        frozen = [s for s in sorted(pos) if SILENT_FROM * PERIOD_NS <= s < SILENT_TO * PERIOD_NS]
        assert len(frozen) == SILENT_TO - SILENT_FROM - timeout_steps  # every step once judged silent
        for s in frozen:  # the gait frozen: the last targets again, at rest
            np.testing.assert_array_equal(pos[s], pos[last_normal])
            assert not np.any(vel[s])
        assert not np.any(vel[SILENT_TO * PERIOD_NS])  # the step the imu comes back is still judged on the silence
        assert ERROR in levels_in_silence, f"diagnostics levels during the silence: {levels_in_silence}"
        # back: the network goes on from where it stood; the first step moves like any normal step
        normal_steps = [np.abs(pos[(k + 1) * PERIOD_NS] - pos[k * PERIOD_NS]).max() for k in range(20, SILENT_FROM - 1)]
        first = np.abs(pos[(SILENT_TO + 1) * PERIOD_NS] - pos[SILENT_TO * PERIOD_NS]).max()
        assert 0 < first <= max(normal_steps) + 1e-9, (first, max(normal_steps))
        assert any(np.any(vel[s]) for s in pos if s > (SILENT_TO + 1) * PERIOD_NS)  # walking again
        assert diag.latest.get("watchdog_trips") == "1" and diag.latest.get("safe_state") == "false"
    finally:
        proc.stop()


@pytest.mark.parametrize("clock_first", [True, False], ids=["clock_first", "inputs_first"])
def test_allocator_holds_the_adhesion_thrust_while_hip_efforts_is_silent(graph: Graph, tmp_path, clock_first: bool) -> None:
    """Also: the same outputs whether a step's /clock tick or its inputs come first. The steps that
    waited for hip_efforts before it was judged silent get no output either way (they got late safe
    outputs or none, by that order, and a recorded fault run did not replay)."""
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState

    from huhr_msgs.msg import CpgState, GaitMode, HipEfforts, ThrusterCommand

    ns = unique_namespace("wd_alloc")
    proc = _start(graph, "huhr_allocator.allocator_node", "allocator", tmp_path, ns)
    try:
        thrust: dict[int, np.ndarray] = {}
        stamps: list[int] = []
        graph.collect(ThrusterCommand, f"{ns}/thrust", fn=lambda m: (stamps.append(stamp_ns(m.header.stamp)),
                                                                      thrust.__setitem__(stamp_ns(m.header.stamp), np.asarray(m.thrust))))
        pubs = {name: graph.publisher(t, f"{ns}/{name}") for name, t in (
            ("imu", Imu), ("joint_states", JointState), ("gait_mode", GaitMode), ("cpg_state", CpgState), ("hip_efforts", HipEfforts))}
        clock = graph.publisher(Clock, "/clock")
        diag = DiagnosticsWatch(graph, f"{ns}/allocator")
        assert graph.spin_until(lambda: graph.matched() or not proc.running(), START_TIMEOUT) and proc.running(), proc.output()
        graph.spin_for(0.5)
        params = load_params()
        planner = GaitPlanner(params)
        switcher = ModeSwitcher(params, load_scenario("paper").pitches)
        timeout_steps = round(params.safety.watchdog_timeout * 1e9 / PERIOD_NS)
        errors = 0
        for k in range(STEPS):
            t_ns = k * PERIOD_NS
            t = t_ns / 1e9
            out = planner.update(t, 0.0, 0.2, 0.0, False, np.zeros(6), 0.0)
            if clock_first:
                clock.publish(_clock(t_ns))
            pubs["imu"].publish(imu_msg(_q(t), t_ns))
            pubs["joint_states"].publish(joint_state_msg(np.mod(out.position, 2 * np.pi), out.velocity, t_ns))
            pubs["gait_mode"].publish(stamped(fill_gait_mode(GaitMode(), switcher.update(t, 0.0, None)), t_ns))
            pubs["cpg_state"].publish(stamped(fill_cpg_state(CpgState(), out), t_ns))
            silent = SILENT_FROM <= k < SILENT_TO
            if not silent:
                efforts = HipEfforts()
                efforts.effort = 2.0 * np.sin(np.arange(6) + 3 * t)  # stance torques: the pressing changes every step
                pubs["hip_efforts"].publish(stamped(efforts, t_ns))
            if not clock_first:
                # The inputs first: the node computes the step from them alone and publishes it
                # before the tick goes out (none comes in the first timeout of the silence).
                if not (silent and k <= SILENT_FROM + timeout_steps):
                    assert graph.spin_until(lambda t_ns=t_ns: t_ns in thrust or not proc.running(), 5.0), f"no thrust at step {k}"
                clock.publish(_clock(t_ns))
            elif k == SILENT_TO:  # back: the node has it before the next tick
                _delivered(pubs["hip_efforts"])
            if silent and k <= SILENT_FROM + timeout_steps:
                graph.spin_for(0.15)
                continue
            assert graph.spin_until(lambda t_ns=t_ns: t_ns in thrust or not proc.running(), 5.0), f"no thrust at step {k}"
            if silent:
                graph.spin_for(0.06)
                errors += bool(diag.levels) and diag.levels[-1] == ERROR
        graph.spin_for(0.3)
        assert stamps == sorted(set(stamps)), "one output per stamp, in stamp order"
        last_normal = thrust[(SILENT_FROM - 1) * PERIOD_NS]
        held = [s for s in sorted(thrust) if SILENT_FROM * PERIOD_NS <= s <= SILENT_TO * PERIOD_NS]
        assert len(held) == SILENT_TO - SILENT_FROM - timeout_steps + 1
        for s in held:
            np.testing.assert_array_equal(thrust[s], last_normal)
        assert np.any(np.abs(last_normal) > 0.1)  # there was an adhesion thrust to hold
        after = [thrust[s] for s in sorted(thrust) if s > SILENT_TO * PERIOD_NS]
        assert any(not np.array_equal(a, last_normal) for a in after)  # allocating again
        assert all(np.all(np.abs(a) <= params.thrusters.limit) and np.all(np.isfinite(a)) for a in thrust.values())
        assert errors > 0 and diag.latest.get("silent_inputs") == ""
        assert graph.spin_until(lambda: diag.count("steps_given_up") == timeout_steps, 3.0), diag.latest
    finally:
        proc.stop()


def test_mode_switcher_does_not_wait_for_a_silent_range_sensor(graph: Graph, tmp_path) -> None:
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, Range

    from huhr_msgs.msg import GaitMode
    from huhr_ros.testing import range_msg

    ns = unique_namespace("wd_mode")
    proc = NodeProcess("huhr_cpg.mode_switcher_node", tmp_path / "mode.log", ns,
                       {"scenario": "paper", "diagnostics_period": 0.05, "join_timeout": 30.0, "use_sim_time": True}, ros_test_env())
    try:
        stamps: list[int] = []
        graph.collect(GaitMode, f"{ns}/gait_mode", fn=lambda m: stamps.append(stamp_ns(m.header.stamp)))
        pub_imu, pub_range = graph.publisher(Imu, f"{ns}/imu"), graph.publisher(Range, f"{ns}/wall_distance")
        clock = graph.publisher(Clock, "/clock")
        diag = DiagnosticsWatch(graph, f"{ns}/mode_switcher")
        assert graph.spin_until(lambda: graph.matched() or not proc.running(), START_TIMEOUT) and proc.running(), proc.output()
        graph.spin_for(0.5)
        timeout_steps = round(load_params().safety.watchdog_timeout * 1e9 / PERIOD_NS)
        for k in range(STEPS):
            t_ns = k * PERIOD_NS
            clock.publish(_clock(t_ns))
            if not SILENT_FROM <= k < SILENT_TO:
                pub_range.publish(range_msg(2.0, t_ns))
            pub_imu.publish(imu_msg(_q(t_ns / 1e9), t_ns))
            if SILENT_FROM <= k <= SILENT_FROM + timeout_steps:
                graph.spin_for(0.05)  # these resolve once the range has been silent for the timeout
                continue
            assert graph.spin_until(lambda t_ns=t_ns: t_ns in stamps or not proc.running(), 5.0), f"no gait_mode at step {k}"
        graph.spin_for(0.3)
        assert stamps == [k * PERIOD_NS for k in range(STEPS)]  # every step once, in order: none waited 30 s
        assert diag.latest.get("safe_state") == "false" and diag.latest.get("watchdog_trips") == "0"  # no fault: a fallback
    finally:
        proc.stop()
