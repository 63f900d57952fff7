"""Hip PD (15): the consistent wrapped error, the effort limit, and refusal of non-finite input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.pd import pd_torque, position_error


def test_eq15_hand_value() -> None:
    tau = pd_torque([1.0], [0.5], [0.8], [0.1], kp=10.0, kd=0.5, effort_limit=8.0)
    assert tau[0] == pytest.approx(10 * 0.2 + 0.5 * 0.4)


def test_error_is_the_same_for_unwrapped_and_wrapped_angles() -> None:
    q_desired = 40 * math.pi + 0.3  # 20 gait cycles in
    for q in (0.1, 0.1 + 2 * math.pi, 0.1 - 6 * math.pi):
        assert position_error([q_desired], [q])[0] == pytest.approx(0.2)
    # across the 0 / 2 pi seam: the short way round
    assert position_error([2 * math.pi + 0.05], [2 * math.pi - 0.05])[0] == pytest.approx(0.1)
    assert position_error([0.05], [2 * math.pi - 0.05])[0] == pytest.approx(0.1)


def test_effort_is_clamped() -> None:
    tau = pd_torque([3.0, -3.0], [0, 0], [0, 0], [0, 0], kp=10.0, kd=0.0, effort_limit=8.0)
    np.testing.assert_allclose(tau, [8.0, -8.0])


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_non_finite_inputs_are_refused(bad: float) -> None:
    with pytest.raises(ValueError, match="must be finite"):
        pd_torque([bad], [0.0], [0.0], [0.0], kp=10.0, kd=0.0, effort_limit=8.0)
