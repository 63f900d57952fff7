"""The no-slip constraint and the force transfer to the centre of mass, (3)-(6).

All vectors are in the paper body frame (huhr_core.frames).

Sign convention (notes section 7). As printed, (1) and (6) disagree: (6) sums F_Tiy as the
positive pressure the plane must feel, while by (1) a positive T1..T4 pushes the body along
-Y_b, toward the plane. We keep the paper's scalar F_Tiy >= 0 (the extra pressing force that
leg i needs, along the inward normal of its plane) and return from ``pressing_force`` the force
the thrusters must produce on the body: minus the sum of (6). On the floor it points down,
onto the floor; on a vertical wall, into the wall.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def torque_force_components(
    tau: ArrayLike, q: ArrayLike, theta: float, leg_wall_pitch: ArrayLike, l_r: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(F_tau_ix, F_tau_iy) of (3): hip torque transferred to the touchpoint, in frame p_i.

    F_tau_ix = tau_i / (2 l_r),
    F_tau_iy = tau_i / (2 l_r) tan((pi - q_i + theta - theta_bar_i) / 2).
    ``q`` may be unwrapped: the half-angle is taken of the wrapped q - pi.
    """
    tau = np.asarray(tau, dtype=float)
    q = np.asarray(q, dtype=float)
    dq = np.mod(q, 2.0 * np.pi) - np.pi  # q_i - pi, wrapped to [-pi, pi)
    f_x = tau / (2.0 * l_r)
    half = 0.5 * (-dq + theta - np.asarray(leg_wall_pitch, dtype=float))
    f_y = f_x * np.tan(half)
    return f_x, f_y


def required_pressing(
    f_tau_x: ArrayLike,
    f_tau_y: ArrayLike,
    mu: float,
    margin: float,
    min_normal_force: float,
) -> NDArray[np.float64]:
    """F_Tiy of (4): the thruster pressing force leg i needs so that |F_tau_ix| <= mu N_i.

    N_i = F_Tiy + F_tau_iy must reach max(margin |F_tau_ix| / mu, min_normal_force); the part
    the torque already supplies (F_tau_iy) is credited, and F_Tiy is never negative (thrusters
    do not pull a leg off its plane).
    """
    need = np.maximum(margin * np.abs(np.asarray(f_tau_x, dtype=float)) / mu, min_normal_force)
    f_ty: NDArray[np.float64] = np.maximum(need - np.asarray(f_tau_y, dtype=float), 0.0)
    return f_ty


def touchpoint_rotation(theta: float, phi: float, wall_pitch: float) -> NDArray[np.float64]:
    """(5): rotation from the touchpoint frame p_i to the body frame, for a leg on a plane of
    pitch theta_bar_i, with the body at pitch theta and roll phi.

    Column 2 is the plane's outward normal Y_p in body coordinates.
    """
    d = theta - wall_pitch
    c, s = np.cos(d), np.sin(d)
    cp, sp = np.cos(phi), np.sin(phi)
    return np.array([[c, s, 0.0], [-s * cp, c * cp, sp], [s * sp, -c * sp, cp]])


def pressing_force(
    f_ty: ArrayLike, stance: ArrayLike, theta: float, phi: float, leg_wall_pitch: ArrayLike
) -> NDArray[np.float64]:
    """The body force [T_x, T_y, T_z] the thrusters must produce, from (6).

    (6) sums a_i R_i [0, F_Tiy, 0]^T, the reaction each stance leg's plane must supply; the
    thrusters push the other way, so the result is its negative (module note).
    """
    normals = np.array([touchpoint_rotation(theta, phi, float(p))[:, 1] for p in np.asarray(leg_wall_pitch, dtype=float)])
    return pressing_force_along(f_ty, stance, normals)


def pressing_force_along(f_ty: ArrayLike, stance: ArrayLike, normals: ArrayLike) -> NDArray[np.float64]:
    """(6) with each leg's plane normal given in body coordinates, shape (6, 3).

    ``pressing_force`` takes the normals from (5); the controller passes them from the full
    orientation instead (huhr_core.attitude.BodyAttitude.normal_in_body), which is the same
    where (5) holds and stays exact when the heading is not along the slope.
    """
    f = np.asarray(f_ty, dtype=float) * np.asarray(stance, dtype=float)
    pressing: NDArray[np.float64] = -(f[:, None] * np.asarray(normals, dtype=float)).sum(axis=0)
    return pressing
