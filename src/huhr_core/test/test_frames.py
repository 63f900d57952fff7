"""Frames: the paper/REP-103 map, attitude from quaternions, and the heading in a plane."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from huhr_core import frames
from huhr_core.angles import wrap_to_pi
from huhr_core.attitude import (
    Attitude,
    attitude_from_matrix,
    attitude_from_quaternion,
    body_attitude,
    heading_rate,
    plane_heading,
    plane_normal,
    quaternion_from_attitude,
    rotation_matrix,
)
from huhr_core.frames import vector_to_paper


def test_map_is_a_proper_rotation() -> None:
    np.testing.assert_allclose(frames.PAPER_TO_ROS @ frames.ROS_TO_PAPER, np.eye(3))
    assert np.linalg.det(frames.PAPER_TO_ROS) == pytest.approx(1.0)
    np.testing.assert_allclose(frames.vector_to_ros([1, 0, 0]), [1, 0, 0])  # forward
    np.testing.assert_allclose(frames.vector_to_ros([0, 1, 0]), [0, 0, 1])  # Y_p up
    np.testing.assert_allclose(frames.vector_to_ros([0, 0, 1]), [0, -1, 0])  # Z_p right
    w = np.arange(6.0)
    np.testing.assert_allclose(frames.wrench_to_paper(frames.wrench_to_ros(w)), w)


def test_attitude_round_trip_and_nose_up_is_positive_pitch() -> None:
    att = Attitude(roll=0.1, pitch=0.4, yaw=-1.08)
    back = attitude_from_quaternion(quaternion_from_attitude(att))
    assert (back.roll, back.pitch, back.yaw) == pytest.approx((0.1, 0.4, -1.08))
    forward = Rotation.from_quat(quaternion_from_attitude(Attitude(0.0, 0.4, 0.0))).apply([1, 0, 0])
    assert forward[2] == pytest.approx(math.sin(0.4))  # nose up


def test_heading_on_the_floor_is_yaw() -> None:
    for yaw in (-1.08, 0.0, 2.5):
        q = quaternion_from_attitude(Attitude(0.05, 0.02, yaw))
        assert plane_heading(q, 0.0) == pytest.approx(yaw, abs=1e-3)


@pytest.mark.parametrize("wall", [math.pi / 4, math.pi / 2])
def test_heading_on_a_wall(wall: float) -> None:
    # standing on the wall facing straight up the slope: body pitched by the wall's pitch
    up = quaternion_from_attitude(Attitude(0.0, wall, 0.0))
    assert plane_heading(up, wall) == pytest.approx(0.0, abs=1e-12)
    # turn by 0.3 rad counter-clockwise about the wall's outward normal
    normal = np.array([-math.sin(wall), 0.0, math.cos(wall)])
    turned = (Rotation.from_rotvec(0.3 * normal) * Rotation.from_quat(up)).as_quat()
    assert plane_heading(turned, wall) == pytest.approx(0.3, abs=1e-12)


def test_wrap_to_pi() -> None:
    assert wrap_to_pi(math.pi) == pytest.approx(math.pi)
    assert wrap_to_pi(-math.pi) == pytest.approx(math.pi)
    assert wrap_to_pi(1e9) == pytest.approx(math.remainder(1e9, 2 * math.pi), abs=1e-6)
    np.testing.assert_allclose(wrap_to_pi([3 * math.pi / 2, -3 * math.pi / 2]), [-math.pi / 2, math.pi / 2])


def test_rotation_matrix_equals_scipy_and_body_attitude_matches_its_definitions() -> None:
    """The written-out quaternion matrix (spared scipy's per-call cost) is scipy's, to 1e-15,
    and body_attitude's pitch, roll, heading and normals follow the definitions in attitude.py."""
    rng = np.random.default_rng(7)
    for q in rng.normal(size=(500, 4)) * rng.uniform(0.1, 10.0, size=(500, 1)):
        m = rotation_matrix(q)
        np.testing.assert_allclose(m, Rotation.from_quat(q).as_matrix(), rtol=0, atol=1e-15)
        for wall in (0.0, np.pi / 4, np.pi / 2):
            att = body_attitude(q, wall)
            rot = Rotation.from_quat(q)
            elevation = np.arcsin(rot.apply([1.0, 0.0, 0.0])[2])  # x_b . up
            assert att.pitch == pytest.approx(elevation, abs=1e-12)
            if rot.apply([0.0, 0.0, 1.0])[2] < 0.0:  # z_b points down: with a plane past 90 deg in play, on to 180
                elevation = np.copysign(np.pi, elevation) - elevation
            assert body_attitude(q, wall, past_vertical=True).pitch == pytest.approx(elevation, abs=1e-12)
            assert att.roll == pytest.approx(np.arcsin(np.clip(rot.apply([0.0, 1.0, 0.0]) @ plane_normal(wall), -1, 1)), abs=1e-12)
            assert att.heading == pytest.approx(plane_heading(q, wall), abs=1e-12)
            np.testing.assert_allclose(att.normal_in_body(wall), vector_to_paper(rot.inv().apply(plane_normal(wall))), atol=1e-15)
    with pytest.raises(ValueError, match="quaternion"):
        rotation_matrix([0.0, 0.0, 0.0, 0.0])


def test_attitude_from_the_matrix_and_the_written_out_heading_rate_are_the_numpy_forms_bit_for_bit() -> None:
    """The nodes build the matrix once and take the attitude in a second plane from it, and
    heading_rate writes its cross product out over floats: both give the very numbers of
    the forms they replace, so the golden bags replay unchanged."""
    rng = np.random.default_rng(11)
    for q in rng.normal(size=(300, 4)) * rng.uniform(0.6, 1.4, size=(300, 1)):
        level = body_attitude(q, 0.0)
        omega = rng.normal(size=3)
        for wall in (0.0, np.pi / 4, np.pi / 2, float(rng.uniform(-1.6, 1.6))):
            a, b = body_attitude(q, wall), attitude_from_matrix(level.matrix, wall)
            assert (a.pitch, a.roll, a.heading) == (b.pitch, b.roll, b.heading)
            assert np.array_equal(a.up_body, b.up_body) and np.array_equal(a.matrix, b.matrix)
            f = a.matrix[:, 0]
            df = np.cross(a.matrix @ omega, f)
            c, s = math.cos(wall), math.sin(wall)
            fu, fl, dfu, dfl = f[0] * c + f[2] * s, f[1], df[0] * c + df[2] * s, df[1]
            assert heading_rate(a.matrix, omega, wall) == (dfl * fu - dfu * fl) / (fu * fu + fl * fl)
