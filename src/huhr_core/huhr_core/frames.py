"""The one place where the paper's body frame meets REP-103.

Paper body frame (Fig. 3, deduced from C_T (1), notes section 1):
    X_p forward, Y_p away from the plane the robot stands on (up, on the floor), Z_p = X_p x Y_p
    (to the right). Attitude (phi, theta, psi): roll about X_p, pitch about Z_p (nose up
    positive, so theta = theta_bar on a plane of pitch theta_bar), yaw about Y_p.

REP-103 body frame base_link: x forward, y left, z up. World frame: ENU, with the planes of a
scenario following one another along +x.

    x_ros = X_p,   y_ros = -Z_p,   z_ros = Y_p

Both are right-handed; the map is a proper rotation. Every message carries REP-103; huhr_core's
equations run in the paper frame. Convert only through this module.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

PAPER_TO_ROS: NDArray[np.float64] = np.array(
    [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]
)
"""Rotation matrix taking a paper-body vector to a base_link vector."""

ROS_TO_PAPER: NDArray[np.float64] = PAPER_TO_ROS.T
"""Rotation matrix taking a base_link vector to a paper-body vector."""


def vector_to_ros(v_paper: ArrayLike) -> NDArray[np.float64]:
    """A 3-vector (or an (n, 3) array) from the paper body frame to base_link."""
    return np.asarray(v_paper, dtype=float) @ PAPER_TO_ROS.T


def vector_to_paper(v_ros: ArrayLike) -> NDArray[np.float64]:
    """A 3-vector (or an (n, 3) array) from base_link to the paper body frame."""
    return np.asarray(v_ros, dtype=float) @ ROS_TO_PAPER.T


def wrench_to_ros(w_paper: ArrayLike) -> NDArray[np.float64]:
    """A wrench [F; M] (6,) or (6, n) from the paper body frame to base_link.

    Force and moment rotate alike, since the map is a proper rotation.
    """
    w = np.asarray(w_paper, dtype=float)
    return np.concatenate([PAPER_TO_ROS @ w[:3], PAPER_TO_ROS @ w[3:6]])


def wrench_to_paper(w_ros: ArrayLike) -> NDArray[np.float64]:
    """A wrench [F; M] (6,) or (6, n) from base_link to the paper body frame."""
    w = np.asarray(w_ros, dtype=float)
    return np.concatenate([ROS_TO_PAPER @ w[:3], ROS_TO_PAPER @ w[3:6]])
