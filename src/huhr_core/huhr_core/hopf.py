"""The Hopf oscillator network, (12)-(13), with tripod coupling.

(12):  dX_i/dt = [sigma (R^2 - r_i^2) u_i - 2 pi omega v_i,
                  sigma (R^2 - r_i^2) v_i + 2 pi omega u_i] + lambda sum_j Delta_i^j,
with r_i^2 = u_i^2 + v_i^2. On the limit cycle u = R cos(2 pi omega t), v = R sin(2 pi omega t)
(counter-clockwise), so during stance (v <= 0) u rises from -R to R (notes section 3).

Coupling (13). As printed, Delta_i^j = Rot(phi_i^j) X_i rotates the oscillator's *own* state;
that term does not depend on X_j and cannot lock the network. We use the diffusive form that
does lock it (notes section 3):

    Delta_i^j = Rot(phi_i^j) X_j - X_i,    phi_i^j = phi_i - phi_j (desired phase of i minus j),

which vanishes exactly on the locked tripod, so the locked network keeps radius R and frequency
omega. Every oscillator is coupled to the five others; the tripod pattern puts legs {1, 4, 5}
at phase 0 and {2, 3, 6} at phase pi (huhr_core.geometry.tripod_phase).

The network is integrated on the time step it is given (sim time), with fixed-step RK4, so the
same inputs always give the same states.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from huhr_core.geometry import tripod_phase


def rotation(angle: ArrayLike) -> NDArray[np.float64]:
    """2-D rotation matrices Rot(angle), shape (..., 2, 2)."""
    a = np.asarray(angle, dtype=float)
    c, s = np.cos(a), np.sin(a)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


class HopfNetwork:
    """Six coupled Hopf oscillators (12)-(13).

    ``state`` is (6, 2) = [u_i, v_i]; ``cycles`` counts completed gait cycles per leg (each
    swing-to-stance crossing, v going from > 0 to <= 0), which the mapping uses to unwrap q^d.
    """

    def __init__(
        self,
        omega: float,
        radius: float,
        sigma: float,
        coupling: float,
        phase_pattern: ArrayLike | None = None,
        initial_state: ArrayLike | None = None,
    ) -> None:
        pattern = tripod_phase() if phase_pattern is None else np.asarray(phase_pattern, dtype=float)
        self.phase_pattern = pattern
        self.configure(omega, radius, sigma, coupling)
        if initial_state is None:
            # Start on the limit cycle in the locked pattern, shifted by -pi/2 so that the
            # phase-0 group is at mid-stance (u = 0, v = -R, q^d = pi) and the other mid-swing.
            start = pattern - np.pi / 2
            initial_state = self.radius * np.column_stack([np.cos(start), np.sin(start)])
        self.state = np.array(initial_state, dtype=float).reshape(len(pattern), 2)
        self.cycles = np.zeros(len(pattern), dtype=np.int64)

    def configure(self, omega: float, radius: float, sigma: float, coupling: float) -> None:
        """Set omega, R, sigma and lambda of (12) (at start, or when a parameter is set at runtime)
        and rebuild the matrices of the right-hand side from them."""
        self.omega = float(omega)
        self.radius = float(radius)
        self.sigma = float(sigma)
        self.coupling = float(coupling)
        self._linear = self.linear_operator()
        # sigma r_i^2 for both rows of oscillator i, as one matrix on the squared stacked state
        self._radial = self.sigma * np.kron(np.eye(len(self.phase_pattern)), np.ones((2, 2)))
        self._sigma_r2 = self.sigma * self.radius * self.radius

    def linear_operator(self) -> NDArray[np.float64]:
        """The linear part of (12)-(13) as one (2n, 2n) matrix on the stacked state [u_1, v_1, ...].

        The rotation term 2 pi omega [-v_i, u_i] and the diffusive coupling
        lambda sum_{j != i} (Rot(phi_i^j) X_j - X_i) are both linear in X, so they fold into one
        matrix, built once; only the radial term sigma (R^2 - r_i^2) X_i is left per step.
        """
        n = len(self.phase_pattern)
        w = 2.0 * np.pi * self.omega
        rot = rotation(self.phase_pattern[:, None] - self.phase_pattern[None, :])  # Rot(phi_i^j)
        op = np.zeros((n, 2, n, 2))
        for i in range(n):
            op[i, :, i, :] = [[0.0, -w], [w, 0.0]]
            for j in range(n):
                if j != i:
                    op[i, :, j, :] += self.coupling * rot[i, j]
                    op[i, :, i, :] -= self.coupling * np.eye(2)
        return op.reshape(2 * n, 2 * n)

    def derivative(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Right-hand side of (12) with the coupling (13) (module docstring), for a (6, 2) state."""
        x = np.asarray(x, dtype=float)
        return self._rhs(x.reshape(-1)).reshape(x.shape)

    def _rhs(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """(12)-(13) on the stacked state [u_1, v_1, ...]: the radial term sigma (R^2 - r_i^2) X_i
        plus the linear operator (``linear_operator``)."""
        return (self._sigma_r2 - self._radial @ (x * x)) * x + self._linear @ x

    def step(self, dt: float, substeps: int = 2) -> NDArray[np.float64]:
        """Advance the network by ``dt`` seconds (RK4 in ``substeps`` equal steps)."""
        if not (np.isfinite(dt) and dt > 0.0):
            raise ValueError(f"time step must be finite and > 0, got {dt!r}")
        h = dt / substeps
        before_v = self.state[:, 1].copy()
        x = self.state.reshape(-1)
        f = self._rhs
        for _ in range(substeps):
            k1 = f(x)
            k2 = f(x + (0.5 * h) * k1)
            k3 = f(x + (0.5 * h) * k2)
            k4 = f(x + h * k3)
            x = x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
        state = x.reshape(self.state.shape)
        # A swing-to-stance crossing happens on the u < 0 side (phase pi).
        crossed = (before_v > 0.0) & (state[:, 1] <= 0.0) & (state[:, 0] < 0.0)
        self.cycles += crossed
        self.state = state
        return state

    def set_state(self, state: ArrayLike, cycles: ArrayLike) -> None:
        """Re-synchronise from a recorded state (for example the last CpgState after a restart)."""
        s = np.asarray(state, dtype=float).reshape(self.state.shape)
        c = np.asarray(cycles, dtype=np.int64).reshape(self.cycles.shape)
        if not np.all(np.isfinite(s)):
            raise ValueError("oscillator state must be finite")
        self.state = s.copy()
        self.cycles = c.copy()

    @property
    def phase(self) -> NDArray[np.float64]:
        """atan2(v_i, u_i), rad, in (-pi, pi]."""
        phase: NDArray[np.float64] = np.arctan2(self.state[:, 1], self.state[:, 0])
        return phase

    @property
    def stance(self) -> NDArray[np.bool_]:
        """a_i: true while v_i <= 0 (stance branch of (14)/(18))."""
        return self.state[:, 1] <= 0.0
