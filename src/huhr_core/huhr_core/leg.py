"""Single C-leg kinematics: (2), and the support angle on the next plane, (10)-(11).

The C-leg is a semicircular arc of radius l_r with the hip S at one end (Fig. 5); the far end of
the diameter through S is the tip M. q is the hip angle of Fig. 5 and phi = q - pi the leg's
rotation from position 3, where the diameter SM is perpendicular to the plane. A stance of
support angle theta_s runs from position 1, phi = -theta_s / 2, to position 2, phi = +theta_s / 2
(symmetric about SM, Sec. II-B). The body stays level, so the leg turns through phi in the
plane's frame too. Walking forward turns the leg so that its lowest point moves backwards; the
arc bulges backwards at q = pi (huhr_core.geometry.arc_points).

Where the contact sits. The circle of the leg has its centre O at l_r from S.

- q < pi (phi < 0): the lowest point of the circle lies on the arc, at the arc angle pi + phi
  from S; the arc rolls on the plane like a wheel. O stays at l_r above the plane and moves
  l_r phi along it; S sits at l_r from O, at the angle phi from the normal.
- q = pi: the lowest point is the tip M, with S straight above it at 2 l_r.
- q > pi (phi > 0): the lowest point of the circle lies off the arc, so the leg stands on its
  tip and pivots about it; S turns on a circle of radius 2 l_r about M.

Hip height h above the plane and hip travel x along it, x = 0 at q = pi (``hip_on_plane``)::

    phi <= 0:  h = l_r (1 + cos phi),   x = l_r (phi + sin phi)
    phi >= 0:  h = 2 l_r cos phi,       x = 2 l_r sin phi

Both pieces meet at h = 2 l_r with the same slope dx/dphi = 2 l_r. Without slip the contact
point is the instantaneous centre of rotation, so dx/dphi = h and l_x is the integral of h over
the stance. Over phi in [-theta_s / 2, theta_s / 2]:

    l_x = x(theta_s / 2) - x(-theta_s / 2) = l_r (theta_s / 2 + sin(theta_s / 2)) + 2 l_r sin(theta_s / 2)
        = (theta_s / 2 + 3 sin(theta_s / 2)) l_r                                      (2), first line

the rolling half giving l_r theta_s / 2 + l_r sin(theta_s / 2) and the pivoting half
2 l_r sin(theta_s / 2). h peaks at 2 l_r at q = pi and is lowest, 2 l_r cos(theta_s / 2), at
position 2 (position 1 sits between, at l_r (1 + cos(theta_s / 2))), so the hip's excursion
normal to the plane is

    l_y = 2 l_r - 2 l_r cos(theta_s / 2) = 2 l_r (1 - cos(theta_s / 2))               (2), second line

(2) is therefore exact for the ideal semicircle rolling without slip, with l_y the peak-to-lowest
excursion; the hip ends the stance l_y / 2 lower than it starts it (so at the hand-over between
the tripods the landing arcs meet the plane before their position 1, docs/equations.md). At theta_s = pi/3 and
l_r = 0.086 m, l_y = 2.30 cm (Sec. II-B); at the paper's theta_s0 = 0.78 rad (Sec. V),
l_x = 0.1316 m and l_y = 12.9 mm.

The leg's thickness. The simulated leg is a chain of capsules of radius r_c
(``legs.capsule_radius``) along the arc (huhr_sim_bridge.mjcf), so its surface lies r_c outside
the arc. While the arc rolls (q < pi) the rolling radius is l_r + r_c: O stays at l_r + r_c
above the plane and moves (l_r + r_c) phi, while S stays at l_r from O. On the tip (q > pi) the
tip's hemisphere of radius r_c rolls: M stays at r_c above the plane and moves r_c phi.
Hence (``hip_on_plane`` with r_c, ``capsule_hip_displacement``)::

    phi <= 0:  h = r_c + l_r (1 + cos phi),   x = (l_r + r_c) phi + l_r sin phi
    phi >= 0:  h = r_c + 2 l_r cos phi,       x = r_c phi + 2 l_r sin phi

    l_x = (theta_s / 2 + 3 sin(theta_s / 2)) l_r + theta_s r_c,   l_y = 2 l_r (1 - cos(theta_s / 2))

The thickness lifts the hip by r_c (to 2 l_r + r_c at q = pi, ``Params.leg_reach``) and
lengthens the stride by theta_s r_c (9.4 mm, 7 %, at theta_s = 0.78 rad with r_c = 0.012 m); it
leaves l_y unchanged. l_x is not (2) with l_r replaced by l_r + r_c: only the rolling half rolls
on the radius l_r + r_c, S keeps its distance l_r from O and 2 l_r from M. The controller uses (2)
as printed, with l_r (``hip_displacement``), in (11); docs/equations.md gives what the thickness
would change there and what it does to (3).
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


def capsule_hip_displacement(theta_s: float, l_r: float, r_c: float) -> tuple[float, float]:
    """(l_x, l_y) of (2) for a C-leg of thickness r_c: its surface lies r_c outside the arc (module note).

    l_x = (theta_s / 2 + 3 sin(theta_s / 2)) l_r + theta_s r_c,   l_y = 2 l_r (1 - cos(theta_s / 2)).
    With r_c = 0 it is (2).
    """
    l_x, l_y = hip_displacement(theta_s, l_r)
    return l_x + theta_s * r_c, l_y


def hip_on_plane(phi: float, l_r: float, r_c: float = 0.0) -> tuple[float, float]:
    """(x, h): the hip's travel along the plane and its height above it, the leg turned phi = q - pi.

    The leg rolls without slip with the body level, x = 0 at q = pi (module note): on the arc for
    phi <= 0, on the tip for phi >= 0. r_c is the leg's thickness (0: the ideal arc of (2)).
    Defined for |phi| <= pi / 2, where the tip stays below the hip.
    """
    if abs(phi) > 0.5 * math.pi:
        raise ValueError(f"phi = {phi:.4g} rad is outside [-pi/2, pi/2]")
    if phi <= 0.0:
        return (l_r + r_c) * phi + l_r * math.sin(phi), r_c + l_r * (1.0 + math.cos(phi))
    return r_c * phi + 2.0 * l_r * math.sin(phi), r_c + 2.0 * l_r * math.cos(phi)


def contact_arc_angle(phi: float) -> float:
    """The arc angle (0 at the hip S, pi at the tip M) of the leg's point on the plane, phi = q - pi.

    pi + phi while the arc rolls (phi <= 0), pi (the tip) for phi >= 0 (module note). The angle
    is the one of huhr_core.geometry.arc_points.
    """
    return math.pi + min(phi, 0.0)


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
