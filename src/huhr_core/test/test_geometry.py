"""C_T (1): the printed matrix, rank 6, a right inverse, and position x direction per column."""

from __future__ import annotations

import numpy as np
import pytest

from huhr_core import frames
from huhr_core.geometry import (
    N_THRUSTERS,
    TRIPOD_A,
    TRIPOD_B,
    hip_positions,
    side_sign,
    thrust_matrix,
    thruster_layout,
    tripod_phase,
)


def printed_ct(l1: float, l2: float, l3: float, l4: float) -> np.ndarray:
    """Equation (1) exactly as printed in the paper."""
    a = np.sqrt(2) / 2
    lv = a * (l3 / 2 + l4 / 2)
    return np.array(
        [
            [0, 0, 0, 0, -a, -a, a, a],
            [-1, -1, -1, -1, 0, 0, 0, 0],
            [0, 0, 0, 0, -a, a, -a, a],
            [-l1 / 2, l1 / 2, -l1 / 2, l1 / 2, 0, 0, 0, 0],
            [0, 0, 0, 0, lv, -lv, -lv, lv],
            [-l2 / 2, -l2 / 2, l2 / 2, l2 / 2, 0, 0, 0, 0],
        ]
    )


def test_matrix_equals_printed_equation_1(params) -> None:
    t = params.thrusters
    np.testing.assert_allclose(thrust_matrix(params), printed_ct(t.l1, t.l2, t.l3, t.l4), atol=1e-12)


def test_rank_6_and_right_inverse(params) -> None:
    c = thrust_matrix(params)
    assert np.linalg.matrix_rank(c) == 6
    np.testing.assert_allclose(c @ np.linalg.pinv(c), np.eye(6), atol=1e-12)


def test_each_column_is_position_cross_direction(params) -> None:
    layout = thruster_layout(params)
    c = thrust_matrix(params)
    for j in range(N_THRUSTERS):
        (x, y, z), (dx, dy, dz) = layout.positions[j], layout.directions[j]
        moment = [y * dz - z * dy, z * dx - x * dz, x * dy - y * dx]
        np.testing.assert_allclose(c[:3, j], [dx, dy, dz], atol=1e-12)
        np.testing.assert_allclose(c[3:, j], moment, atol=1e-12)
        assert np.linalg.norm(layout.directions[j]) == pytest.approx(1.0)


def test_vertical_thrusters_push_toward_the_plane(params) -> None:
    """On the floor, a positive T1..T4 pushes the body down (REP-103 -z)."""
    c = thrust_matrix(params)
    for j in range(4):
        force_ros = frames.vector_to_ros(c[:3, j])
        np.testing.assert_allclose(force_ros, [0, 0, -1], atol=1e-12)


def test_groups_span_their_axes(params) -> None:
    c = thrust_matrix(params)
    vertical, lateral = c[:, :4], c[:, 4:]
    assert np.allclose(vertical[[0, 2, 4]], 0)  # vertical group: Fy, Mx, Mz only
    assert np.allclose(lateral[[1, 3, 5]], 0)  # lateral group: Fx, Fz, My only
    assert np.linalg.matrix_rank(vertical[[1, 3, 5]]) == 3
    assert np.linalg.matrix_rank(lateral[[0, 2, 4]]) == 3


def test_hips_sides_and_tripods(params) -> None:
    hips_ros = frames.vector_to_ros(hip_positions(params))
    assert np.all(hips_ros[[0, 2, 4], 1] > 0)  # legs 1, 3, 5 on the left (+y)
    assert np.all(hips_ros[[1, 3, 5], 1] < 0)
    assert hips_ros[0, 0] > hips_ros[2, 0] > hips_ros[4, 0]  # front, middle, rear
    np.testing.assert_array_equal(side_sign(), [1, -1, 1, -1, 1, -1])  # M(i) of (20)
    phase = tripod_phase()
    assert set(TRIPOD_A) | set(TRIPOD_B) == set(range(6))
    assert np.all(phase[list(TRIPOD_A)] == 0) and np.all(phase[list(TRIPOD_B)] == np.pi)
    # each tripod has a front, a middle and a rear leg and stands on both sides
    for group in (TRIPOD_A, TRIPOD_B):
        assert sorted(i // 2 for i in group) == [0, 1, 2]
        assert set(side_sign()[list(group)]) == {1.0, -1.0}
