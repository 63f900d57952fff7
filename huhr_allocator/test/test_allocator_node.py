"""allocator_node as a process: fed stamped imu, joint_states, gait_mode, cpg_state and
hip_efforts from this test, its thrust equals huhr_core.allocation.ThrustPlanner's for the same
inputs (thrusts, saturation flags, and the wrenches converted to base_link) on the floor, in
the transition and on the wall; non-finite inputs are rejected and counted; a bad parameter
file ends the node with exit code 2 and one line."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

from huhr_core.allocation import ThrustPlanner
from huhr_core.attitude import Attitude, body_attitude, quaternion_from_attitude
from huhr_core.frames import wrench_to_ros
from huhr_core.mode import TRANSITION, ModeSwitcher
from huhr_core.params import default_params_file, load_params
from huhr_core.pd import pd_torque
from huhr_core.planner import GaitPlanner
from huhr_core.scenario import load_scenario
from huhr_ros.msgs import fill_cpg_state, fill_gait_mode, seconds, stamp_ns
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

STEPS = 300
STIFF_KP = 10.0
"""N m/rad of the test's own PD: stiff enough that the pressing of (4) saturates the thrusters at some steps."""
NAN_EFFORT_STEP, NAN_CPG_STEP = 40, 70
START_TIMEOUT = 30.0


def orientation(t: float) -> np.ndarray:
    pitch = 0.01 * math.sin(4.0 * t) + (math.pi / 2 - 0.02) * min(max((t - 2.0) / 2.0, 0.0), 1.0)
    return quaternion_from_attitude(Attitude(roll=0.05 * math.sin(2.0 * t), pitch=pitch, yaw=-0.4 + 0.06 * t))


@pytest.fixture(scope="module")
def node(tmp_path_factory):
    env = ros_test_env()
    ns = unique_namespace("alloc")
    tmp = tmp_path_factory.mktemp("alloc")
    proc = NodeProcess("huhr_allocator.allocator_node", tmp / "alloc.log", ns,
                       {"scenario": "paper", "diagnostics_period": 0.1, "use_sim_time": True}, env)
    graph = Graph("allocator_test")
    yield graph, proc, ns, tmp, env
    graph.close()
    proc.stop()


def wrench_of(w) -> np.ndarray:
    return np.array([w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z])


def test_thrust_equals_the_core(node) -> None:
    from sensor_msgs.msg import Imu, JointState

    from huhr_msgs.msg import CpgState, GaitMode, HipEfforts, ThrusterCommand

    graph, proc, ns, _, _ = node
    got: dict[int, object] = {}
    graph.collect(ThrusterCommand, f"{ns}/thrust", fn=lambda m: got.__setitem__(stamp_ns(m.header.stamp), m))
    pubs = {
        "imu": graph.publisher(Imu, f"{ns}/imu"),
        "joint_states": graph.publisher(JointState, f"{ns}/joint_states"),
        "gait_mode": graph.publisher(GaitMode, f"{ns}/gait_mode"),
        "cpg_state": graph.publisher(CpgState, f"{ns}/cpg_state"),
        "hip_efforts": graph.publisher(HipEfforts, f"{ns}/hip_efforts"),
    }
    diag = DiagnosticsWatch(graph, f"{ns}/allocator")
    assert graph.spin_until(lambda: graph.matched() or not proc.running(), START_TIMEOUT) and proc.running(), proc.output()
    graph.spin_for(0.5)

    params, scenario = load_params(), load_scenario("paper")
    m = params.hip_motor
    switcher, planner, thrusts = ModeSwitcher(params, scenario.pitches), GaitPlanner(params), ThrustPlanner(params)
    rng = np.random.default_rng(7)
    order = random.Random(3)
    expected: dict[int, object] = {}
    for k in range(STEPS):
        t_ns = k * PERIOD_NS
        t = seconds(t_ns)
        quat = orientation(t)
        pitch = body_attitude(quat, 0.0).pitch
        mode = switcher.update(t, pitch, max(1.2 - 0.4 * t, 0.05))
        att = body_attitude(quat, mode.reference_pitch(pitch))
        transition = mode.mode == TRANSITION
        cpg = planner.update(t, att.pitch, att.heading, 0.0, transition, mode.leg_wall_pitch, mode.from_pitch)
        q = np.mod(cpg.position - rng.normal(0.0, 0.4, 6), 2 * np.pi)
        dq = cpg.velocity + rng.normal(0.0, 0.3, 6)
        tau = pd_torque(cpg.position, cpg.velocity, q, dq, STIFF_KP, m.kd, m.effort_limit)
        efforts = HipEfforts()
        efforts.effort = tau.copy()
        if k == NAN_EFFORT_STEP:
            efforts.effort[3] = math.nan
        state = fill_cpg_state(CpgState(), cpg)
        if k == NAN_CPG_STEP:
            state.u[0] = math.nan
        msgs = [
            (pubs["imu"], imu_msg(quat, t_ns)),
            (pubs["joint_states"], joint_state_msg(q, dq, t_ns)),
            (pubs["gait_mode"], stamped(fill_gait_mode(GaitMode(), mode), t_ns)),
            (pubs["cpg_state"], stamped(state, t_ns)),
            (pubs["hip_efforts"], stamped(efforts, t_ns)),
        ]
        order.shuffle(msgs)
        for pub, msg in msgs:
            pub.publish(msg)
        if k in (NAN_EFFORT_STEP, NAN_CPG_STEP):
            graph.spin_for(0.3)
            assert t_ns not in got
            continue
        expected[t_ns] = (thrusts.update(tau, q, cpg.stance, att, mode.leg_wall_pitch, transition, cpg.heading_error,
                                      mode.wall_pitch - mode.from_pitch), transition)
        assert graph.spin_until(lambda t_ns=t_ns: t_ns in got, 5.0), f"no thrust for step {k}\n{proc.output()}"

    assert set(got) == set(expected)
    limit = params.thrusters.limit
    for t_ns, (ref, _) in expected.items():
        msg = got[t_ns]
        assert msg.header.frame_id == "base_link"
        np.testing.assert_array_equal(np.asarray(msg.thrust), ref.thrust, err_msg=str(t_ns))
        assert [bool(s) for s in msg.saturated] == [bool(s) for s in ref.saturated]
        np.testing.assert_array_equal(wrench_of(msg.requested), wrench_to_ros(ref.requested))
        np.testing.assert_array_equal(wrench_of(msg.unallocated), wrench_to_ros(ref.unallocated))
        assert np.all(np.abs(np.asarray(msg.thrust)) <= limit)
    refs = [r for r, _ in expected.values()]
    assert any(r.saturated.any() for r in refs) and any(not r.saturated.any() for r in refs)  # both regimes covered
    assert any(tr for _, tr in expected.values()) and not all(tr for _, tr in expected.values())
    assert graph.spin_until(lambda: diag.count("steps") == len(expected), 3.0)
    assert diag.count("rejected_hip_efforts") == 1 and diag.count("rejected_cpg_state") == 1
    assert diag.count("steps_dropped") == 2


def test_depth_is_optional_and_a_bad_one_is_rejected_with_its_reason(node) -> None:
    """The run above had no depth publisher, and every step had its thrust: depth is not waited for
    without one. With one, a bad reading is counted with its reason (huhr_ros.msgs.depth_pressure)
    and the node goes on."""
    from sensor_msgs.msg import FluidPressure

    from huhr_core.depth import DEPTH_FRAME

    graph, proc, ns, _, _ = node
    pub = graph.publisher(FluidPressure, f"{ns}/depth")
    diag = DiagnosticsWatch(graph, f"{ns}/allocator")
    assert graph.spin_until(lambda: diag.count("publishers_depth") >= 1 or not proc.running(), START_TIMEOUT), proc.output()
    assert diag.count("rejected_depth") == 0
    bad = [("depth_sensor", float("nan")), ("base_link", 120_000.0), ("depth_sensor", -1.0)]
    for k, (frame, pressure) in enumerate([(DEPTH_FRAME, 120_000.0)] + bad):
        msg = stamped(FluidPressure(), k * PERIOD_NS)
        msg.header.frame_id, msg.fluid_pressure, msg.variance = frame, pressure, 400.0
        pub.publish(msg)
    assert graph.spin_until(lambda: diag.count("rejected_depth") == len(bad), 5.0), (diag.count("rejected_depth"), proc.output())
    assert proc.running()


def test_bad_parameter_file_exits_2_with_one_line(node) -> None:
    _, _, _, tmp, env = node
    bad = tmp / "bad.params.yaml"
    bad.write_text(default_params_file().read_text().replace("limit: 40.0", "limit: -40.0"))
    proc = NodeProcess("huhr_allocator.allocator_node", tmp / "bad.log", None, {"params_file": str(bad)}, env)
    assert proc.wait(timeout=30) == 2
    out = proc.output()
    errors = [line for line in out.splitlines() if "ERROR" in line]
    assert len(errors) == 1, out
    assert str(bad) in errors[0] and "thrusters.limit" in errors[0] and "must be > 0 N" in errors[0]
    assert "Traceback" not in out
