"""huhr_ros.params: every key of the parameter file is a ROS parameter with unit and range in
its descriptor, overrides are validated at start-up, and a set is validated by load_params."""

from __future__ import annotations

import math

import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter

from huhr_core.errors import ParameterError
from huhr_core.params import load_params, parameter_specs
from huhr_ros.params import RobotParameters, rule_text


def make_node(context, overrides=()):
    import rclpy

    return rclpy.create_node("params_test", context=context, parameter_overrides=list(overrides))


def test_rule_text() -> None:
    specs = parameter_specs()
    assert rule_text(specs["cpg.omega"]) == "> 0 Hz"
    assert rule_text(specs["gait.theta_s0"]) == f"> 0 and < {math.pi:g} rad"
    assert rule_text(specs["hull.size"]) == "3 values, each > 0 m"
    assert rule_text(specs["legs.hip_z"]) == ""


def test_every_key_is_declared_with_its_descriptor(context) -> None:
    node = make_node(context)
    robot = RobotParameters(node)
    reference = load_params()
    assert robot.params == load_params(robot.file)
    assert robot.params.cpg == reference.cpg
    for key, spec in parameter_specs().items():
        assert node.has_parameter(key), key
        d = node.describe_parameter(key)
        assert spec["unit"] in d.description and spec["doc"] in d.description
        assert d.additional_constraints == rule_text(spec)
    omega = node.describe_parameter("cpg.omega")
    assert omega.type == ParameterType.PARAMETER_DOUBLE
    assert omega.floating_point_range[0].from_value == 0.0
    assert node.describe_parameter("legs.segments").integer_range[0].from_value == 8
    assert node.describe_parameter("hull.size").type == ParameterType.PARAMETER_DOUBLE_ARRAY
    assert list(node.get_parameter("hull.size").value) == list(reference.hull.size)
    node.destroy_node()


def test_overrides_are_validated_at_start(context) -> None:
    node = make_node(context, [Parameter("switching.rear_legs_at", value=0.1)])  # < middle_legs_at: a cross rule
    with pytest.raises(ParameterError) as err:
        RobotParameters(node)
    assert err.value.key == "switching.middle_legs_at" and "overrides (switching.rear_legs_at)" in str(err.value)
    node.destroy_node()
    node = make_node(context, [Parameter("cpg.omega", value=2)])  # an int for a double
    with pytest.raises(ParameterError) as err:
        RobotParameters(node)
    assert err.value.key == "cpg.omega" and "float" in err.value.rule
    node.destroy_node()
    node = make_node(context, [Parameter("cpg.omegaa", value=0.5)])  # a typo in a robot section
    with pytest.raises(ParameterError) as err:
        RobotParameters(node)
    assert err.value.key == "cpg.omegaa" and "not a known parameter" in err.value.rule
    node.destroy_node()
    node = make_node(context, [Parameter("hip_motor.kp", value=12.5)])
    assert RobotParameters(node).params.hip_motor.kp == 12.5
    node.destroy_node()


def test_set_is_validated_and_applied(context) -> None:
    node = make_node(context)
    seen = []
    robot = RobotParameters(node, on_change=seen.append)
    [result] = node.set_parameters([Parameter("gait.theta_s0", value=2.0)])  # outside [theta_s_min, theta_s_max]
    assert not result.successful
    assert "gait.theta_s0" in result.reason and "theta_s_max" in result.reason
    [result] = node.set_parameters([Parameter("cpg.omega", value=-1.0)])  # refused by the descriptor's range
    assert not result.successful
    assert robot.params.cpg.omega == load_params().cpg.omega and not seen
    [result] = node.set_parameters([Parameter("cpg.omega", value=0.7)])
    assert result.successful
    assert robot.params.cpg.omega == 0.7 and seen[-1].cpg.omega == 0.7
    [result] = node.set_parameters([Parameter("params_file", value="/elsewhere.yaml")])
    assert not result.successful
    node.destroy_node()


def test_bad_file_names_file_key_and_rule(context, tmp_path) -> None:
    bad = tmp_path / "bad.params.yaml"
    bad.write_text(load_params().source and open(load_params().source).read().replace("omega: 0.5", "omega: -0.5"))
    node = make_node(context, [Parameter("params_file", value=str(bad))])
    with pytest.raises(ParameterError) as err:
        RobotParameters(node)
    assert str(bad) in str(err.value) and err.value.key == "cpg.omega" and "> 0" in err.value.rule
    node.destroy_node()
