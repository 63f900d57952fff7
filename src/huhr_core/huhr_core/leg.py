"""Single C-leg kinematics: (2), and the support angle on the next plane, (10)-(11).

The C-leg is a semicircular arc of radius l_r with the hip S at one end (Fig. 5). At q = pi the
diameter SM is perpendicular to the plane.

Note on (2): for a rigid arc rolling without slip through theta_s while the body stays level,
the hip moves l_r (theta_s + 2 sin(theta_s / 2)) along the plane and rises and falls by
l_r (1 - cos(theta_s / 2)). The paper prints (theta_s / 2 + 3 sin(theta_s / 2)) l_r and
2 l_r (1 - cos(theta_s / 2)). Both forms agree to first order in theta_s (2 theta_s l_r). We
implement (2) as printed, because (11) is built on it and the paper's figure l_y = 2.3 cm at
theta_s = pi/3 fixes l_r from it; ``rolling_hip_displacement`` gives the exact rolling geometry
for comparison and for evaluation.
"""

from __future__ import annotations

import math

from scipy.optimize import brentq


def hip_displacement(theta_s: float, l_r: float) -> tuple[float, float]:
    """(l_x, l_y) of (2): hip travel along and normal to the plane over one stance of theta_s.

    l_x = (theta_s / 2 + 3 sin(theta_s / 2)) l_r,   l_y = 2 l_r (1 - cos(theta_s / 2)).
    """
    half = 0.5 * theta_s
    return (half + 3.0 * math.sin(half)) * l_r, 2.0 * l_r * (1.0 - math.cos(half))


def rolling_hip_displacement(theta_s: float, l_r: float) -> tuple[float, float]:
    """Exact hip travel of a rigid arc rolling without slip through theta_s (see module note)."""
    half = 0.5 * theta_s
    return l_r * (theta_s + 2.0 * math.sin(half)), l_r * (1.0 - math.cos(half))


def rear_hip_travel(a: float, hip_span: float, pitch_change: float) -> float:
    """b of (10): travel of the rear hip along plane 1 while the front hip moves a along plane 2.

    b ~ L + a cos(dtheta) - sqrt(L^2 - (a sin(dtheta))^2), dtheta = theta_bar(2) - theta_bar(1).
    Raises ValueError when a sin(dtheta) exceeds L (the body cannot span the two planes).
    """
    s = a * math.sin(pitch_change)
    if abs(s) > hip_span:
        raise ValueError(f"front travel {a:.4g} m cannot be spanned by L = {hip_span:.4g} m")
    return hip_span + a * math.cos(pitch_change) - math.sqrt(hip_span**2 - s**2)


def next_plane_support_angle(
    theta_s1: float, l_r: float, hip_span: float, pitch_change: float, theta_s2_max: float
) -> float:
    """theta_s^(2) from (11): the support angle of a leg rolling on the next plane.

    Solves  b(l_x(theta_s2)) = l_x(theta_s1)  with b from (10) and l_x from (2): the rear hip,
    rolling theta_s1 on plane 1, and the front hip, rolling theta_s2 on plane 2, keep the rigid
    body's hip span L. With equal planes (pitch_change = 0) the solution is theta_s1 exactly.
    The root is searched in (0, theta_s2_max]; when the rear travel needs more than theta_s2_max
    (or more than the span allows) the result is clamped to that bound.
    """
    target, _ = hip_displacement(theta_s1, l_r)
    upper = theta_s2_max
    sin_change, cos_change = math.sin(pitch_change), math.cos(pitch_change)
    # l_x sin(dtheta) must stay below L for (10) to be defined.
    while abs(hip_displacement(upper, l_r)[0] * sin_change) > hip_span:
        upper *= 0.99
    span_sq = hip_span**2

    def residual(theta_s2: float) -> float:
        # rear_hip_travel(hip_displacement(theta_s2)[0]) - target, written out with the same
        # arithmetic (bit for bit): brentq evaluates it about ten times a call, six calls a step
        # in a transition, and the two calls and the tuple cost more than the maths.
        half = 0.5 * theta_s2
        a = (half + 3.0 * math.sin(half)) * l_r
        s = a * sin_change
        return hip_span + a * cos_change - math.sqrt(span_sq - s**2) - target

    if residual(upper) < 0.0:
        return upper
    return float(brentq(residual, 1e-9, upper, xtol=1e-12))
