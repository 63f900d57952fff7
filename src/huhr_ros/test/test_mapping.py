"""huhr_ros.mapping: the driver's joints and IMU mounting in the paper's convention and base_link.

The conversions invert one another to 1e-12, leave the default configuration's values untouched
(no arithmetic), and mean what the driver contract says: an upside-down IMU at rest reads the
specific force down its own z axis, a reversed joint turns the other way with the same power. A
bad parameter is one line naming it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rclpy")

from rclpy.parameter import Parameter  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402

from huhr_core.attitude import rotation_matrix  # noqa: E402
from huhr_core.errors import ParameterError  # noqa: E402
from huhr_ros import msgs  # noqa: E402
from huhr_ros.mapping import (  # noqa: E402
    DEFAULT_MAPPING,
    DriverMapping,
    base_imu,
    declare_driver_mapping,
    driver_joints,
    mapping_parameters,
    mounted_imu,
    paper_joints,
)

H = math.sqrt(0.5)
UPSIDE_DOWN = (H, H, 0.0, 0.0)
"""90 degrees of yaw, then 180 of roll: IMU x along base_link +y, IMU z down."""
DRIVER = DriverMapping(joint_names=("lf", "rf", "lm", "rm", "lr", "rr"), joint_offsets=(math.pi, 0.5, -1.0, 2.0, 0.0, -3.0),
                       joint_signs=(-1.0, 1.0, -1.0, 1.0, 1.0, -1.0), imu_rotation=UPSIDE_DOWN, imu_frame_id="imu_link")
G = 9.80665


def _unit(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def test_the_joint_and_imu_conversions_invert_one_another() -> None:
    rng = np.random.default_rng(7)
    for _ in range(200):
        p, v, e = rng.uniform(0, 2 * math.pi, 6), rng.normal(size=6), rng.normal(size=6)
        back = driver_joints(DRIVER, *paper_joints(DRIVER, p, v, e))
        again = paper_joints(DRIVER, *driver_joints(DRIVER, p, v, e))
        for got in (back, again):
            assert all(np.max(np.abs(a - b)) < 1e-12 for a, b in zip(got, (p, v, e)))
        rotation = DriverMapping(imu_rotation=tuple(_unit(rng)))
        q, w, a = _unit(rng), rng.normal(size=3), rng.normal(size=3) * G
        for m in (DRIVER, rotation):
            for got in (mounted_imu(m, *base_imu(m, q, w, a)), base_imu(m, *mounted_imu(m, q, w, a))):
                assert np.max(np.abs(got[0] - q)) < 1e-12 and np.max(np.abs(got[1] - w)) < 1e-12 and np.max(np.abs(got[2] - a)) < 1e-12


def test_the_default_mapping_changes_no_value() -> None:
    rng = np.random.default_rng(3)
    p, v, e, q, w, a = rng.normal(size=6), rng.normal(size=6), rng.normal(size=6), _unit(rng), rng.normal(size=3), rng.normal(size=3)
    for f, args in ((paper_joints, (p, v, e)), (driver_joints, (p, v, e)), (base_imu, (q, w, a)), (mounted_imu, (q, w, a))):
        got = f(DEFAULT_MAPPING, *args)
        assert all(np.array_equal(x, y) for x, y in zip(got, args)), f.__name__
    assert DEFAULT_MAPPING.joint_names == msgs.JOINT_NAMES == tuple(f"hip_{i}" for i in range(1, 7))
    assert DEFAULT_MAPPING.joints_identity and DEFAULT_MAPPING.imu_identity and DEFAULT_MAPPING.imu_frame_id == "base_link"
    assert base_imu(DEFAULT_MAPPING, q, None, None)[1:] == (None, None)  # a vector not provided stays so


def test_an_upside_down_imu_at_rest_reads_gravity_down_its_own_z_and_turns_back_into_base_link() -> None:
    level = np.array([0.0, 0.0, 0.0, 1.0])
    yaw_rate = np.array([0.0, 0.0, 0.3])  # turning left, about base_link +z
    q_imu, w_imu, a_imu = mounted_imu(DRIVER, level, yaw_rate, [0.0, 0.0, G])  # specific force at rest: +g up
    assert np.allclose(a_imu, [0.0, 0.0, -G], atol=1e-12)  # up is the IMU's -z
    assert np.allclose(w_imu, [0.0, 0.0, -0.3], atol=1e-12)  # and so is the yaw axis
    # the IMU frame in the world: its x axis points along world +y (base_link's y), its z down
    r = rotation_matrix(q_imu)
    assert np.allclose(r[:, 0], [0, 1, 0], atol=1e-12) and np.allclose(r[:, 2], [0, 0, -1], atol=1e-12)
    q, w, a = base_imu(DRIVER, q_imu, w_imu, a_imu)
    assert np.allclose(rotation_matrix(q), np.eye(3), atol=1e-12) and np.allclose(w, yaw_rate) and np.allclose(a, [0, 0, G])


def test_a_reversed_joint_counts_from_its_offset_the_other_way_with_the_same_power() -> None:
    m = DriverMapping(joint_offsets=(math.pi,) * 6, joint_signs=(-1.0, 1.0, 1.0, 1.0, 1.0, 1.0))
    q, dq, tau = paper_joints(m, [0.25] * 6, [2.0] * 6, [3.0] * 6)
    assert q[0] == pytest.approx(math.pi - 0.25) and q[1] == pytest.approx(math.pi + 0.25)
    assert dq.tolist() == [-2.0] + [2.0] * 5 and tau.tolist() == [-3.0] + [3.0] * 5
    assert np.allclose(tau * dq, 6.0)  # tau_i dq_i = effort_i velocity_i
    assert [a.size for a in paper_joints(m, [0.0] * 6, [], [])] == [6, 0, 0]  # JointState may leave velocity and effort empty
    assert driver_joints(m, [], [], [1.5] * 6)[2].tolist() == [-1.5] + [1.5] * 5  # a hip_efforts command, as the driver applies it


def _imu(frame: str, q=(0.0, 0.0, 0.0, 1.0), w=(0.0, 0.0, 0.0)) -> Imu:
    m = Imu()
    m.header.frame_id = frame
    m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = (float(c) for c in q)
    m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = (float(c) for c in w)
    return m


def test_the_imu_readers_check_the_frame_id_and_turn_the_reading_into_base_link() -> None:
    q_imu, w_imu, _ = mounted_imu(DRIVER, [0.0, 0.0, 0.0, 1.0], [0.1, 0.2, 0.3], None)
    (q, w), reason = msgs.imu_motion(_imu("imu_link", q_imu, w_imu), DRIVER)
    assert reason == "" and np.allclose(rotation_matrix(q), np.eye(3), atol=1e-12) and np.allclose(w, [0.1, 0.2, 0.3])
    q, reason = msgs.imu_orientation(_imu("imu_link", q_imu), DRIVER)
    assert reason == "" and np.allclose(rotation_matrix(q), np.eye(3), atol=1e-12)
    for reader in (msgs.imu_orientation, msgs.imu_motion):
        value, reason = reader(_imu("base_link", q_imu), DRIVER)
        assert value is None and reason == ("imu: header.frame_id 'base_link' is not imu_frame_id 'imu_link' "
                                            "(the frame the mounting rotation is for)")
        value, reason = reader(_imu(""))  # the default wants base_link
        assert value is None and "header.frame_id '' is not imu_frame_id 'base_link'" in reason


def test_the_joints_are_matched_by_the_drivers_names_in_any_order_and_converted() -> None:
    p = [0.1 * (i + 1) for i in range(6)]
    v = [-0.5 * (i + 1) for i in range(6)]
    order = [4, 1, 5, 0, 3, 2]
    msg = JointState(name=["tail"] + [DRIVER.joint_names[i] for i in order], position=[9.0] + [p[i] for i in order],
                     velocity=[9.0] + [v[i] for i in order])
    (q, dq), reason = msgs.joint_reading(msg, DRIVER)
    want_q, want_dq, _ = paper_joints(DRIVER, p, v, [])
    assert reason == "" and q.tolist() == want_q.tolist() and dq.tolist() == want_dq.tolist()
    assert q[0] == pytest.approx(math.pi - 0.1) and dq[0] == 0.5
    value, reason = msgs.joint_reading(JointState(name=list(msgs.JOINT_NAMES), position=p, velocity=v), DRIVER)
    assert value is None and reason == "joint_states: no joint named lf"


def _declared(context, **overrides) -> DriverMapping:
    import rclpy

    node = rclpy.create_node("mapping_test", namespace="/huhr", context=context,
                             parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
    try:
        return declare_driver_mapping(node)
    finally:
        node.destroy_node()


def test_the_parameters_give_the_mapping_and_default_to_the_bridges(context) -> None:
    assert _declared(context) == DEFAULT_MAPPING
    assert _declared(context, **mapping_parameters(DRIVER)) == DRIVER
    assert _declared(context, joint_signs=[1.0, -1.0, 1.0, 1.0, 1.0, 1.0], joint_offsets=[0, 0, 0, 0, 0, 1]).joint_signs[1] == -1.0
    slightly_off = _declared(context, imu_rotation=[0.7071068, 0.7071068, 0.0, 0.0]).imu_rotation  # 7 digits: norm 1 + 2.6e-8
    assert math.isclose(math.fsum(c * c for c in slightly_off), 1.0, abs_tol=1e-15) and slightly_off[2:] == (0.0, 0.0)


SOURCE = "/huhr/mapping_test (ROS parameters): parameter"
BAD = [
    ({"joint_names": ["a", "b", "c", "d", "e"]}, "'joint_names' must be 6 distinct, non-empty joint names (hip 1..6 in the paper's "
                                                  "order), got ['a', 'b', 'c', 'd', 'e']"),
    ({"joint_names": ["a", "b", "c", "d", "e", "a"]}, "'joint_names' must be 6 distinct, non-empty joint names (hip 1..6 in the "
                                                       "paper's order), got 'a' more than once in ['a', 'b', 'c', 'd', 'e', 'a']"),
    ({"joint_names": "hip_1"}, "'joint_names' must be 6 distinct, non-empty joint names (hip 1..6 in the paper's order), got 'hip_1'"),
    ({"joint_offsets": [0.0, 0.0, 0.0, 0.0, 0.0, math.nan]}, "'joint_offsets' must be 6 finite numbers (rad), got "
                                                             "[0.0, 0.0, 0.0, 0.0, 0.0, nan]"),
    ({"joint_offsets": ["0"] * 6}, "'joint_offsets' must be 6 finite numbers (rad), got ['0', '0', '0', '0', '0', '0']"),
    ({"joint_signs": [1, 1, 2, 1, 1, 1]}, "'joint_signs' must be 6 values, each 1 or -1, got [1, 1, 2, 1, 1, 1]"),
    ({"joint_signs": [True] * 6}, "'joint_signs' must be 6 values, each 1 or -1, got [True, True, True, True, True, True]"),
    ({"joint_signs": [1, -1]}, "'joint_signs' must be 6 values, each 1 or -1, got [1, -1]"),
    ({"imu_rotation": [0.0, 0.0, 0.0, 2.0]}, "'imu_rotation' must be a unit quaternion [x, y, z, w] (norm within 1e-06 of 1), got "
                                             "[0.0, 0.0, 0.0, 2.0] of norm 2"),
    ({"imu_rotation": [0.0, 0.0, 1.0]}, "'imu_rotation' must be a unit quaternion [x, y, z, w] (norm within 1e-06 of 1), got "
                                        "[0.0, 0.0, 1.0]"),
    ({"imu_frame_id": ""}, "'imu_frame_id' must be a non-empty frame name, got ''"),
    ({"imu_frame_id": 3}, "'imu_frame_id' must be a non-empty frame name, got 3"),
]


@pytest.mark.parametrize(("overrides", "text"), BAD, ids=[f"{next(iter(o))}-{i}" for i, (o, _) in enumerate(BAD)])
def test_a_bad_parameter_is_one_line_naming_it(context, overrides, text) -> None:
    with pytest.raises(ParameterError) as caught:
        _declared(context, **overrides)
    assert str(caught.value) == f"{SOURCE} {text}" and "\n" not in str(caught.value)
    assert caught.value.key == next(iter(overrides))
