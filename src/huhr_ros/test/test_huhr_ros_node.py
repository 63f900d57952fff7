"""huhr_ros.node.ControllerNode, in this process: use_sim_time is an ordinary parameter (false by
default, read at start) that picks the watchdog's ticks, and each sensor input's QoS reliability
is set by its parameter or by rclpy's QoS overrides (which win); a bad value is a ParameterError
naming it."""

from __future__ import annotations

from typing import Any

import pytest
from rclpy.parameter import Parameter
from rclpy.qos import ReliabilityPolicy

from huhr_core.errors import ParameterError
from huhr_ros import qos
from huhr_ros.node import ControllerNode


class _Probe(ControllerNode):
    """The smallest controller: imu (the primary) joined with joint_states, both watched."""

    node_name = "probe"

    def start(self) -> None:
        from sensor_msgs.msg import Imu, JointState

        self.setup_common(["imu", "joint_states"])
        self.sub_imu = self.subscribe(Imu, "imu", self.input("imu", lambda m: (m, "")), qos.CONTROL)
        self.sub_joints = self.subscribe(JointState, "joint_states", self.input("joint_states", lambda m: (m, "")), qos.CONTROL)
        self.join = self.make_join("imu", ["joint_states"])
        self.setup_watchdog(["imu", "joint_states"])

    def _step(self, joined: Any) -> bool:
        return False


def _probe(context, **overrides: Any) -> _Probe:
    node = _Probe(namespace="/huhr_probe", context=context, parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
    node.start()
    return node


def _clock_subscribed(node: _Probe) -> bool:
    return any(s.topic_name == "/clock" for s in node.subscriptions)


def test_default_is_wall_time_with_steady_ticks(context) -> None:
    node = _probe(context)
    try:
        assert node.get_parameter("use_sim_time").value is False
        assert node.use_sim_time is False and node.robot_clock is not None
        assert not _clock_subscribed(node)
        refused = node.set_parameters([Parameter("use_sim_time", value=True)])[0]
        assert not refused.successful and "use_sim_time is read at start" in refused.reason
        assert node.get_parameter("use_sim_time").value is False
        # the sensor inputs: reliable by default, with the QoS override parameters declared
        assert node.sub_imu.qos_profile.reliability == ReliabilityPolicy.RELIABLE
        assert node.get_parameter("imu_reliability").value == "reliable"
        assert node.get_parameter("qos_overrides./huhr_probe/imu.subscription.reliability").value == "reliable"
    finally:
        node.destroy_node()


def test_sim_time_subscribes_to_clock(context) -> None:
    node = _probe(context, use_sim_time=True)
    try:
        assert node.use_sim_time is True and node.robot_clock is None
        assert _clock_subscribed(node)
        assert node.set_parameters([Parameter("use_sim_time", value=True)])[0].successful  # no change: accepted
    finally:
        node.destroy_node()


def test_reliability_per_input_and_overrides_win(context) -> None:
    node = _probe(context, imu_reliability="best_effort",
                  **{"qos_overrides./huhr_probe/joint_states.subscription.reliability": "best_effort"})
    try:
        assert node.sub_imu.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
        assert node.sub_joints.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
        assert node.get_parameter("joint_states_reliability").value == "reliable"  # the override won
    finally:
        node.destroy_node()
    node = _probe(context, imu_reliability="best_effort", **{"qos_overrides./huhr_probe/imu.subscription.reliability": "reliable"})
    try:
        assert node.sub_imu.qos_profile.reliability == ReliabilityPolicy.RELIABLE
    finally:
        node.destroy_node()


@pytest.mark.parametrize(("key", "value", "words"), [
    ("imu_reliability", "sometimes", "parameter 'imu_reliability' must be reliable or best_effort, got 'sometimes'"),
    ("joint_states_reliability", 3, "parameter 'joint_states_reliability' must be a string (reliable or best_effort), got 3"),
    ("qos_overrides./huhr_probe/imu.subscription.reliability", "sometimes",
     "parameter 'qos_overrides./huhr_probe/imu.subscription' must be valid QoS"),
])
def test_a_bad_reliability_names_the_parameter(context, key: str, value: Any, words: str) -> None:
    with pytest.raises(ParameterError) as err:
        _probe(context, **{key: value})
    assert words in str(err.value) and "\n" not in str(err.value)
