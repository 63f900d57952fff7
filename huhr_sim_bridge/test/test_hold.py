"""huhr_sim_bridge.hold: the driver's command-silence rule, in numbers."""

from __future__ import annotations

import numpy as np

from huhr_core.params import load_params
from huhr_core.pd import pd_torque
from huhr_sim_bridge.hold import CommandHold

MS = 1_000_000


def test_legs_keep_the_last_command_then_hold_their_angles() -> None:
    p = load_params()
    hold = CommandHold(p)
    last = np.full(6, 1.5)
    hold.received("efforts", 1_000 * MS)
    q0 = np.linspace(0.1, 3.0, 6)
    dq = np.full(6, 0.5)
    t_limit = 1_000 * MS + round(p.safety.command_timeout * 1e9)
    assert hold.efforts(t_limit, last, q0, dq) is last  # within the timeout: the last command again
    tau = hold.efforts(t_limit + 20 * MS, last, q0, dq)  # past it: the position hold on q0
    np.testing.assert_allclose(tau, pd_torque(q0, np.zeros(6), q0, dq, p.hip_motor.kp, p.hip_motor.kd, p.hip_motor.effort_limit))
    q1 = q0 + 0.1  # the legs were pushed on: the hold pulls them back toward q0, within the limit
    tau = hold.efforts(t_limit + 40 * MS, last, q1, np.zeros(6))
    np.testing.assert_allclose(tau, -p.hip_motor.kp * 0.1)
    assert np.all(np.abs(tau) <= p.hip_motor.effort_limit)
    hold.received("efforts", t_limit + 60 * MS)  # a command again: the hold ends at once
    assert hold.efforts(t_limit + 60 * MS, last, q1, dq) is last and hold.hold_q is None


def test_thrust_is_held_then_ramped_to_zero() -> None:
    p = load_params()
    s = p.safety
    hold = CommandHold(p)
    last = np.array([10.0, -10.0, 5.0, 5.0, 0.0, 1.0, -1.0, 40.0])
    hold.received("thrust", 0)
    held_until = round((s.command_timeout + s.thrust_hold) * 1e9)
    assert hold.thrust_scale(held_until) == 1.0
    np.testing.assert_array_equal(hold.thrust(held_until, last), last)
    half = held_until + round(s.thrust_ramp * 1e9 / 2)
    assert abs(hold.thrust_scale(half) - 0.5) < 1e-9
    np.testing.assert_allclose(hold.thrust(half, last), last / 2)
    end = held_until + round(s.thrust_ramp * 1e9)
    assert hold.thrust_scale(end) == 0.0 and not np.any(hold.thrust(end + 1_000 * MS, last))
    hold.received("thrust", end)
    assert hold.thrust_scale(end + 20 * MS) == 1.0


def test_reset_starts_the_silence_over() -> None:
    hold = CommandHold(load_params())
    assert hold.holding_legs(10_000 * MS)
    hold.reset()
    assert not hold.holding_legs(0) and hold.thrust_scale(0) == 1.0
