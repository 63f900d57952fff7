"""The gait mapping: (9), the aperiodic mapping (14), the climbing mapping (18), and yaw
steering (19)-(20), plus the support angle on the next plane from (11).

(14), for the i-th oscillator (u_i, v_i) normalised by the limit-cycle radius R (the paper
assumes R = 1, notes section 3):

    stance (v_i <= 0):  q_i^d =  theta_si/2 sin(pi/2 u_i) + pi - Delta theta_i
    swing  (v_i > 0):   q_i^d = -theta_ti/2 sin(pi/2 u_i) + theta_ti/2 + theta_si/2 + pi - Delta theta_i

(18) is (14) with Delta theta_i = 0. Both branches meet at u_i = 1 (stance to swing) with equal
position and zero slope. Over a swing the target advances theta_ti, so with Delta theta_i = 0 and
theta_ti = 2 pi - theta_si each cycle advances exactly 2 pi. The targets here are unwrapped:
2 pi times the oscillator's completed cycles is added, so q^d is continuous and increasing.

Beyond the paper, ``gait.timing`` = 1 (``UNIFORM``) keeps (14)'s branches, end points, theta_si,
theta_ti and Delta theta_i, and changes only when within a half-cycle the leg gets where
(``hip_targets_uniform``). With the oscillator phase phi_i = atan2(v_i, u_i):

    stance (v_i <= 0, phi_i in [-pi, 0]):  q_i^d = theta_si/2 (1 + 2 phi_i/pi) + pi - Delta theta_i
    swing  (v_i > 0, x_i = phi_i/pi in (0, 1)):  q_i^d = theta_si/2 + H_i(x_i) + pi - Delta theta_i

H_i is the cubic Hermite curve from 0 to theta_ti whose slopes (per unit x) are theta_si at
lift-off and theta_li = max(2 (2 pi - theta_ti) - theta_si, 0) at touchdown. With
theta_ti = 2 pi - (theta_si + theta_si,next)/2 + k Delta theta_i (``swing_angle``), theta_li is
theta_si,next - 2 k Delta theta_i: on one plane, exactly the stance the swing lands on; in a
transition, the swing correction k Delta theta_i of theta_ti also slows the landing of a leg
bound for the plane ahead (Delta theta_i > 0). So the stance leg turns at the constant rate
theta_si phi_dot / pi, and the swing lifts off and lands at the speed of the stance it leaves
and of the one it starts: q^d and its rate are continuous (C1) at both switches. As printed,
sin(pi/2 u_i) stops the stance leg at both ends and runs it fastest mid-stance, while the body,
carried by its inertia and the other tripod, keeps moving: the legs then skid at every
touchdown (docs/decisions.md, "Against stance slip"). H_i' is a concave parabola (theta_ti > pi) with
non-negative end values, so the uniform target never runs backwards either.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from huhr_core.angles import wrap_to_pi
from huhr_core.geometry import side_sign
from huhr_core.leg import next_plane_support_angle

PAPER = 0
"""gait.timing: (14) as printed, sin(pi/2 u_i) within each half-cycle."""
UNIFORM = 1
"""gait.timing: the same end points on a uniform timing law (module docstring)."""


def delta_theta(leg_wall_pitch: ArrayLike, theta: float) -> NDArray[np.float64]:
    """Delta theta_i of (9): theta_bar_i - theta, rad."""
    return np.asarray(leg_wall_pitch, dtype=float) - theta


def support_angle_from_yaw(
    psi: float, psi_d: float, theta_s0: float, k_psi: float, lower: float, upper: float
) -> NDArray[np.float64]:
    """theta_si of (19), clamped to [lower, upper]: k_psi M(i) (psi - psi_d) + theta_s0.

    M(i) is (20): +1 for the left legs 1, 3, 5, -1 for the right legs. The yaw error is wrapped
    to (-pi, pi]. (19) alone can ask for impossible stances (k_psi = 4 and a 1.08 rad error give
    5.1 rad, notes section 5), hence the clamp to the feasible range of the parameter file.
    """
    return support_angle_from_error(float(wrap_to_pi(psi - psi_d)), theta_s0, k_psi, lower, upper)


_SIDE_SIGN = side_sign()  # M(i) of (20), built once
_SIDE_SIGN.setflags(write=False)


def support_angle_from_error(error: float, theta_s0: float, k_psi: float, lower: float, upper: float) -> NDArray[np.float64]:
    """theta_si of (19) from the heading error psi - psi_d (already wrapped), clamped."""
    return np.minimum(np.maximum(k_psi * _SIDE_SIGN * error + theta_s0, lower), upper)  # np.clip, cheaper


def swing_angle(theta_s: ArrayLike, delta: ArrayLike, k: float, theta_s_next: ArrayLike | None = None) -> NDArray[np.float64]:
    """theta_ti = 2 pi - theta_si + k Delta theta_i (Sec. III-A, after (14)).

    With ``theta_s_next`` (the support angle of the stance that follows the swing) it is
    2 pi - (theta_si + theta_si_next) / 2 + k Delta theta_i: the swing then starts where the
    last stance ended and lands where the next one starts, so q^d stays continuous when the
    support angle changes between stances (``gait.swing_average`` = 1, huhr_core.planner). Both
    forms agree when theta_s_next = theta_s.
    """
    ts = np.asarray(theta_s, dtype=float)
    nxt = ts if theta_s_next is None else np.asarray(theta_s_next, dtype=float)
    theta_t: NDArray[np.float64] = 2.0 * np.pi - 0.5 * (ts + nxt) + k * np.asarray(delta, dtype=float)
    return theta_t


def support_angles_on_planes(
    theta_s1: ArrayLike,
    leg_wall_pitch: ArrayLike,
    from_pitch: float,
    l_r: float,
    hip_span: float,
    theta_s2_max: float,
    hip_height: float = 0.0,
) -> NDArray[np.float64]:
    """theta_si during a transition: theta_s^(1) for legs still on the plane of ``from_pitch``,
    theta_s^(2) from (11) for legs already on the next plane (theta_bar_i != from_pitch).

    ``hip_height`` is h of (10) at a convex edge (theta_bar_i < from_pitch, huhr_core.leg): the
    front hip turns about the edge on the arc of radius h; 0 keeps the hips on the planes."""
    theta_s1 = np.asarray(theta_s1, dtype=float)
    pitches = np.asarray(leg_wall_pitch, dtype=float)
    out = theta_s1.copy()
    # (19) gives one theta_s per side and the legs share at most two planes, so the six legs ask
    # (11) at most two distinct questions: each is solved once per call.
    solved: dict[tuple[float, float], float] = {}
    for i, pitch in enumerate(pitches):
        change = float(pitch - from_pitch)
        if abs(change) > 1e-12:
            key = (float(theta_s1[i]), change)
            if key not in solved:
                solved[key] = next_plane_support_angle(key[0], l_r, hip_span, change, theta_s2_max, hip_height)
            out[i] = solved[key]
    return out


def hip_targets(
    u: ArrayLike,
    v: ArrayLike,
    du: ArrayLike,
    radius: float,
    theta_s: ArrayLike,
    theta_t: ArrayLike,
    delta: ArrayLike,
    cycles: ArrayLike,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Unwrapped desired hip angles and rates from (14) (or (18) with delta = 0).

    u, v: oscillator states; du: du_i/dt from (12); cycles: completed cycles per leg.
    Returns (q^d, dq^d/dt), rad and rad/s.
    """
    un = np.minimum(np.maximum(np.asarray(u, dtype=float) / radius, -1.0), 1.0)  # np.clip, cheaper
    v = np.asarray(v, dtype=float)
    du_n = np.asarray(du, dtype=float) / radius
    ts = np.asarray(theta_s, dtype=float)
    tt = np.asarray(theta_t, dtype=float)
    d = np.asarray(delta, dtype=float)
    s = np.sin(0.5 * np.pi * un)
    slope = 0.5 * np.pi * np.cos(0.5 * np.pi * un) * du_n
    stance = v <= 0.0
    q_stance = 0.5 * ts * s + np.pi - d
    q_swing = -0.5 * tt * s + 0.5 * tt + 0.5 * ts + np.pi - d
    q = np.where(stance, q_stance, q_swing) + 2.0 * np.pi * np.asarray(cycles, dtype=float)
    dq = np.where(stance, 0.5 * ts * slope, -0.5 * tt * slope)
    return q, dq


def hip_targets_uniform(
    u: ArrayLike,
    v: ArrayLike,
    du: ArrayLike,
    dv: ArrayLike,
    theta_s: ArrayLike,
    theta_t: ArrayLike,
    delta: ArrayLike,
    cycles: ArrayLike,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Unwrapped desired hip angles and rates of (14) (or (18) with delta = 0) on the uniform
    timing law of the module docstring (``gait.timing`` = UNIFORM, beyond the paper).

    u, v: oscillator states; du, dv: their rates from (12); cycles: completed cycles per leg.
    The phase rate is (u dv - v du) / (u^2 + v^2). Returns (q^d, dq^d/dt), rad and rad/s.
    """
    two_pi = 2.0 * math.pi
    legs = zip(*(np.asarray(a, dtype=float).ravel().tolist() for a in (u, v, du, dv, theta_s, theta_t, delta, cycles)))
    q, dq = [], []
    for ui, vi, dui, dvi, ts, tt, di, ci in legs:  # six legs: Python floats beat a dozen numpy calls
        r2 = ui * ui + vi * vi
        rate = (ui * dvi - vi * dui) / r2 if r2 > 0.0 else 0.0
        phi = math.atan2(vi, ui)
        base = math.pi - di + two_pi * ci
        if vi <= 0.0:  # stance; v = 0, u < 0 gives phi = +pi: the stance start, -pi
            if phi > 0.0:
                phi -= two_pi
            q.append(base + 0.5 * ts * (1.0 + 2.0 * phi / math.pi))
            dq.append(ts * rate / math.pi)
        else:
            land = max(2.0 * (two_pi - tt) - ts, 0.0)  # theta_li
            x = phi / math.pi
            x2 = x * x
            h = tt * (3.0 * x2 - 2.0 * x2 * x) + ts * (x2 * x - 2.0 * x2 + x) + land * (x2 * x - x2)
            dh = tt * (6.0 * x - 6.0 * x2) + ts * (3.0 * x2 - 4.0 * x + 1.0) + land * (3.0 * x2 - 2.0 * x)
            q.append(base + 0.5 * ts + h)
            dq.append(dh * rate / math.pi)
    return np.array(q), np.array(dq)
