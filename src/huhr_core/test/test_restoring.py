"""Restoring wrench (8): paper force rows, physical moment rows, checked in the world frame."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from huhr_core import frames
from huhr_core.attitude import Attitude, quaternion_from_attitude
from huhr_core.restoring import restoring_wrench, up_in_body

B, G = 120.0, 115.0
R_B = np.array([0.01, 0.03, -0.02])  # paper body frame


def printed_eq8(theta: float, phi: float, x: float, y: float, z: float) -> np.ndarray:
    """Equation (8) exactly as printed."""
    return np.array(
        [
            (B - G) * math.sin(theta),
            (B - G) * math.cos(theta) * math.cos(phi),
            -(B - G) * math.cos(theta) * math.sin(phi),
            B * math.cos(theta) * (y * math.sin(phi) + z * math.cos(phi)),
            -B * (x * math.cos(theta) * math.sin(phi) + z * math.sin(theta)),
            B * (y * math.sin(theta) - x * math.cos(theta) * math.cos(phi)),
        ]
    )


@pytest.mark.parametrize(("theta", "phi"), [(0.0, 0.0), (0.4, 0.0), (0.0, 0.3), (1.2, -0.2), (math.pi / 2, 0.1)])
def test_force_rows_match_eq8_and_moment_rows_are_its_negative(theta: float, phi: float) -> None:
    ours = restoring_wrench(theta, phi, B, G, R_B)
    paper = printed_eq8(theta, phi, *R_B)
    np.testing.assert_allclose(ours[:3], paper[:3], atol=1e-12)
    np.testing.assert_allclose(ours[3:], -paper[3:], atol=1e-12)  # documented sign fix


@pytest.mark.parametrize(("theta", "phi", "psi"), [(0.3, 0.2, 1.0), (1.1, -0.3, -2.0), (0.0, 0.0, 0.5)])
def test_matches_forces_applied_in_the_world(theta: float, phi: float, psi: float) -> None:
    """Gravity at the centre of mass and buoyancy at r_B, computed in ENU, then brought to the body."""
    q = quaternion_from_attitude(Attitude(roll=phi, pitch=theta, yaw=psi))
    world_from_body = Rotation.from_quat(q)
    f_world = np.array([0.0, 0.0, B - G])
    r_b_world = world_from_body.apply(frames.vector_to_ros(R_B))
    m_world = np.cross(r_b_world, [0.0, 0.0, B])
    f_body = frames.vector_to_paper(world_from_body.inv().apply(f_world))
    m_body = frames.vector_to_paper(world_from_body.inv().apply(m_world))
    np.testing.assert_allclose(restoring_wrench(theta, phi, B, G, R_B), np.concatenate([f_body, m_body]), atol=1e-9)


def test_buoyancy_above_the_centre_of_mass_rights_the_robot() -> None:
    r_b = np.array([0.0, 0.03, 0.0])  # above the centre of mass on the floor
    for phi in (0.2, -0.2):
        assert np.sign(restoring_wrench(0.0, phi, B, G, r_b)[3]) == -np.sign(phi)
    for theta in (0.2, -0.2):
        assert np.sign(restoring_wrench(theta, 0.0, B, G, r_b)[5]) == -np.sign(theta)


def test_up_is_a_unit_vector() -> None:
    assert np.linalg.norm(up_in_body(0.7, -0.4)) == pytest.approx(1.0)
