"""Rigid-body inertia of the URDF's links, computed as MuJoCo's compiler does from the MJCF's geoms.

The hull is a uniform box; a C-leg is a chain of uniform capsules of one radius that share the
leg's mass equally (MuJoCo's ``mass`` on each geom of the ``leg`` class). Each capsule is a
cylinder plus two hemispherical caps of one density; its inertia about its centre is MuJoCo's
(user_objects.cc, mjCGeom), and the chain's tensor about the leg's centre of mass follows by the
parallel-axis theorem.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class Inertial:
    """Mass (kg), centre of mass (m) and the 3x3 inertia tensor about it (kg m^2), in a link's frame."""

    mass: float
    com: NDArray[np.float64]
    tensor: NDArray[np.float64]


def box_inertial(mass: float, size: ArrayLike) -> Inertial:
    """A uniform box of full edge lengths ``size`` (x, y, z), centred at the origin."""
    x, y, z = (float(c) for c in np.asarray(size, dtype=float))
    diag = np.array([y * y + z * z, x * x + z * z, x * x + y * y]) * mass / 12.0
    return Inertial(mass, np.zeros(3), np.diag(diag))


def capsule_principal(mass: float, radius: float, length: float) -> NDArray[np.float64]:
    """Principal moments (about x, y, z; z the axis) of a uniform capsule of cylinder ``length``."""
    cylinder_volume = math.pi * radius * radius * length
    sphere_volume = 4.0 * math.pi * radius ** 3 / 3.0
    sphere_mass = mass * sphere_volume / (cylinder_volume + sphere_volume)
    cylinder_mass = mass - sphere_mass
    axial = cylinder_mass * radius * radius / 2.0 + 2.0 * sphere_mass * radius * radius / 5.0
    transverse = (
        cylinder_mass * (3.0 * radius * radius + length * length) / 12.0
        + 2.0 * sphere_mass * radius * radius / 5.0
        + sphere_mass * length * (3.0 * radius + 2.0 * length) / 8.0
    )
    return np.array([transverse, transverse, axial])


def capsule_chain_inertial(points: ArrayLike, radius: float, mass: float) -> Inertial:
    """Capsules from each point to the next, of ``radius``, each of mass ``mass / segments``."""
    pts = np.asarray(points, dtype=float)
    starts, ends = pts[:-1], pts[1:]
    m = mass / len(starts)
    centres = 0.5 * (starts + ends)
    com = centres.mean(axis=0)
    tensor = np.zeros((3, 3))
    for a, b, c in zip(starts, ends, centres):
        d = b - a
        length = float(np.linalg.norm(d))
        u = d / length
        moments = capsule_principal(m, radius, length)
        # transverse moment off the axis, axial moment along it
        local = moments[0] * (np.eye(3) - np.outer(u, u)) + moments[2] * np.outer(u, u)
        r = c - com
        tensor += local + m * (float(r @ r) * np.eye(3) - np.outer(r, r))
    return Inertial(mass, com, tensor)
