"""huhr_sim_bridge.convert: readings -> messages, commands -> validated arrays, exact stamps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from rclpy.serialization import deserialize_message, serialize_message
from scipy.spatial.transform import Rotation

from huhr_msgs.msg import HipEfforts, LegContacts, ThrusterCommand
from huhr_sim_bridge import convert
from huhr_sim_bridge.sim import GroundTruth, ImuReading, JointReading, LegContactReading, RangeReading

STAMP = convert.time_from_ns(12_340_000_000)


def imu_reading() -> ImuReading:
    return ImuReading(
        orientation_xyzw=np.array([0.1, -0.2, 0.3, math.sqrt(1 - 0.14)]),
        angular_velocity=np.array([0.01, -0.02, 0.03]),
        linear_acceleration=np.array([0.1, 0.2, 9.7]),
        orientation_covariance=(1e-6, 0, 0, 0, 2e-6, 0, 0, 0, 3e-4),
        angular_velocity_covariance=(4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 4e-6),
        linear_acceleration_covariance=(4e-4, 0, 0, 0, 4e-4, 0, 0, 0, 4e-4),
    )


# --- time ---------------------------------------------------------------------------------

def test_stamps_are_exact_integer_nanoseconds() -> None:
    p = convert.period_ns(0.02)
    assert p == 20_000_000
    for k in (0, 1, 49, 50, 12_345_678):
        t = convert.time_from_ns(k * p)
        assert convert.stamp_to_ns(t) == k * p
        assert t.nanosec < 1_000_000_000
    assert (convert.time_from_ns(50 * p).sec, convert.time_from_ns(50 * p).nanosec) == (1, 0)
    # a float clock that adds 0.02 per step drifts off the exact stamps; k * period_ns does not
    assert sum([0.002] * 30) != 0.06 and convert.stamp_to_ns(convert.time_from_ns(3 * p)) == 60_000_000
    assert convert.clock_msg(STAMP).clock == STAMP


@pytest.mark.parametrize("bad", [0.0, -0.02, math.nan, math.inf, 1e-10 / 3])
def test_period_must_be_a_positive_whole_number_of_ns(bad: float) -> None:
    with pytest.raises(ValueError):
        convert.period_ns(bad)


def test_negative_stamp_is_refused() -> None:
    with pytest.raises(ValueError):
        convert.time_from_ns(-1)


# --- readings -> messages -------------------------------------------------------------------

def test_imu_message_carries_the_reading_in_base_link() -> None:
    r = imu_reading()
    msg = convert.imu_msg(r, STAMP)
    assert msg.header.frame_id == "base_link" and msg.header.stamp == STAMP
    q = msg.orientation
    assert [q.x, q.y, q.z, q.w] == pytest.approx(list(r.orientation_xyzw), abs=0)
    assert [msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z] == list(r.angular_velocity)
    assert [msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z] == list(r.linear_acceleration)
    assert list(msg.orientation_covariance) == list(r.orientation_covariance)
    assert list(msg.angular_velocity_covariance) == list(r.angular_velocity_covariance)
    assert list(msg.linear_acceleration_covariance) == list(r.linear_acceleration_covariance)
    # it serialises (types and sizes are what rosidl expects)
    assert deserialize_message(serialize_message(msg), type(msg)) == msg


def test_imu_refuses_a_malformed_reading() -> None:
    r = imu_reading()
    with pytest.raises(ValueError, match="orientation"):
        convert.imu_msg(ImuReading(np.zeros(3), r.angular_velocity, r.linear_acceleration, *([r.orientation_covariance] * 3)), STAMP)
    short = (0.0,) * 4
    with pytest.raises(ValueError, match="9 entries"):
        convert.imu_msg(ImuReading(r.orientation_xyzw, r.angular_velocity, r.linear_acceleration, short, short, short), STAMP)


def test_joint_state_names_hips_and_keeps_the_paper_angles() -> None:
    names = tuple(f"hip_{i}" for i in range(1, 7))
    pos = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 2 * math.pi - 1e-4])
    vel = np.array([0.1, -0.1, 0.2, -0.2, 0.3, -0.3])
    msg = convert.joint_state_msg(JointReading(names, pos, vel), STAMP, effort=np.arange(6.0))
    assert list(msg.name) == list(convert.JOINT_NAMES) == list(names)
    assert list(msg.position) == list(pos) and list(msg.velocity) == list(vel)
    assert list(msg.effort) == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    assert msg.header.stamp == STAMP and msg.header.frame_id == ""
    assert list(convert.joint_state_msg(JointReading(names, pos, vel), STAMP).effort) == []
    with pytest.raises(ValueError):
        convert.joint_state_msg(JointReading(names, pos[:5], vel), STAMP)
    with pytest.raises(ValueError):
        convert.joint_state_msg(JointReading(names, pos, vel), STAMP, effort=np.zeros(5))


@pytest.mark.parametrize("value", [1.25, math.inf])
def test_range_message_keeps_inf_for_nothing_ahead(value: float) -> None:
    msg = convert.range_msg(RangeReading(range=value, min_range=0.0, max_range=5.0, field_of_view=0.1), STAMP)
    assert msg.header.frame_id == "range_sensor" and msg.header.stamp == STAMP
    assert msg.radiation_type == msg.ULTRASOUND
    assert msg.range == pytest.approx(value) if math.isfinite(value) else math.isinf(msg.range) and msg.range > 0
    assert (msg.min_range, msg.max_range) == (0.0, 5.0) and msg.field_of_view == pytest.approx(0.1)
    assert deserialize_message(serialize_message(msg), type(msg)).range == msg.range


def test_odometry_pose_in_world_twist_in_base_link() -> None:
    rot = Rotation.from_euler("ZYX", [0.7, -0.3, 0.2])
    q = rot.as_quat()  # x, y, z, w
    v_world = np.array([0.4, -0.1, 0.25])
    w_body = np.array([0.01, 0.02, -0.03])
    truth = GroundTruth(position=np.array([1.0, 2.0, 0.3]), orientation_xyzw=q, linear_velocity=v_world, angular_velocity=w_body)
    msg = convert.odometry_msg(truth, STAMP)
    assert (msg.header.frame_id, msg.child_frame_id) == ("world", "base_link")
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    assert [p.x, p.y, p.z] == [1.0, 2.0, 0.3]
    assert [o.x, o.y, o.z, o.w] == list(q)
    lin = msg.twist.twist.linear
    v_body = np.array([lin.x, lin.y, lin.z])
    np.testing.assert_allclose(v_body, rot.inv().apply(v_world), atol=1e-12)
    np.testing.assert_allclose(rot.apply(v_body), v_world, atol=1e-12)
    ang = msg.twist.twist.angular
    assert [ang.x, ang.y, ang.z] == list(w_body)
    assert not any(msg.pose.covariance) and not any(msg.twist.covariance)


def test_rotation_matrix_matches_scipy_and_normalises() -> None:
    rot = Rotation.from_euler("ZYX", [2.5, 1.2, -0.4])
    q = rot.as_quat()
    np.testing.assert_allclose(convert.rotation_matrix_xyzw(q), rot.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(convert.rotation_matrix_xyzw(3.0 * q), rot.as_matrix(), atol=1e-12)
    with pytest.raises(ValueError):
        convert.rotation_matrix_xyzw([0.0, 0.0, 0.0, 0.0])


def test_leg_contacts_message() -> None:
    r = LegContactReading(
        in_contact=np.array([True, False, True, False, False, True]),
        normal_force=np.array([1.0, 0.0, 2.0, 0.0, 0.0, 3.0]),
        tangential_force=np.array([0.1, 0.0, 0.2, 0.0, 0.0, 0.3]),
        slip_speed=np.array([0.001, 0.0, 0.002, 0.0, 0.0, 0.003]),
    )
    msg = convert.leg_contacts_msg(r, STAMP)
    assert isinstance(msg, LegContacts) and msg.header.stamp == STAMP
    assert list(msg.in_contact) == [True, False, True, False, False, True]
    assert list(msg.normal_force) == list(r.normal_force)
    assert list(msg.tangential_force) == list(r.tangential_force)
    assert list(msg.slip_speed) == list(r.slip_speed)
    assert deserialize_message(serialize_message(msg), LegContacts) == msg
    with pytest.raises(ValueError):
        convert.leg_contacts_msg(LegContactReading(r.in_contact[:5], r.normal_force, r.tangential_force, r.slip_speed), STAMP)


def test_diagnostics_message_round_trips_values() -> None:
    msg = convert.diagnostics_msg(STAMP, "/huhr/sim_bridge", 1, "lockstep timeout", {"a": 3, "b": 0.1, "c": True, "d": "x"})
    assert msg.header.stamp == STAMP and len(msg.status) == 1
    st = msg.status[0]
    assert st.level == st.WARN and st.name == "/huhr/sim_bridge" and st.message == "lockstep timeout"
    values = convert.diagnostic_values(st)
    assert values == {"a": "3", "b": "0.1", "c": "true", "d": "x"}
    assert float(values["b"]) == 0.1


# --- commands -> arrays -----------------------------------------------------------------------

def test_valid_commands_pass_unchanged() -> None:
    e = HipEfforts()
    e.effort = [0.5, -1.0, 100.0, 0.0, -0.0, 2.0]  # out of the limit: clamping is the sim's job, not a rejection
    c = convert.efforts_from_msg(e)
    assert c.ok and c.reason == "" and c.value.tolist() == [0.5, -1.0, 100.0, 0.0, -0.0, 2.0]
    t = ThrusterCommand()
    t.thrust = [float(j) for j in range(8)]
    c = convert.thrust_from_msg(t)
    assert c.ok and c.value.tolist() == list(range(8))


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_commands_are_rejected_with_a_reason(bad: float) -> None:
    e = HipEfforts()
    e.effort = [0.0, 0.0, 0.0, bad, 0.0, 0.0]
    c = convert.efforts_from_msg(e)
    assert not c.ok and c.value is None
    assert "hip_efforts.effort[3]" in c.reason and "not finite" in c.reason
    t = ThrusterCommand()
    t.thrust = [0.0] * 7 + [bad]
    c = convert.thrust_from_msg(t)
    assert not c.ok and "thrust.thrust[7]" in c.reason


class _Loose:
    """A message-like object whose array was not sized by rosidl (for the length rule)."""

    def __init__(self, **fields: object) -> None:
        self.__dict__.update(fields)


def test_wrong_lengths_are_rejected() -> None:
    c = convert.efforts_from_msg(_Loose(effort=[0.0] * 5))
    assert not c.ok and c.reason == "hip_efforts.effort: expected 6 values, got 5"
    c = convert.thrust_from_msg(_Loose(thrust=[0.0] * 9))
    assert not c.ok and c.reason == "thrust.thrust: expected 8 values, got 9"
    c = convert.thrust_from_msg(_Loose(thrust=["a"] * 8))
    assert not c.ok and "not an array of numbers" in c.reason


def test_disturbance_must_be_finite_and_in_world() -> None:
    msg = WrenchStamped()
    msg.header.frame_id = "world"
    msg.wrench.force.x, msg.wrench.force.z, msg.wrench.torque.y = 1.0, -50.0, 0.5
    c = convert.disturbance_from_msg(msg)
    assert c.ok and c.value.tolist() == [1.0, 0.0, -50.0, 0.0, 0.5, 0.0]
    msg.header.frame_id = ""
    assert convert.disturbance_from_msg(msg).ok
    msg.header.frame_id = "base_link"
    c = convert.disturbance_from_msg(msg)
    assert not c.ok and "'base_link'" in c.reason and "world" in c.reason
    msg.header.frame_id = "world"
    msg.wrench.torque.z = math.nan
    c = convert.disturbance_from_msg(msg)
    assert not c.ok and "disturbance.wrench[5]" in c.reason


# --- driver mapping (huhr_ros.mapping) -----------------------------------------------------

def _mapping():
    from huhr_ros.mapping import DriverMapping

    half = math.sqrt(0.5)  # 90 deg about x: the IMU's y axis along base_link's z, its z along base_link's -y
    return DriverMapping(joint_names=("lf", "lm", "lr", "rf", "rm", "rr"), joint_offsets=(math.pi, 0.0, 0.5, -0.5, 1.0, 0.0),
                         joint_signs=(-1.0, 1.0, -1.0, 1.0, -1.0, 1.0), imu_rotation=(half, 0.0, 0.0, half), imu_frame_id="imu_link")


def _joint_reading() -> JointReading:
    return JointReading(tuple(f"hip_{i}" for i in range(1, 7)), np.array([math.pi, 0.0, 0.1, 3.0, 6.2, 1.5]),
                        np.array([1.0, -2.0, 0.5, 0.0, 3.0, -0.25]))


def test_with_the_default_mapping_the_driver_messages_are_the_sims_to_the_bit() -> None:
    from huhr_ros.mapping import DEFAULT_MAPPING

    r, effort = _joint_reading(), np.array([0.1, -0.2, 0.3, 0.0, -0.5, 1e-9])
    assert serialize_message(convert.driver_joint_state_msg(DEFAULT_MAPPING, r, STAMP, effort=effort)) == serialize_message(
        convert.joint_state_msg(r, STAMP, effort=effort))
    assert serialize_message(convert.driver_imu_msg(DEFAULT_MAPPING, imu_reading(), STAMP)) == serialize_message(
        convert.imu_msg(imu_reading(), STAMP))


def test_a_mapped_joint_state_carries_the_drivers_names_zeros_and_directions() -> None:
    from huhr_ros.mapping import paper_joints

    m, r = _mapping(), _joint_reading()
    effort = np.array([0.1, -0.2, 0.3, 0.0, -0.5, 2.0])
    msg = convert.driver_joint_state_msg(m, r, STAMP, effort=effort)
    assert list(msg.name) == list(m.joint_names) and msg.header.stamp == STAMP
    # hip 1: sign -1, zero at pi: the paper's q = pi reads 0; hip 5: q = 6.2, sign -1, zero at 1 rad: -5.2
    assert msg.position[0] == 0.0 and msg.position[4] == pytest.approx(-5.2, abs=1e-12)
    assert msg.velocity[0] == -1.0 and msg.effort[0] == pytest.approx(-0.1) and msg.effort[5] == 2.0
    # the same power in both conventions, and the controllers' mapping turns it back into the paper's
    np.testing.assert_allclose(np.multiply(msg.velocity, msg.effort), r.velocity * effort, rtol=0, atol=1e-15)
    q, dq, tau = paper_joints(m, msg.position, msg.velocity, msg.effort)
    np.testing.assert_allclose(q, r.position, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(dq, r.velocity)
    np.testing.assert_allclose(tau, effort, rtol=0, atol=1e-15)


def test_a_mounted_imu_reports_in_its_frame_and_maps_back_to_base_link() -> None:
    from huhr_ros.mapping import base_imu

    m = _mapping()
    level = ImuReading(orientation_xyzw=np.array([0.0, 0.0, 0.0, 1.0]), angular_velocity=np.array([0.0, 0.0, 0.3]),
                       linear_acceleration=np.array([0.0, 0.0, 9.81]), orientation_covariance=imu_reading().orientation_covariance,
                       angular_velocity_covariance=imu_reading().angular_velocity_covariance,
                       linear_acceleration_covariance=imu_reading().linear_acceleration_covariance)
    msg = convert.driver_imu_msg(m, level, STAMP)
    assert msg.header.frame_id == "imu_link"
    # base_link level, yawing at 0.3 rad/s, gravity's reaction up its z: the IMU, turned 90 deg about
    # x, has its y axis along base_link's z: both show on its y axis
    a = np.array([msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z])
    w = np.array([msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z])
    np.testing.assert_allclose(a, [0.0, 9.81, 0.0], atol=1e-12)
    np.testing.assert_allclose(w, [0.0, 0.3, 0.0], atol=1e-12)
    q = [msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w]
    np.testing.assert_allclose(np.abs(q), [math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)], atol=1e-12)  # the mounting itself
    # the covariances are the reading's (isotropic noise; the orientation noise is about the world axes)
    assert list(msg.angular_velocity_covariance) == list(level.angular_velocity_covariance)
    assert list(msg.orientation_covariance) == list(level.orientation_covariance)
    r = imu_reading()
    mounted = convert.driver_imu_msg(m, r, STAMP)
    o, wb, ab = base_imu(m, [mounted.orientation.x, mounted.orientation.y, mounted.orientation.z, mounted.orientation.w],
                         [mounted.angular_velocity.x, mounted.angular_velocity.y, mounted.angular_velocity.z],
                         [mounted.linear_acceleration.x, mounted.linear_acceleration.y, mounted.linear_acceleration.z])
    np.testing.assert_allclose(o, r.orientation_xyzw, atol=1e-12)
    np.testing.assert_allclose(wb, r.angular_velocity, atol=1e-12)
    np.testing.assert_allclose(ab, r.linear_acceleration, atol=1e-12)
