"""cpg_node as a process: fed stamped imu and gait_mode from this test, its cpg_state and
hip_targets equal huhr_core.planner.GaitPlanner's for the same inputs through the floor, the
transition and the wall; desired_yaw is wrapped and used from the next step; non-finite inputs
are rejected and counted on /diagnostics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.angles import wrap_to_pi
from huhr_core.attitude import Attitude, body_attitude, heading_rate, quaternion_from_attitude
from huhr_core.mode import TRANSITION, ModeSwitcher
from huhr_core.params import load_params
from huhr_core.planner import GaitPlanner
from huhr_core.scenario import load_scenario
from huhr_ros.msgs import fill_gait_mode, seconds, stamp_ns
from huhr_ros.testing import PERIOD_NS, DiagnosticsWatch, Graph, NodeProcess, imu_msg, ros_test_env, stamped, unique_namespace

STEPS = 350
YAW_STEP, YAW_COMMAND = 100, 2 * math.pi + 0.3  # wraps to 0.3
NAN_YAW_STEP = 150
NAN_IMU_STEP = 200
BAD_MODE_STEP = 230
START_TIMEOUT = 30.0


def pitch_of(t: float) -> float:
    """Floor, then the body pitching up onto the vertical wall between 3 and 5 s."""
    return 0.01 * math.sin(4.0 * t) + (math.pi / 2 - 0.02) * min(max((t - 3.0) / 2.0, 0.0), 1.0)


def distance_of(t: float) -> float:
    return max(1.5 - 0.35 * t, 0.05)


def orientation(t: float) -> np.ndarray:
    return quaternion_from_attitude(Attitude(roll=0.02 * math.sin(t), pitch=pitch_of(t), yaw=-0.6 + 0.04 * t))


@pytest.fixture(scope="module")
def node(tmp_path_factory):
    env = ros_test_env()
    ns = unique_namespace("cpg")
    proc = NodeProcess("huhr_cpg.cpg_node", tmp_path_factory.mktemp("cpg") / "cpg.log", ns,
                       {"scenario": "paper", "diagnostics_period": 0.1, "use_sim_time": True}, env)
    graph = Graph("cpg_test")
    yield graph, proc, ns
    graph.close()
    proc.stop()


def test_cpg_outputs_equal_the_core(node) -> None:
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Float64

    from huhr_msgs.msg import CpgState, GaitMode, HipTargets

    graph, proc, ns = node
    states: dict[int, object] = {}
    targets: dict[int, object] = {}
    graph.collect(CpgState, f"{ns}/cpg_state", fn=lambda m: states.__setitem__(stamp_ns(m.header.stamp), m))
    graph.collect(HipTargets, f"{ns}/hip_targets", fn=lambda m: targets.__setitem__(stamp_ns(m.header.stamp), m))
    pub_imu = graph.publisher(Imu, f"{ns}/imu")
    pub_mode = graph.publisher(GaitMode, f"{ns}/gait_mode")
    pub_yaw = graph.publisher(Float64, f"{ns}/desired_yaw")
    diag = DiagnosticsWatch(graph, f"{ns}/cpg")
    assert graph.spin_until(lambda: graph.matched() or not proc.running(), START_TIMEOUT) and proc.running(), proc.output()
    graph.spin_for(0.5)

    params, scenario = load_params(), load_scenario("paper")
    switcher = ModeSwitcher(params, scenario.pitches)
    planner = GaitPlanner(params)
    unchanged = GaitPlanner(params)  # the same inputs without the yaw command
    desired = scenario.desired_yaw
    expected: dict[int, object] = {}
    differs = False
    for k in range(STEPS):
        t_ns = k * PERIOD_NS
        t = seconds(t_ns)
        q = orientation(t)
        mode = switcher.update(t, body_attitude(q, 0.0).pitch, distance_of(t))
        if k == YAW_STEP:
            pub_yaw.publish(Float64(data=YAW_COMMAND))
            graph.spin_for(0.3)  # accepted at any time: from the next step on
            desired = float(wrap_to_pi(YAW_COMMAND))
        if k == NAN_YAW_STEP:
            pub_yaw.publish(Float64(data=math.nan))
            pub_yaw.publish(Float64(data=1e9))  # beyond gait.max_desired_yaw: rejected, not wrapped to a random angle
            graph.spin_for(0.3)
        mode_msg = stamped(fill_gait_mode(GaitMode(), mode), t_ns)
        if k == BAD_MODE_STEP:
            mode_msg.leg_wall_pitch[0] = math.inf
        pub_mode.publish(mode_msg)
        omega = (0.01, -0.02, 0.3 * math.sin(t))  # rad/s: the gyro, for the heading filter of (19)
        pub_imu.publish(imu_msg([math.nan, 0, 0, 1] if k == NAN_IMU_STEP else q, t_ns, omega))
        if k in (NAN_IMU_STEP, BAD_MODE_STEP):
            graph.spin_for(0.3)
            assert t_ns not in targets and t_ns not in states
            continue
        ref = mode.reference_pitch(body_attitude(q, 0.0).pitch)
        att = body_attitude(q, ref)
        args = (att.pitch, att.heading)
        rest = (mode.mode == TRANSITION, mode.leg_wall_pitch, mode.from_pitch, heading_rate(att.matrix, omega, ref))
        expected[t_ns] = planner.update(t, *args, desired, *rest)
        other = unchanged.update(t, *args, scenario.desired_yaw, *rest)
        differs = differs or not np.array_equal(other.position, expected[t_ns].position)
        assert graph.spin_until(lambda t_ns=t_ns: t_ns in targets and t_ns in states, 5.0), f"no output for step {k}\n{proc.output()}"

    assert differs, "the yaw command must change the targets for this test to mean anything"
    assert any(e.delta_theta.any() for e in expected.values())  # the transition mapping (14) was used
    assert set(targets) == set(states) == set(expected)
    for t_ns, ref in expected.items():
        s, h = states[t_ns], targets[t_ns]
        for name in ("u", "v", "phase"):
            np.testing.assert_array_equal(np.asarray(getattr(s, name)), getattr(ref, name), err_msg=f"{name} at {t_ns}")
        assert [bool(b) for b in s.stance] == [bool(b) for b in ref.stance]
        np.testing.assert_array_equal(np.asarray(s.cycle), ref.cycle)
        for name in ("position", "velocity", "support_angle", "swing_angle", "wall_pitch", "delta_theta"):
            np.testing.assert_array_equal(np.asarray(getattr(h, name)), getattr(ref, name), err_msg=f"{name} at {t_ns}")
    positions = np.array([targets[t].position for t in sorted(targets)])
    assert positions[-1].min() > 2 * math.pi  # unwrapped: past a full turn

    assert graph.spin_until(lambda: diag.count("steps") == len(expected), 3.0)
    assert diag.count("rejected_desired_yaw") == 2
    assert float(diag.latest["desired_yaw"]) == float(wrap_to_pi(YAW_COMMAND))
    assert diag.count("rejected_imu") == 1
    assert diag.count("rejected_gait_mode") == 1
    assert diag.count("steps_dropped") == 2
