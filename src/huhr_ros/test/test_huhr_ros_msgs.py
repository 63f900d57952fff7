"""Input checks of huhr_ros.msgs for the gyro and the heading error (the filter and yaw moment of (19))."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rclpy")

from huhr_msgs.msg import CpgState  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from huhr_ros import msgs  # noqa: E402


def _imu(omega=(0.1, -0.2, 0.3), covariance0: float = 0.0) -> Imu:
    m = Imu()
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
