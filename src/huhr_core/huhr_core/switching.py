"""The switch signals c1 and c2 of (21), and the pitch-change fallback of Sec. IV.

(21):  c1 = 1 if d <= D   (start the transition),
       c2 = 1 if |theta - theta_bar^(k)| <= vartheta   (end it: the body lies on plane k).

The experiment had no range sensor and detected the wall by a sudden change of pitch (Sec. IV).
``PitchChangeDetector`` is that fallback: it raises c1 when the body pitch has risen by more than
a threshold above its running floor level within a time window.
"""

from __future__ import annotations

import math
from collections import deque


def c1(distance: float, threshold: float) -> bool:
    """c1 of (21): true when the forward range d to the next plane is at most D.

    A non-finite or negative range (no echo, sensor fault) never starts a transition.
    """
    return math.isfinite(distance) and 0.0 <= distance <= threshold


def c2(theta: float, wall_pitch: float, threshold: float) -> bool:
    """c2 of (21): true when |theta - theta_bar^(k)| <= vartheta."""
    return math.isfinite(theta) and abs(theta - wall_pitch) <= threshold


class PitchChangeDetector:
    """c1 without a range sensor: a pitch rise of more than ``rise`` rad within ``window`` s.

    Feed it (time, pitch) samples in time order; it answers whether the rise happened, measured
    against the lowest pitch seen within the window.
    """

    def __init__(self, rise: float, window: float) -> None:
        if not rise > 0 or not window > 0:
            raise ValueError(f"rise and window must be > 0, got {rise}, {window}")
        self.rise = rise
        self.window = window
        self._samples: deque[tuple[float, float]] = deque()
        self.excess = -math.inf
        """rad: the last sample's rise above the window's lowest pitch, less ``rise`` (c1 when > 0)."""

    def update(self, t: float, pitch: float) -> bool:
        """Add a sample; return c1."""
        if not (math.isfinite(t) and math.isfinite(pitch)):
            return False
        if self._samples and t < self._samples[-1][0]:
            raise ValueError(f"samples must come in time order, got {t} after {self._samples[-1][0]}")
        self._samples.append((t, pitch))
        while self._samples and self._samples[0][0] < t - self.window:
            self._samples.popleft()
        low = min(p for _, p in self._samples)
        self.excess = pitch - low - self.rise
        return pitch - low > self.rise
