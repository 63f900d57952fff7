"""huhr_ros.msgs.depth_pressure: a sensor_msgs/FluidPressure from the depth sensor is its absolute
pressure, or None with one reason. Milliseconds, no ROS graph."""

from __future__ import annotations

import math

import pytest
from sensor_msgs.msg import FluidPressure

from huhr_core.depth import DEPTH_FRAME, DepthModel
from huhr_core.params import load_params
from huhr_ros.msgs import depth_pressure


def _msg(pressure: float = 121_000.0, frame: str = DEPTH_FRAME, variance: float = 400.0) -> FluidPressure:
    m = FluidPressure()
    m.header.frame_id = frame
    m.fluid_pressure = pressure
    m.variance = variance
    return m


def test_a_good_reading_is_its_pressure_and_gives_the_height() -> None:
    model = DepthModel.from_params(load_params())
    z = 0.184
    value, reason = depth_pressure(_msg(model.pressure(z + model.offset[2])))
    assert reason == "" and value == pytest.approx(model.pressure(z + model.offset[2]))
    assert model.base_z(value, (0.0, 0.0, 0.0, 1.0)) == pytest.approx(z, abs=1e-12)
    assert depth_pressure(_msg(variance=0.0)) == (121_000.0, "")  # 0: variance unknown (sensor_msgs)


@pytest.mark.parametrize(("msg", "reason"), [
    (_msg(frame="base_link"), "depth: header.frame_id 'base_link' is not 'depth_sensor' (the frame the sensor offset is for)"),
    (_msg(frame=""), "depth: header.frame_id '' is not 'depth_sensor' (the frame the sensor offset is for)"),
    (_msg(pressure=math.nan), "depth.fluid_pressure = nan is not finite"),
    (_msg(pressure=math.inf), "depth.fluid_pressure = inf is not finite"),
    (_msg(pressure=0.0), "depth.fluid_pressure = 0 Pa is not above zero (an absolute pressure)"),
    (_msg(pressure=-2000.0), "depth.fluid_pressure = -2000 Pa is not above zero (an absolute pressure)"),
    (_msg(variance=-1.0), "depth.variance = -1.0 is not a finite value >= 0"),
    (_msg(variance=math.nan), "depth.variance = nan is not a finite value >= 0"),
])
def test_a_bad_reading_is_rejected_with_one_reason(msg: FluidPressure, reason: str) -> None:
    assert depth_pressure(msg) == (None, reason)
