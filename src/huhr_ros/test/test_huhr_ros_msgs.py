"""Input checks of huhr_ros.msgs for the gyro and the heading error (the filter and yaw moment of (19))."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rclpy")

from sensor_msgs.msg import Imu  # noqa: E402

from huhr_msgs.msg import CpgState  # noqa: E402
from huhr_ros import msgs  # noqa: E402


def _imu(omega=(0.1, -0.2, 0.3), covariance0: float = 0.0) -> Imu:
    m = Imu()
    m.header.frame_id = "base_link"  # the default mapping's imu_frame_id (huhr_ros.mapping)
    m.orientation.w = 1.0
    m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = omega
    m.angular_velocity_covariance[0] = covariance0
    return m


def test_imu_motion_gives_the_gyro_or_none_when_it_is_not_provided() -> None:
    (q, omega), reason = msgs.imu_motion(_imu())
    assert reason == "" and np.array_equal(q, [0, 0, 0, 1]) and np.array_equal(omega, [0.1, -0.2, 0.3])
    (_, omega), reason = msgs.imu_motion(_imu(covariance0=-1.0))  # REP-145: no gyro
    assert omega is None and reason == ""


def test_a_non_finite_gyro_rejects_the_message_and_says_why() -> None:
    value, reason = msgs.imu_motion(_imu(omega=(0.0, math.nan, 0.0)))
    assert value is None and reason == "imu.angular_velocity[1] = nan is not finite"


def test_cpg_state_gives_stance_and_a_finite_heading_error() -> None:
    m = CpgState()
    m.stance = [True, False, False, True, True, False]
    m.heading_error = -0.25
    (stance, error), reason = msgs.stance_and_heading_error(m)
    assert reason == "" and stance.tolist() == [True, False, False, True, True, False] and error == -0.25
    m.heading_error = math.inf
    value, reason = msgs.stance_and_heading_error(m)
    assert value is None and "cpg_state.heading_error = inf is not finite" in reason


def test_all_finite_takes_arrays_lists_and_floats_and_finds_any_non_finite_value() -> None:
    good = (np.zeros(6), np.ones((2, 3)), [1.0, 2.0], 0.5)
    assert msgs.all_finite(*good) and msgs.all_finite(0.5) and msgs.all_finite()
    for bad in (math.nan, math.inf, -math.inf):
        assert not msgs.all_finite(*good, bad)
        assert not msgs.all_finite(np.array([0.0, bad]), 0.5)
        assert not msgs.all_finite([1.0, bad])
        assert not msgs.all_finite(np.full((2, 2), bad))


def test_a_reused_output_message_carries_only_the_new_step() -> None:
    """The nodes fill one message per publisher each step (a CpgState costs 18 us to
    build): every field and the stamp must come from the new step, none from the one before."""
    from types import SimpleNamespace

    from huhr_msgs.msg import ThrusterCommand

    def result(x: float) -> SimpleNamespace:
        return SimpleNamespace(thrust=np.full(8, x), saturated=np.array([x > 1] * 8), requested=np.arange(6) * x,
                               unallocated=np.arange(6) - x)

    msg = ThrusterCommand()
    msgs.set_stamp(msgs.fill_thruster_command(msg, result(2.0)), 1_500_000_000)
    msgs.set_stamp(msgs.fill_thruster_command(msg, result(0.5)), 3_000_000_001)
    fresh = msgs.fill_thruster_command(ThrusterCommand(), result(0.5))
    fresh.header.stamp = msgs.time_from_ns(3_000_000_001)
    assert msg == fresh and (msg.header.stamp.sec, msg.header.stamp.nanosec) == (3, 1)
    # paper [0, 0.5, 1 | 1.5, 2, 2.5] -> base_link (X, -Z, Y) for force and torque alike
    assert (msg.requested.force.y, msg.requested.force.z, msg.requested.torque.y, msg.requested.torque.z) == (-1.0, 0.5, -2.5, 2.0)

    state = CpgState()
    for cycle in ([5, 0, 7, 1, 2, 3], [-1, 2**33, 4, 4, 4, 4]):
        out = SimpleNamespace(u=np.ones(6), v=np.zeros(6), phase=np.zeros(6), stance=np.array([True, False] * 3),
                              cycle=np.array(cycle, dtype=np.int64), heading_error=0.1, desired_heading=0.2)
        msgs.fill_cpg_state(state, out)
    assert state.cycle.tolist() == [0, 2**32 - 1, 4, 4, 4, 4] and state.stance == [True, False] * 3


def test_the_stamp_read_from_the_cdr_bytes_is_the_deserialised_one() -> None:
    """The watchdog's stamp-only subscriptions read the stamp from the serialised bytes."""
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    joints = JointState(name=["hip_1"], position=[0.5])
    joints.header.stamp = msgs.time_from_ns(12_345_000_000_123)
    assert msgs.cdr_stamp_ns(serialize_message(joints)) == 12_345_000_000_123
    assert msgs.cdr_stamp_ns(serialize_message(Clock(clock=msgs.time_from_ns(7_000_000_001)))) == 7_000_000_001
    big_endian = bytes([0, 0, 0, 0]) + (3).to_bytes(4, "big") + (5).to_bytes(4, "big")
    assert msgs.cdr_stamp_ns(big_endian) == 3_000_000_005 and msgs.cdr_stamp_ns(b"\x00\x01\x00\x00") is None


def test_joint_reading_takes_the_joints_by_name_in_any_order() -> None:
    """The usual message (hip_1..hip_6 in order) and the same joints shuffled, with an extra
    joint, give the same (q, dq); a missing joint or an absurd velocity is named."""
    from sensor_msgs.msg import JointState

    from huhr_ros.msgs import JOINT_NAMES, joint_reading

    q = [0.1 * (i + 1) for i in range(6)]
    dq = [-0.5 * (i + 1) for i in range(6)]
    usual = JointState(name=list(JOINT_NAMES), position=q, velocity=dq)
    order = [3, 0, 5, 1, 4, 2]
    shuffled = JointState(name=[JOINT_NAMES[i] for i in order] + ["tail"], position=[q[i] for i in order] + [9.0],
                          velocity=[dq[i] for i in order] + [9.0])
    for msg in (usual, shuffled):
        (got_q, got_dq), reason = joint_reading(msg)
        assert reason == "" and got_q.tolist() == q and got_dq.tolist() == dq
    (_, no_velocity), _ = joint_reading(JointState(name=list(JOINT_NAMES), position=q))
    assert no_velocity.tolist() == [0.0] * 6
    value, reason = joint_reading(JointState(name=list(JOINT_NAMES[:5]), position=q[:5], velocity=dq[:5]))
    assert value is None and reason == "joint_states: no joint named hip_6"
    value, reason = joint_reading(usual, max_velocity=2.0)
    assert value is None and reason == "joint_states.velocity of hip_5 = -2.5 rad/s is beyond 2"
    value, reason = joint_reading(JointState(name=list(JOINT_NAMES), position=q[:5] + [float("nan")], velocity=dq))
    assert value is None and reason == "joint_states.position[5] = nan is not finite"
