"""The hip-joint PD law (15), with a consistent angle error and effort limits.

(15): tau_i = k_p (q_i^d - q_i) + k_d (dq_i^d - dq_i).

q_i^d is unwrapped (it grows by 2 pi per gait cycle) while an encoder reports q_i modulo 2 pi,
so the position error is the wrapped difference in (-pi, pi] (notes section 4). The torque is
clamped to the motor's effort limit, and a non-finite input never produces a command.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from huhr_core.angles import wrap_to_pi


def position_error(q_desired: ArrayLike, q_measured: ArrayLike) -> NDArray[np.float64]:
    """q^d - q wrapped into (-pi, pi]: the same error whether q is unwrapped or modulo 2 pi."""
    return np.asarray(
        wrap_to_pi(np.asarray(q_desired, dtype=float) - np.asarray(q_measured, dtype=float)),
        dtype=float,
    )


def pd_torque(
    q_desired: ArrayLike,
    dq_desired: ArrayLike,
    q: ArrayLike,
    dq: ArrayLike,
    kp: float,
    kd: float,
    effort_limit: float,
) -> NDArray[np.float64]:
    """tau of (15), clamped to [-effort_limit, effort_limit].

    Raises ValueError if any input is non-finite: the caller (the node) rejects that input and
    keeps its last valid command instead.
    """
    arrays = [np.asarray(a, dtype=float) for a in (q_desired, dq_desired, q, dq)]
    qd, dqd, qm, dqm = arrays
    if not np.isfinite(qd + dqd + qm + dqm).all():  # one check for the four; only then find which (or an overflow)
        for name, a in zip(("q_desired", "dq_desired", "q", "dq"), arrays):
            if not np.isfinite(a).all():
                raise ValueError(f"{name} must be finite, got {a}")
    tau = kp * wrap_to_pi(qd - qm) + kd * (dqd - dqm)  # position_error
    clamped: NDArray[np.float64] = np.minimum(np.maximum(tau, -effort_limit), effort_limit)  # np.clip, cheaper
    return clamped
