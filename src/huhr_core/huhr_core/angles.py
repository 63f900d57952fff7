"""Angle helpers shared by the gait, the PD (15) and the operator input."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray


def wrap_to_pi(angle: ArrayLike) -> NDArray[np.float64] | float:
    """Wrap an angle (rad) into (-pi, pi].

    Used for the yaw error of (19), the desired yaw an operator sends, and the PD error (15)
    between an unwrapped target and an encoder reading modulo 2 pi.
    """
    if isinstance(angle, (float, int)):  # the scalar case without numpy's per-call cost
        return math.pi - (math.pi - float(angle)) % (2.0 * math.pi)
    a = np.asarray(angle, dtype=float)
    wrapped = np.pi - np.mod(np.pi - a, 2.0 * np.pi)
    if wrapped.ndim == 0:
        return float(wrapped)
    return wrapped


def wrap_heading(value: float) -> float:
    """A heading into (-pi, pi] as a float; a value already there passes unchanged (bit for bit),
    so that an operator's yaw command and its report compare equal."""
    return float(value) if -math.pi < value <= math.pi else float(wrap_to_pi(value))
