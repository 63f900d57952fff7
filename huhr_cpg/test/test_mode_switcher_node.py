"""mode_switcher_node as a process: fed stamped imu and wall_distance from this test, its
gait_mode equals huhr_core.mode.ModeSwitcher's for the same inputs, over two transitions
(floor, 45-degree ramp, wall), with the pitch-rise fallback when no range sensor is present,
and with rejected (NaN) inputs counted on /diagnostics."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

from huhr_core.attitude import Attitude, body_attitude, quaternion_from_attitude
from huhr_core.mode import CLIMB, TRANSITION, ModeSwitcher
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_ros.msgs import seconds, stamp_ns
from huhr_ros.testing import PERIOD_NS, DiagnosticsWatch, Graph, NodeProcess, imu_msg, range_msg, ros_test_env, unique_namespace

STEPS = 400
NAN_RANGE_STEP = 50
NAN_IMU_STEP = 80
START_TIMEOUT = 30.0


def pitch_profile(t: float) -> float:
    """Floor, a ramp to 45 degrees, a climb to (almost) 90 degrees, with a gait wobble."""
    wobble = 0.02 * math.sin(3.0 * t)
    if t < 1.5:
        base = 0.0
    elif t < 3.0:
        base = (t - 1.5) / 1.5 * math.pi / 4
    elif t < 5.0:
        base = math.pi / 4
    elif t < 6.5:
        base = math.pi / 4 + (t - 5.0) / 1.5 * math.pi / 4
    else:
        base = math.pi / 2 - 0.03
    return base + wobble


def distance_profile(t: float) -> float:
    if t < 0.2:
        return math.inf  # nothing within range (REP-117)
    if t < 3.0:
        return max(1.2 - 0.5 * t, 0.05)
    return max(1.0 - 0.25 * (t - 3.0), 0.05)


def orientation(t: float, pitch: float) -> np.ndarray:
    return quaternion_from_attitude(Attitude(roll=0.01 * math.sin(t), pitch=pitch, yaw=-0.3 + 0.05 * t))


def fallback_pitch(t: float) -> float:
    """A pitch jump of 0.4 rad within 0.5 s at t = 2 s (the front legs on a wall, no range sensor)."""
    return 0.01 * math.sin(5.0 * t) + 0.4 * min(max((t - 2.0) / 0.5, 0.0), 1.0)


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    env = ros_test_env()
    tmp = tmp_path_factory.mktemp("mode_switcher")
    ns_range, ns_fallback = unique_namespace("mode"), unique_namespace("mode_fallback")
    common = {"scenario": "ramp_then_wall", "diagnostics_period": 0.1, "use_sim_time": True}
    procs = [NodeProcess("huhr_cpg.mode_switcher_node", tmp / f"{n}.log", ns, common, env)
             for n, ns in (("range", ns_range), ("fallback", ns_fallback))]
    graph = Graph("mode_switcher_test")
    yield graph, procs, ns_range, ns_fallback
    graph.close()
    for p in procs:
        p.stop()


def _run(graph, proc, ns, *, with_range: bool, pitch_fn, steps: int, nan_range_step=None, nan_imu_step=None):
    from sensor_msgs.msg import Imu, Range

    from huhr_msgs.msg import GaitMode

    got: dict[int, object] = {}
    graph.collect(GaitMode, f"{ns}/gait_mode", fn=lambda m: got.__setitem__(stamp_ns(m.header.stamp), m))
    pub_imu = graph.publisher(Imu, f"{ns}/imu")
    pub_range = graph.publisher(Range, f"{ns}/wall_distance") if with_range else None
    diag = DiagnosticsWatch(graph, f"{ns}/mode_switcher")
    assert graph.spin_until(lambda: graph.matched() or not proc.running(), START_TIMEOUT) and proc.running(), proc.output()
    graph.spin_for(0.5)

    params = load_params()
    reference = ModeSwitcher(params, load_scenario("ramp_then_wall").pitches)
    expected: dict[int, object] = {}
    rng = random.Random(1)
    for k in range(steps):
        t_ns = k * PERIOD_NS
        t = seconds(t_ns)
        q = orientation(t, pitch_fn(t))
        d = distance_profile(t)
        msgs = []
        if k == nan_imu_step:
            msgs.append((pub_imu, imu_msg([math.nan, 0.0, 0.0, 1.0], t_ns)))
        else:
            msgs.append((pub_imu, imu_msg(q, t_ns)))
        if with_range:
            msgs.append((pub_range, range_msg(math.nan if k == nan_range_step else d, t_ns)))
        rng.shuffle(msgs)  # the join does not depend on the arrival order
        for pub, m in msgs:
            pub.publish(m)
        if k == nan_imu_step:
            graph.spin_for(0.3)
            assert t_ns not in got, "a step with a rejected imu must not be published"
            continue
        distance = d if (with_range and k != nan_range_step) else None
        expected[t_ns] = reference.update(t, body_attitude(q, 0.0).pitch, distance)
        assert graph.spin_until(lambda t_ns=t_ns: t_ns in got, 5.0), f"no gait_mode for step {k}\n{proc.output()}"
    graph.spin_until(lambda: diag.count("steps") >= len(expected), 3.0)
    return got, expected, diag


def _assert_equal(got, expected) -> None:
    assert set(got) == set(expected)
    for t_ns, ref in expected.items():
        m = got[t_ns]
        assert (m.mode, m.wall_index, m.c1, m.c2) == (ref.mode, ref.wall_index, ref.c1, ref.c2), t_ns
        assert m.wall_pitch == ref.wall_pitch
        np.testing.assert_array_equal(np.asarray(m.leg_wall_pitch), ref.leg_wall_pitch)


def test_gait_mode_equals_the_core_over_floor_ramp_and_wall(setup) -> None:
    graph, procs, ns, _ = setup
    got, expected, diag = _run(graph, procs[0], ns, with_range=True, pitch_fn=pitch_profile, steps=STEPS,
                               nan_range_step=NAN_RANGE_STEP, nan_imu_step=NAN_IMU_STEP)
    modes = [(e.mode, e.wall_index) for e in expected.values()]
    assert (TRANSITION, 1) in modes and (TRANSITION, 2) in modes and modes[-1] == (CLIMB, 2)  # both transitions happened
    assert len({tuple(e.leg_wall_pitch) for e in expected.values()}) >= 5  # the legs moved plane by plane
    _assert_equal(got, expected)
    # the rejected inputs: a NaN range falls back to the pitch rise for its step, a NaN imu drops its step.
    # A rejected sample is as if it had not come (huhr_ros.sync: a stray publisher's garbage must not
    # decide a step), so the NaN range's step waits for a valid range, as for a late one, and goes on
    # without one after join_timeout (here no later range can supersede it: the test sends step by step).
    assert diag.count("rejected_wall_distance") == 1
    assert diag.count("rejected_imu") == 1
    assert diag.count("steps_dropped") == 1
    assert diag.count("steps") == len(expected)
    assert diag.count("joined_exact") == len(expected) - 1
    assert diag.count("joined_within_tolerance") == 1 and diag.count("join_timeouts") == 1


def test_pitch_rise_fallback_without_a_range_sensor(setup) -> None:
    graph, procs, _, ns = setup
    got, expected, diag = _run(graph, procs[1], ns, with_range=False, pitch_fn=fallback_pitch, steps=200)
    first = next(e for e in expected.values() if e.mode == TRANSITION)
    assert 2.0 < first.t < 2.6 and first.c1  # c1 from the pitch rise alone
    _assert_equal(got, expected)
    assert diag.count("rejected_total") == 0
