"""Single C-leg kinematics: (2), and the support angle on the next plane, (10)-(11), at concave and convex edges.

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

Convex edges (beyond the paper, docs/equations.md, "Convex edges (our extension)"). At a convex
edge the pitch falls, Delta = theta_bar(2) - theta_bar(1) < 0. With the hips on the planes, as
the paper idealises Fig. 9, (10) is even in Delta: the triangle of Fig. 9 is its mirror image.
With the hips at the height h above their planes, the front hip's path is the offset line of
plane 1, an arc of radius h about the edge through -Delta, then the offset line of plane 2
(``convex_hip_path``); at a concave edge the two offset lines meet in a corner, where (10) holds
exactly, so h drops out there. ``rear_hip_travel`` and ``next_plane_support_angle`` take h for a
convex edge; ``edge_reach`` and ``edge_touch`` tell where the front leg, of reach
2 l_r + r_c (``Params.leg_reach``), can meet plane 2 while the body stays level on plane 1.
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


def convex_hip_path(a: float, hip_height: float, pitch_change: float) -> tuple[float, float]:
    """(x, y): the front hip after the path length a past a convex edge, in plane 1's frame.

    The frame has its origin on the edge, x along plane 1 forward and y along plane 1's outward
    normal. A hip at the height h above its plane (0: on the plane, as Fig. 9 idealises) keeps h
    from the surface: it leaves plane 1's offset line at (0, h) above the edge, turns about the
    edge on the arc of radius h through delta = -pitch_change, and then runs along plane 2's
    offset line, the direction (cos delta, -sin delta)::

        a <= h delta:  (h sin(a / h), h cos(a / h))
        a >= h delta:  (h sin delta + s cos delta, h cos delta - s sin delta),   s = a - h delta

    pitch_change is theta_bar(2) - theta_bar(1), in (-pi, 0).
    """
    if not -math.pi < pitch_change < 0.0:
        raise ValueError(f"pitch change {pitch_change:.4g} rad is not a convex edge's, in (-pi, 0)")
    if hip_height < 0.0:
        raise ValueError(f"hip height {hip_height:.4g} m is negative")
    delta = -pitch_change
    if hip_height > 0.0 and a <= hip_height * delta:
        turn = a / hip_height
        return hip_height * math.sin(turn), hip_height * math.cos(turn)
    s = a - hip_height * delta
    return hip_height * math.sin(delta) + s * math.cos(delta), hip_height * math.cos(delta) - s * math.sin(delta)


def rear_hip_travel(a: float, hip_span: float, pitch_change: float, hip_height: float = 0.0) -> float:
    """b of (10): travel of the rear hip along plane 1 while the front hip moves a along plane 2.

    b ~ L + a cos(dtheta) - sqrt(L^2 - (a sin(dtheta))^2), dtheta = theta_bar(2) - theta_bar(1).
    The formula is even in dtheta: at a convex edge (dtheta < 0) with the hips on the planes the
    triangle of Fig. 9 is its mirror image. With ``hip_height`` h > 0 at a convex edge the front
    hip follows ``convex_hip_path`` from above the edge, a its path length, the rear hip stays on
    plane 1's offset line, h above plane 1, and the rigid span gives (beyond the paper)

        b = L + x(a) - sqrt(L^2 - (h - y(a))^2).

    At a concave edge h does not enter: the offset lines meet in a corner, where (10) holds.
    Raises ValueError when the body cannot span the two planes.
    """
    if pitch_change < 0.0 and hip_height > 0.0:
        x, y = convex_hip_path(a, hip_height, pitch_change)
        drop = hip_height - y
        if drop > hip_span:
            raise ValueError(f"front travel {a:.4g} m cannot be spanned by L = {hip_span:.4g} m")
        return hip_span + x - math.sqrt(hip_span**2 - drop**2)
    s = a * math.sin(pitch_change)
    if abs(s) > hip_span:
        raise ValueError(f"front travel {a:.4g} m cannot be spanned by L = {hip_span:.4g} m")
    return hip_span + a * math.cos(pitch_change) - math.sqrt(hip_span**2 - s**2)


def next_plane_support_angle(
    theta_s1: float, l_r: float, hip_span: float, pitch_change: float, theta_s2_max: float, hip_height: float = 0.0
) -> float:
    """theta_s^(2) from (11): the support angle of a leg rolling on the next plane.

    Solves  b(l_x(theta_s2)) = l_x(theta_s1)  with b from (10) and l_x from (2): the rear hip,
    rolling theta_s1 on plane 1, and the front hip, rolling theta_s2 on plane 2, keep the rigid
    body's hip span L. With equal planes (pitch_change = 0) the solution is theta_s1 exactly.
    The root is searched in (0, theta_s2_max]; when the rear travel needs more than theta_s2_max
    (or more than the span allows) the result is clamped to that bound.

    At a convex edge (pitch_change in (-pi, 0), beyond the paper) b is ``rear_hip_travel`` with
    ``hip_height`` (``_convex_support_angle``); 0 keeps the hips on the planes, the mirror image
    of the concave edge. At a concave edge hip_height does not enter.
    """
    if pitch_change < 0.0:
        return _convex_support_angle(theta_s1, l_r, hip_span, pitch_change, theta_s2_max, hip_height)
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


def _convex_support_angle(
    theta_s1: float, l_r: float, hip_span: float, pitch_change: float, theta_s2_max: float, hip_height: float
) -> float:
    """theta_s^(2) of (11) at a convex edge: the smallest root of b(l_x(theta_s2)) = l_x(theta_s1) in
    (0, theta_s2_max], b from ``rear_hip_travel`` with ``hip_height``, clamped like the concave one.

    For -pi/2 <= pitch_change < 0 b rises with a (dx/da = cos >= 0, the drop h - y grows), so
    the root is unique; over a sharper edge the front hip turns back and b may fall, and the
    first root on a grid of 32 support angles is refined.
    """
    target, _ = hip_displacement(theta_s1, l_r)
    upper = theta_s2_max

    def drop(theta_s2: float) -> float:
        return hip_height - convex_hip_path(hip_displacement(theta_s2, l_r)[0], hip_height, pitch_change)[1]

    # the drop grows with the front travel and must stay below L for b to be defined
    while drop(upper) > hip_span:
        upper *= 0.99

    def residual(theta_s2: float) -> float:
        return rear_hip_travel(hip_displacement(theta_s2, l_r)[0], hip_span, pitch_change, hip_height) - target

    lower = 1e-9
    if pitch_change < -0.5 * math.pi:
        grid = [upper * (k + 1) / 32 for k in range(32)]
        first = next((t for t in grid if residual(t) >= 0.0), None)
        if first is None:
            return upper
        lower, upper = max(lower, first - upper / 32), first
    if residual(upper) < 0.0:
        return upper
    return float(brentq(residual, lower, upper, xtol=1e-12))


def edge_reach(hip_height: float, reach: float, pitch_change: float) -> tuple[float, float]:
    """(x_first, x_last): where along plane 1, from a convex edge, the front hip may stand for its
    leg's tip, swinging down from the front, to meet plane 2 before plane 1 (beyond the paper).

    The body is level on plane 1, the hip h = ``hip_height`` above it, x > 0 past the edge. The
    tip turns on the circle of radius r = ``reach`` (``Params.leg_reach``, 2 l_r + r_c) about
    the hip, at phi = q - pi in the direction (-sin phi, -cos phi) (x forward, y along plane
    1's normal; q = pi points straight down at plane 1), coming down from the front as phi rises
    toward 0. It crosses plane 1's line at x + w and x - w, w = sqrt(r^2 - h^2): for
    x > -w it crosses beyond the edge and, below plane 1's line, meets plane 2's face while the
    circle holds the edge (|x| < w), or while plane 2's face comes within r of the hip, which
    takes delta = -pitch_change <= alpha = arccos(h / r)::

        x_first = -w
        x_last  = (r - h cos delta) / sin delta   (delta <= alpha),   w   (delta > alpha)

    At h = r (the ride height at q = pi) both are 0: the tip meets plane 2 only on the edge.
    The arc, which leads the tip, meets plane 1 sooner when h < r (docs/equations.md).
    Raises ValueError for h outside (0, r] or pitch_change outside (-pi, 0).
    """
    if not -math.pi < pitch_change < 0.0:
        raise ValueError(f"pitch change {pitch_change:.4g} rad is not a convex edge's, in (-pi, 0)")
    if not 0.0 < hip_height <= reach:
        raise ValueError(f"hip height {hip_height:.4g} m is outside (0, reach = {reach:.4g} m]")
    delta = -pitch_change
    w = math.sqrt(reach**2 - hip_height**2)
    if delta <= math.acos(hip_height / reach):
        return -w, (reach - hip_height * math.cos(delta)) / math.sin(delta)
    return -w, w


def edge_touch(x: float, hip_height: float, reach: float, pitch_change: float) -> tuple[float, float]:
    """(q, s): the hip angle at which the tip first meets plane 2, and how far down plane 2 from
    the edge it meets it, the hip at x along plane 1 from the edge (``edge_reach``'s frame).

    Plane 2's outward normal is n2 = (sin delta, cos delta), delta = -pitch_change; the hip's
    height above plane 2's line is d = x sin delta + h cos delta, and the tip, at
    P + r (-sin phi, -cos phi), reaches the line first at

        phi = delta - arccos(d / r),   q = pi + phi.

    q < pi: the tip points forward of straight down at plane 1. Raises ValueError when x lies
    outside ``edge_reach``'s interval.
    """
    first, last = edge_reach(hip_height, reach, pitch_change)
    if not first <= x <= last:
        raise ValueError(f"hip at {x:.4g} m from the edge: its tip meets plane 2 only within [{first:.4g}, {last:.4g}] m")
    delta = -pitch_change
    height = x * math.sin(delta) + hip_height * math.cos(delta)
    phi = delta - math.acos(max(-1.0, min(1.0, height / reach)))
    tip_x, tip_y = x - reach * math.sin(phi), hip_height - reach * math.cos(phi)
    return math.pi + phi, max(0.0, tip_x * math.cos(delta) - tip_y * math.sin(delta))
