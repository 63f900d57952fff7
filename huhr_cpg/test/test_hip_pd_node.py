"""hip_pd_node as a process: fed stamped hip_targets and joint_states from this test, its
hip_efforts equal huhr_core.pd.pd_torque's (wrapped error, clamped) for the same inputs; a set
of hip_motor.kp is validated and applied; non-finite inputs are rejected and counted."""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.params import load_params
from huhr_core.pd import pd_torque
from huhr_ros.msgs import JOINT_NAMES, stamp_ns
from huhr_ros.testing import PERIOD_NS, DiagnosticsWatch, Graph, NodeProcess, joint_state_msg, ros_test_env, stamped, unique_namespace

STEPS = 200
SET_KP_STEP, NEW_KP = 120, 5.0
NAN_JOINT_STEP, NAN_TARGET_STEP = 60, 90
START_TIMEOUT = 30.0


@pytest.fixture(scope="module")
def node(tmp_path_factory):
    env = ros_test_env()
    ns = unique_namespace("pd")
    proc = NodeProcess("huhr_cpg.hip_pd_node", tmp_path_factory.mktemp("pd") / "pd.log", ns,
                       {"diagnostics_period": 0.1, "use_sim_time": True}, env)
    graph = Graph("hip_pd_test")
    yield graph, proc, ns
    graph.close()
    proc.stop()


def set_parameter(graph, ns: str, name: str, value: float):
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.msg import ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    client = graph.node.create_client(SetParameters, f"{ns}/hip_pd/set_parameters")
    assert graph.spin_until(client.service_is_ready, 10.0)
    req = SetParameters.Request()
    req.parameters = [ParameterMsg(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value))]
    future = client.call_async(req)
    assert graph.spin_until(future.done, 10.0)
    return future.result().results[0]


def test_efforts_equal_the_core(node) -> None:
    from sensor_msgs.msg import JointState

    from huhr_msgs.msg import HipEfforts, HipTargets

    graph, proc, ns = node
    got: dict[int, np.ndarray] = {}
    graph.collect(HipEfforts, f"{ns}/hip_efforts", fn=lambda m: got.__setitem__(stamp_ns(m.header.stamp), np.asarray(m.effort)))
    pub_joints = graph.publisher(JointState, f"{ns}/joint_states")
    pub_targets = graph.publisher(HipTargets, f"{ns}/hip_targets")
    diag = DiagnosticsWatch(graph, f"{ns}/hip_pd")
    assert graph.spin_until(lambda: graph.matched() or not proc.running(), START_TIMEOUT) and proc.running(), proc.output()
    graph.spin_for(0.5)

    m = load_params().hip_motor
    kp = m.kp
    rng = np.random.default_rng(4)
    qd = np.pi + np.array([0.0, np.pi, np.pi, 0.0, 0.0, np.pi])
    expected: dict[int, np.ndarray] = {}
    for k in range(STEPS):
        t_ns = k * PERIOD_NS
        if k == SET_KP_STEP:
            refused = set_parameter(graph, ns, "hip_motor.kp", -1.0)
            assert not refused.successful and "hip_motor.kp" in refused.reason
            assert set_parameter(graph, ns, "hip_motor.kp", NEW_KP).successful
            kp = NEW_KP
        dqd = 2.0 + rng.normal(0.0, 0.5, 6)
        qd = qd + dqd * 0.02
        error = rng.normal(0.0, 0.3 if k % 7 else 2.0, 6)  # now and then far off: the clamp
        q = np.mod(qd - error, 2 * np.pi)  # the encoder reads modulo 2 pi
        dq = dqd + rng.normal(0.0, 0.2, 6)
        targets = HipTargets()
        targets.position, targets.velocity = qd, dqd
        bad_q = q.copy()
        bad_q[2] = math.nan
        names = list(JOINT_NAMES)[::-1]  # by name, not by position in the message
        pub_joints.publish(joint_state_msg((bad_q if k == NAN_JOINT_STEP else q)[::-1], dq[::-1], t_ns, names))
        if k == NAN_TARGET_STEP:
            targets.velocity[0] = math.inf
        pub_targets.publish(stamped(targets, t_ns))
        if k in (NAN_JOINT_STEP, NAN_TARGET_STEP):
            graph.spin_for(0.3)
            assert t_ns not in got
            continue
        expected[t_ns] = pd_torque(qd, dqd, q, dq, kp, m.kd, m.effort_limit)
        assert graph.spin_until(lambda t_ns=t_ns: t_ns in got, 5.0), f"no hip_efforts for step {k}\n{proc.output()}"

    assert set(got) == set(expected)
    for t_ns, tau in expected.items():
        np.testing.assert_array_equal(got[t_ns], tau, err_msg=str(t_ns))
    efforts = np.array(list(got.values()))
    assert np.all(np.abs(efforts) <= m.effort_limit) and np.any(np.abs(efforts) == m.effort_limit)  # clamped, and it mattered
    assert graph.spin_until(lambda: diag.count("steps") == len(expected), 3.0)
    assert diag.count("rejected_joint_states") == 1 and diag.count("rejected_hip_targets") == 1
    assert diag.count("steps_dropped") == 2
