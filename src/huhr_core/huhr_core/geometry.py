"""Robot geometry: hip and thruster placement (Fig. 4) and the thrust distribution matrix C_T (1).

Everything is derived from the parameter file; nothing here is a number of its own. Positions
and directions are in the paper body frame (see huhr_core.frames) about the centre of mass.

Thruster layout, as C_T (1) implies (notes section 1):
    T1..T4 vertical, a positive input pushes along -Y_p (toward the plane), at
        T1 (+l2/2, -l1/2) front-left, T2 (+l2/2, +l1/2) front-right,
        T3 (-l2/2, -l1/2) rear-left,  T4 (-l2/2, +l1/2) rear-right   (x, z).
    T5..T8 lateral, in the X_p-Z_p plane through the centre of mass, at 45 degrees:
        T5 (+l3/2, -l4/2) along (-1, 0, -1)/sqrt 2,  T6 (+l3/2, +l4/2) along (-1, 0, +1)/sqrt 2,
        T7 (-l3/2, -l4/2) along (+1, 0, -1)/sqrt 2,  T8 (-l3/2, +l4/2) along (+1, 0, +1)/sqrt 2.
Column j of C_T is [d_j; r_j x d_j], so the matrix is the effectiveness matrix of the layout
(PX4's convention), kept apart from the allocation method in huhr_core.allocation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from huhr_core.params import Params

N_LEGS = 6
N_THRUSTERS = 8

LEFT_LEGS = (0, 2, 4)
"""0-based indices of legs 1, 3, 5 (M(i) = +1 in (20))."""

TRIPOD_A = (0, 3, 4)
"""Legs 1, 4, 5: one tripod (notes section 2)."""

TRIPOD_B = (1, 2, 5)
"""Legs 2, 3, 6: the other tripod, in antiphase."""

FRONT_LEGS = (0, 1)
REAR_LEGS = (4, 5)


def side_sign() -> NDArray[np.float64]:
    """M(i) of (20): +1 for the left legs 1, 3, 5 and -1 for the right legs 2, 4, 6."""
    m = -np.ones(N_LEGS)
    m[list(LEFT_LEGS)] = 1.0
    return m


def tripod_phase() -> NDArray[np.float64]:
    """Desired oscillator phase of each leg: 0 for tripod {1, 4, 5}, pi for {2, 3, 6}."""
    phase = np.zeros(N_LEGS)
    phase[list(TRIPOD_B)] = np.pi
    return phase


def hip_positions(p: Params) -> NDArray[np.float64]:
    """(6, 3) hip joint positions in the paper body frame (Fig. 4a).

    Legs 1/2 at x = +d1, 3/4 at x = 0, 5/6 at x = -d1; left legs at Z_p = -d2 (Z_p points right).
    """
    d1, d2, h = p.legs.hip_x, p.legs.hip_y, p.legs.hip_z
    x = np.array([d1, d1, 0.0, 0.0, -d1, -d1])
    z = -d2 * side_sign()
    return np.column_stack([x, np.full(N_LEGS, h), z])


def arc_points(l_r: float, segments: int) -> NDArray[np.float64]:
    """(segments + 1, 3) points of the C-leg in its body frame at q = pi (hip at the origin).

    The leg body frame has base_link's axes (REP-103): the arc lies in its x-z plane, from the hip
    at the origin to the far end of the diameter at (0, 0, -2 l_r), bulging backwards (x <= 0).
    """
    alpha = np.linspace(0.0, math.pi, segments + 1)
    return np.column_stack([-l_r * np.sin(alpha), np.zeros_like(alpha), -l_r * (1.0 - np.cos(alpha))])


@dataclass(frozen=True)
class ThrusterLayout:
    """Positions (8, 3) and unit directions (8, 3) of T1..T8 in the paper body frame."""

    positions: NDArray[np.float64]
    directions: NDArray[np.float64]


def thruster_layout(p: Params) -> ThrusterLayout:
    """Thruster placement of Fig. 4(b), as C_T (1) implies."""
    t = p.thrusters
    a = np.sqrt(0.5)
    positions = np.array(
        [
            [+t.l2 / 2, 0.0, -t.l1 / 2],
            [+t.l2 / 2, 0.0, +t.l1 / 2],
            [-t.l2 / 2, 0.0, -t.l1 / 2],
            [-t.l2 / 2, 0.0, +t.l1 / 2],
            [+t.l3 / 2, 0.0, -t.l4 / 2],
            [+t.l3 / 2, 0.0, +t.l4 / 2],
            [-t.l3 / 2, 0.0, -t.l4 / 2],
            [-t.l3 / 2, 0.0, +t.l4 / 2],
        ]
    )
    directions = np.array(
        [
            [0.0, -1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, -1.0, 0.0],
            [-a, 0.0, -a],
            [-a, 0.0, +a],
            [+a, 0.0, -a],
            [+a, 0.0, +a],
        ]
    )
    return ThrusterLayout(positions=positions, directions=directions)


def effectiveness_matrix(layout: ThrusterLayout) -> NDArray[np.float64]:
    """C_T of (1): the (6, 8) map from thruster inputs (N) to the body wrench [F; M].

    Column j is [d_j; r_j x d_j] for thruster j at r_j pushing along unit d_j.
    """
    forces = layout.directions.T
    moments = np.cross(layout.positions, layout.directions).T
    return np.vstack([forces, moments])


def thrust_matrix(p: Params) -> NDArray[np.float64]:
    """C_T (1) of the robot described by ``p``."""
    return effectiveness_matrix(thruster_layout(p))
