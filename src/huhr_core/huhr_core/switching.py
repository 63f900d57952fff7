"""The switch signals c1 and c2 of (21), and the pitch-change fallback of Sec. IV.

(21):  c1 = 1 if d <= D   (start the transition),
       c2 = 1 if |theta - theta_bar^(k)| <= vartheta   (end it: the body lies on plane k).

The experiment had no range sensor and detected the wall by a sudden change of pitch (Sec. IV).
``PitchChangeDetector`` is that fallback: it raises c1 when the body pitch has risen by more than
a threshold above its running floor level within a time window.

Sized to the change in pitch Delta = theta_bar^(k+1) - theta_bar^(k) (beyond the paper, which has
one vertical wall; docs/decisions.md):

- c1 on the range: the range ray runs along body +x from the centre of mass, at the ride height h
  above plane k, so it meets a plane rising by Delta no nearer than h cot Delta beyond the line
  where the planes meet (0.69 m at 15 degrees). ``crease_distance`` turns d into the distance s
  along plane k from the centre of mass to that line, and c1 is s <= ``c1_crease_threshold``:
  D less the part of the legs' reach r that a shallower plane does not need (the front legs meet
  a plane rising by Delta with their hips r tan(Delta/2) before the line). At 90 degrees both are
  (21) as printed: s = d cos(epsilon) and the threshold is D.
- c2: vartheta, but at most (1 - ``switching.rear_legs_at``) Delta, so that a small change ends
  the transition no earlier than the rear legs take the new plane.
- the pitch-rise detector: ``switching.pitch_rise``, but at most ``switching.pitch_rise_fraction``
  |Delta|.

At a convex edge (Delta < 0: over the top of a wall, down a ramp) a forward range sees nothing
(the next plane falls away below the ray), so c1 is the pitch-change detector watching for a fall:
the front legs step past the edge and lose the plane, and the pressing thrust tips the body over
it. c2 is (21) as at a concave edge (beyond the paper; docs/terrain.md, "Convex edges").
"""

from __future__ import annotations

import math
from collections import deque


def c1(distance: float, threshold: float) -> bool:
    """c1 of (21): true when the forward range d to the next plane is at most D.

    A non-finite or negative range (no echo, sensor fault) never starts a transition.
    """
    return math.isfinite(distance) and 0.0 <= distance <= threshold


def crease_distance(distance: float, pitch_change: float, relative_pitch: float, height: float) -> float:
    """s: the distance along plane k from the centre of mass to the line where plane k+1 starts.

    ``distance`` is the range d along body +x, ``pitch_change`` Delta (0, pi), ``relative_pitch``
    epsilon = theta - theta_bar^(k) (the body's nose above plane k) and ``height`` the ride height
    h. The ray (d cos epsilon, h + d sin epsilon) lies on plane k+1:
    s = (d sin(Delta - epsilon) - h cos Delta) / sin Delta. NaN for a non-finite or negative d.
    """
    if not (math.isfinite(distance) and distance >= 0.0):
        return math.nan
    return (distance * math.sin(pitch_change - relative_pitch) - height * math.cos(pitch_change)) / math.sin(pitch_change)


def c1_crease_threshold(distance_threshold: float, pitch_change: float, reach: float) -> float:
    """The crease distance at which c1 fires: D - r (1 - tan(Delta/2)), r the legs' reach.

    A front leg's reach, a disc of radius r about a hip r above plane k, touches a plane rising
    by Delta when the hip is r tan(Delta/2) before the line where the planes meet: r for a wall,
    where (21)'s D applies as printed, and less for a shallower plane, by as much as the threshold
    comes down. The transition thus starts the same lead D - (hip_x + r) before the front legs
    meet any plane.
    """
    return distance_threshold - reach * (1.0 - math.tan(0.5 * pitch_change))


def c1_from_range(distance: float, pitch_change: float, relative_pitch: float, height: float, threshold: float) -> bool:
    """c1 of (21) on the crease distance: s <= ``threshold`` (``c1_crease_threshold``). A
    non-finite or negative range (no echo, sensor fault) never starts a transition."""
    s = crease_distance(distance, pitch_change, relative_pitch, height)
    return math.isfinite(s) and s <= threshold


def c2_threshold(pitch_threshold: float, pitch_change: float, rear_legs_at: float) -> float:
    """vartheta for a change in pitch Delta: at most (1 - rear_legs_at) |Delta|, so that c2 comes no
    earlier than the rear legs' plane change (vartheta itself once |Delta| >= vartheta / (1 - rear_legs_at))."""
    return min(pitch_threshold, (1.0 - rear_legs_at) * abs(pitch_change))


def pitch_rise_threshold(pitch_rise: float, pitch_change: float, fraction: float) -> float:
    """The pitch-change detector's threshold for a change in pitch Delta (either sign): min(pitch_rise, fraction |Delta|)."""
    return min(pitch_rise, fraction * abs(pitch_change))


def c2(theta: float, wall_pitch: float, threshold: float) -> bool:
    """c2 of (21): true when |theta - theta_bar^(k)| <= vartheta."""
    return math.isfinite(theta) and abs(theta - wall_pitch) <= threshold


class PitchChangeDetector:
    """c1 without a range sensor: a pitch rise of more than ``rise`` rad within ``window`` s.

    Feed it (time, pitch) samples in time order; it answers whether the rise happened, measured
    against the lowest pitch seen within the window. With ``sign`` -1 it watches for a fall of the
    pitch instead, against the highest (a convex edge: the front legs lose the plane and the body
    tips over the edge; beyond the paper).
    """

    def __init__(self, rise: float, window: float, sign: int = 1) -> None:
        if not rise > 0 or not window > 0:
            raise ValueError(f"rise and window must be > 0, got {rise}, {window}")
        if sign not in (1, -1):
            raise ValueError(f"sign must be +1 or -1, got {sign}")
        self.rise = rise
        self.window = window
        self.sign = sign
        self._samples: deque[tuple[float, float]] = deque()
        self.excess = -math.inf
        """rad: the last sample's rise above the window's lowest pitch, less ``rise`` (c1 when > 0)."""

    def update(self, t: float, pitch: float) -> bool:
        """Add a sample; return c1."""
        if not (math.isfinite(t) and math.isfinite(pitch)):
            return False
        pitch *= self.sign
        if self._samples and t < self._samples[-1][0]:
            raise ValueError(f"samples must come in time order, got {t} after {self._samples[-1][0]}")
        self._samples.append((t, pitch))
        while self._samples and self._samples[0][0] < t - self.window:
            self._samples.popleft()
        low = min(p for _, p in self._samples)
        self.excess = pitch - low - self.rise
        return pitch - low > self.rise
