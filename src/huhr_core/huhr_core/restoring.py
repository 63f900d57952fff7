"""The restoring wrench of gravity and buoyancy, g(t) of (8).

In the paper body frame, with the centre of mass at the origin and r_B = (x_c, y_c, z_c) the
centre of buoyancy, the world's up direction is

    e_up = (sin theta, cos theta cos phi, -cos theta sin phi),

(yaw about Y_p, pitch about Z_p, roll about X_p, as the force rows of (8) imply), and

    g = [(B - G) e_up ;  r_B x (B e_up)].

The force rows are (8) exactly. The moment rows of (8) as printed are the negative of
r_B x (B e_up): with r_B above the centre of mass they would tip the robot over instead of
righting it. Physics wins (notes section 7): we use r_B x (B e_up), the moment that buoyancy
acting at r_B really exerts, and huhr_core.allocation cancels it as (17) intends.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def up_in_body(theta: float, phi: float) -> NDArray[np.float64]:
    """The world's up direction in the paper body frame at pitch theta and roll phi."""
    return np.array([np.sin(theta), np.cos(theta) * np.cos(phi), -np.cos(theta) * np.sin(phi)])


def restoring_wrench(
    theta: float, phi: float, buoyancy: float, weight: float, r_b: ArrayLike
) -> NDArray[np.float64]:
    """g(t) of (8): the wrench [F; M] that gravity G and buoyancy B exert about the centre of mass.

    ``r_b`` is the centre of buoyancy in the paper body frame (convert from the parameter file's
    base_link vector with huhr_core.frames.vector_to_paper).
    """
    return restoring_wrench_from_up(up_in_body(theta, phi), buoyancy, weight, r_b)


def restoring_wrench_from_up(up_body: ArrayLike, buoyancy: float, weight: float, r_b: ArrayLike) -> NDArray[np.float64]:
    """g(t) of (8) from the measured up direction in the paper body frame.

    The same wrench as ``restoring_wrench`` (whose e_up is this vector written with ZYX
    angles), but defined at any attitude, a vertical wall included.
    """
    ux, uy, uz = (float(c) for c in np.asarray(up_body, dtype=float).reshape(3))
    rx, ry, rz = (float(c) for c in np.asarray(r_b, dtype=float).reshape(3))
    f, b = buoyancy - weight, buoyancy
    # [F; r_B x B e_up], the cross product written out (np.cross costs ~20 us on a 3-vector)
    return np.array([f * ux, f * uy, f * uz, ry * b * uz - rz * b * uy, rz * b * ux - rx * b * uz, rx * b * uy - ry * b * ux])
