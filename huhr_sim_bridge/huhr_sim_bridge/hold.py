"""What a HUHR driver does when the controller's commands stop: the command-silence rule.

Part of the driver contract (docs/driver-contract.md, "Command silence"); the sim bridge implements it, and a real
driver must too. Times are sim (robot) time; a command counts when it is valid (it passed the
checks of :mod:`huhr_sim_bridge.convert`). With ``safety.command_timeout`` = c,
``safety.thrust_hold`` = h and ``safety.thrust_ramp`` = r (the parameter file), a silence of s
seconds since the last valid command gives:

- legs (``hip_efforts``): s <= c: the last command is applied again; s > c: the driver holds the
  legs where they were when the hold began, with its own position loop, the PD (15) with
  ``hip_motor.kp``/``kd`` and target velocity 0, clamped to ``hip_motor.effort_limit``;
- thrusters (``thrust``): s <= c + h: the last command (the adhesion that keeps the stance legs
  on their wall); then it ramps linearly to zero over r; after c + h + r: zero.

The first valid command after a silence ends the hold at once. Pure numpy, no ROS.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from huhr_core.pd import pd_torque


class CommandHold:
    """The command-silence rule for the legs and the thrusters (see the module docstring)."""

    def __init__(self, params: Any) -> None:
        s, m = params.safety, params.hip_motor
        self.timeout_ns = round(s.command_timeout * 1e9)
        self.hold_ns = round(s.thrust_hold * 1e9)
        self.ramp_ns = round(s.thrust_ramp * 1e9)
        self.kp, self.kd, self.effort_limit = m.kp, m.kd, m.effort_limit
        self.reset()

    def reset(self, t_ns: int = 0) -> None:
        """Start over at sim time ``t_ns`` (a reset of the simulator): as if both commands came then."""
        self.last_ns = {"efforts": t_ns, "thrust": t_ns}
        self.hold_q: NDArray[np.float64] | None = None

    def received(self, slot: str, t_ns: int) -> None:
        """A valid command for ``slot`` ("efforts" or "thrust") was taken at sim time ``t_ns``."""
        self.last_ns[slot] = max(self.last_ns[slot], int(t_ns))
        if slot == "efforts":
            self.hold_q = None

    def silence_ns(self, slot: str, t_ns: int) -> int:
        return max(0, int(t_ns) - self.last_ns[slot])

    def holding_legs(self, t_ns: int) -> bool:
        return self.silence_ns("efforts", t_ns) > self.timeout_ns

    def efforts(self, t_ns: int, last: NDArray[np.float64], q: NDArray[np.float64], dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """The hip torques to apply at ``t_ns``: ``last`` while the silence is within the timeout,
        else the position hold on the angles ``q`` measured when the hold began."""
        if not self.holding_legs(t_ns):
            return last
        if self.hold_q is None:
            self.hold_q = np.array(q, dtype=float)
        return pd_torque(self.hold_q, np.zeros_like(self.hold_q), q, dq, self.kp, self.kd, self.effort_limit)

    def holding_thrust(self, t_ns: int) -> bool:
        """The thrust command has been silent for more than the timeout (held, ramping or zero)."""
        return self.silence_ns("thrust", t_ns) > self.timeout_ns

    def thrust_scale(self, t_ns: int) -> float:
        """Factor on the last thrust command at ``t_ns``: 1, then the ramp down, then 0."""
        into_ramp = self.silence_ns("thrust", t_ns) - self.timeout_ns - self.hold_ns
        if into_ramp <= 0:
            return 1.0
        if into_ramp >= self.ramp_ns:
            return 0.0
        return 1.0 - into_ramp / self.ramp_ns

    def thrust(self, t_ns: int, last: NDArray[np.float64]) -> NDArray[np.float64]:
        """The thrust to apply at ``t_ns`` from the last valid command ``last``."""
        scale = self.thrust_scale(t_ns)
        return last if scale == 1.0 else np.asarray(last, dtype=float) * scale
