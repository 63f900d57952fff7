"""The mode switcher's logic: c1 and c2 of (21), and which plane each leg stands on.

State machine over the planes of a scenario (pitches theta_bar^(0..n-1), each rising or falling
from the one before: huhr_core.terrain):

    CLIMB on plane k --c1--> TRANSITION from k to k+1 --c2--> CLIMB on plane k+1
    CLIMB on plane k --take-off time--> SWIM toward plane j --c1, c2 held--> CLIMB on plane j

Swimming (beyond the paper, its Fig. 2 "cruising"; huhr_core.swim): at the scenario's take-off
time the switcher leaves plane k for plane j in mode SWIM. In SWIM, c1 is (21) on the landing
distance, d <= ``swim.land_distance`` (latched: the landing has begun), and c2 is (21) with
vartheta = ``swim.press_pitch_tolerance``; once c2 has held for ``swim.press_settle`` s after c1
the body lies pressed on plane j, and the switcher climbs it.

c1 is (21) on the forward range d when a range sensor is present and ``switching.use_range`` is
1, else the pitch-rise detector of Sec. IV (huhr_core.switching.PitchChangeDetector). During the transition the legs move to the
next plane front first (Fig. 8): the front legs at c1, the middle and rear legs once the body
has pitched the fractions ``switching.middle_legs_at`` and ``switching.rear_legs_at`` of the way
to the new plane (the rear legs at c2 at the latest), up or down. The body's pitch, not ground
truth, decides. At a convex edge (the pitch falls) c1 is the detector watching for a fall, with or
without a range sensor (huhr_core.switching).

c1, c2 and the detector are sized to each plane's change in pitch (huhr_core.switching): c1
compares the distance to the line where the planes meet, worked out from d, the body's pitch on
its plane and the ride height, with a threshold that is D for a wall; c2's vartheta and the
detector's rise shrink for a small change. At 90 degrees all three are (21) as printed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from huhr_core.geometry import FRONT_LEGS, N_LEGS
from huhr_core.params import Params
from huhr_core.switching import (
    PitchChangeDetector,
    c1,
    c1_crease_threshold,
    c1_from_range,
    c2,
    c2_threshold,
    crease_distance,
    pitch_rise_threshold,
)

CLIMB = 0
TRANSITION = 1
SWIM = 2
"""GaitMode.SWIM: on the thrusters alone, legs stowed, toward plane wall_index (huhr_core.swim)."""
MIDDLE_LEGS = (2, 3)
REAR_LEGS = (4, 5)
PITCH_MATCH = 1e-9
"""rad: a plane pitch read back (a GaitMode, a resume file) must equal the scenario's to this."""


@dataclass(frozen=True)
class Decision:
    """One threshold decision of an update: its input, the threshold, and what the input is."""

    what: str
    value: float
    threshold: float


@dataclass(frozen=True)
class Decisions:
    """The inputs and thresholds of the decisions of the last :meth:`ModeSwitcher.update`, for
    measuring how close a run comes to their edges (huhr_eval.edges). ``legs``: the pitch
    levels at which the middle and rear legs take the next plane, when the transition branch ran."""

    c1: Decision
    c2: Decision
    legs: tuple[Decision, Decision] | None


@dataclass(frozen=True)
class ModeOutput:
    """One step of the switcher: the GaitMode contents."""

    t: float
    mode: int
    wall_index: int
    wall_pitch: float
    leg_wall_pitch: NDArray[np.float64]
    c1: bool
    c2: bool
    from_pitch: float

    @property
    def past_vertical(self) -> bool:
        """A plane of pitch beyond 90 degrees is in play: the attitude's pitch may run on past 90
        (huhr_core.attitude.attitude_from_matrix)."""
        return max(self.wall_pitch, self.from_pitch) > 0.5 * math.pi

    def reference_pitch(self, body_pitch: float) -> float:
        """The plane the heading and roll are measured in: the current plane, or in a transition
        whichever of the two planes lies nearer to the body's pitch. The heading in a plane is
        singular only 90 degrees away from it, so this choice never comes within 45 degrees."""
        if self.mode != TRANSITION:
            return self.wall_pitch
        if abs(body_pitch - self.wall_pitch) < abs(body_pitch - self.from_pitch):
            return self.wall_pitch
        return self.from_pitch


class ModeSwitcher:
    """c1/c2 switching over a sequence of planes."""

    def __init__(self, params: Params, plane_pitches: Sequence[float], swim: tuple[float, int] | None = None) -> None:
        """``swim``: (take-off time, target plane) of a swim (huhr_core.scenario.Scenario.swim), or None."""
        if not plane_pitches:
            raise ValueError("at least one plane is needed")
        self.params = params
        self.pitches = tuple(float(p) for p in plane_pitches)
        if swim is not None and not 0 <= swim[1] < len(self.pitches):
            raise ValueError(f"swim target plane {swim[1]} does not fit {len(self.pitches)} planes")
        self.swim = swim
        self.swum = False
        """The swim has begun (it happens once)."""
        self.landing = False
        """In SWIM: c1 has come (the landing has begun)."""
        self.settled_since: float | None = None
        """In SWIM: since when c2 has held."""
        self.k = 0
        self.mode = CLIMB
        self.legs = np.full(N_LEGS, self.pitches[0])
        self.last: Decisions | None = None
        """The inputs and thresholds of the last update's decisions."""
        self.set_params(params)
        self.detector = self._detector()
        self.watch_from = -math.inf
        """s: the detector takes samples from this time on (``switching.settle_time`` after the last c2)."""

    @property
    def past_vertical(self) -> bool:
        """The plane it is on, or the one it goes to next (or swims to), has a pitch beyond 90
        degrees: the pitch it is fed may run on past 90 (huhr_core.attitude.attitude_from_matrix)."""
        ahead = [self.pitches[self.k]]
        if self.k + 1 < len(self.pitches):
            ahead.append(self.pitches[self.k + 1])
        if self.swim is not None:
            ahead.append(self.pitches[self.swim[1]])
        return max(ahead) > 0.5 * math.pi

    def set_params(self, params: Params) -> None:
        """Take new parameters: the per-plane thresholds are sized again; the pitch-rise detector
        keeps its samples and takes the new rise and window."""
        self.params = params
        s = params.switching
        changes = [b - a for a, b in zip(self.pitches, self.pitches[1:])] or [0.0]
        self._change = tuple(changes)
        """rad: Delta of plane k to k+1, for each k that has a next plane."""
        self._c1_threshold = tuple(c1_crease_threshold(s.distance_threshold, c, params.leg_reach) for c in changes)
        self._c2_threshold = tuple(c2_threshold(s.pitch_threshold, c, s.rear_legs_at) for c in changes)
        self._rise = tuple(pitch_rise_threshold(s.pitch_rise, c, s.pitch_rise_fraction) if c != 0 else s.pitch_rise for c in changes)
        if hasattr(self, "detector"):
            self.detector.rise = self._rise[min(self.k, len(self._rise) - 1)]
            self.detector.window = s.pitch_rise_window

    def _detector(self) -> PitchChangeDetector:
        """A fresh pitch-change detector for the edge ahead of plane k: watching for a rise at a
        concave edge, a fall at a convex one."""
        step = min(self.k, len(self._change) - 1)
        sign = -1 if self._change[step] < 0 else 1
        return PitchChangeDetector(self._rise[step], self.params.switching.pitch_rise_window, sign)

    def resume(self, mode: int, wall_index: int, leg_wall_pitch: Sequence[float]) -> None:
        """Start from a saved state (the last GaitMode before a restart): the plane being climbed,
        or the transition toward ``wall_index``, and each leg's plane. The pitch-rise detector
        starts empty (it refills within ``switching.pitch_rise_window``). ValueError when the
        state does not fit this switcher's planes."""
        if mode == SWIM:
            if self.swim is None or int(wall_index) != self.swim[1]:
                raise ValueError(f"mode SWIM toward plane {wall_index} does not fit this scenario's swim {self.swim}")
            self.mode, self.swum, self.landing, self.settled_since = SWIM, True, False, None
            self.legs = np.full(N_LEGS, self.pitches[self.swim[1]])
            return
        k = int(wall_index) - (1 if mode == TRANSITION else 0)
        if mode not in (CLIMB, TRANSITION) or not 0 <= k < len(self.pitches) or (mode == TRANSITION and k + 1 >= len(self.pitches)):
            raise ValueError(f"mode {mode} on plane {wall_index} does not fit {len(self.pitches)} planes")
        legs = np.asarray(leg_wall_pitch, dtype=float)
        if legs.shape != (N_LEGS,) or not all(any(abs(x - p) <= PITCH_MATCH for p in self.pitches) for x in legs):
            raise ValueError(f"leg_wall_pitch {legs.tolist()} must be 6 of the planes' pitches {self.pitches}")
        self.k, self.mode, self.legs = k, int(mode), legs.copy()
        self.detector = self._detector()

    def update(self, t: float, pitch: float, distance: float | None) -> ModeOutput:
        """Advance with the body pitch theta and the range d (None: no range sensor; with
        ``switching.use_range`` 0 the range is not used)."""
        s = self.params.switching
        if self.swim is not None and (self.mode == SWIM or (not self.swum and t >= self.swim[0])):
            return self._swim(t, pitch, distance)
        if not s.use_range:
            distance = None
        rising = self.detector.update(t, pitch) if math.isfinite(pitch) and t >= self.watch_from else False
        has_next = self.k + 1 < len(self.pitches)
        step = min(self.k, len(self._change) - 1)  # on the last plane: its own thresholds, unused
        if distance is None or (has_next and self._change[step] < 0):  # no range, or a convex edge: the ray sees nothing
            sig1 = rising
            d1 = Decision("pitch rise" if self.detector.sign > 0 else "pitch fall", self.detector.excess + self.detector.rise,
                          self.detector.rise)
        elif has_next:
            relative = pitch - self.pitches[self.k]  # epsilon: the nose above plane k
            sig1 = c1_from_range(distance, self._change[step], relative, self.params.ride_height, self._c1_threshold[step])
            d1 = Decision("crease distance s", crease_distance(distance, self._change[step], relative, self.params.ride_height),
                          self._c1_threshold[step])
        else:  # no plane ahead: (21) as printed, reported only
            sig1 = c1(distance, s.distance_threshold)
            d1 = Decision("range d", distance, s.distance_threshold)
        target = self.pitches[self.k + 1] if has_next else self.pitches[self.k]
        vartheta = self._c2_threshold[step] if has_next else s.pitch_threshold
        sig2 = c2(pitch, target, vartheta)
        legs = None
        if self.mode == CLIMB and has_next and sig1:
            self.mode = TRANSITION
            self.legs[list(FRONT_LEGS)] = target
        if self.mode == TRANSITION:
            start = self.pitches[self.k]
            middle, rear = start + s.middle_legs_at * (target - start), start + s.rear_legs_at * (target - start)
            legs = (Decision("pitch", pitch, middle), Decision("pitch", pitch, rear))
            up = target > start  # up to a concave edge's plane, or down to a convex one's
            if (pitch >= middle) if up else (pitch <= middle):
                self.legs[list(MIDDLE_LEGS)] = target
            if (pitch >= rear) if up else (pitch <= rear):
                self.legs[list(REAR_LEGS)] = target
            if sig2:
                self.k += 1
                self.mode = CLIMB
                self.legs[:] = target
                self.detector = self._detector()
                self.watch_from = t + s.settle_time  # the body settles on the plane first
        wall = self.k + 1 if self.mode == TRANSITION else self.k
        self.last = Decisions(d1, Decision("|theta - theta_bar|", abs(pitch - target), vartheta), legs)
        return ModeOutput(
            t=t,
            mode=self.mode,
            wall_index=wall,
            wall_pitch=self.pitches[wall],
            leg_wall_pitch=self.legs.copy(),
            c1=bool(sig1),
            c2=bool(sig2),
            from_pitch=self.pitches[self.k],
        )

    def _swim(self, t: float, pitch: float, distance: float | None) -> ModeOutput:
        """One step in SWIM (module docstring): take off, land, and climb plane j once pressed."""
        assert self.swim is not None
        sw = self.params.swim
        j = self.swim[1]
        if self.mode != SWIM:
            self.mode, self.swum, self.landing, self.settled_since = SWIM, True, False, None
            self.legs[:] = self.pitches[j]
        target = self.pitches[j]
        d = math.inf if distance is None else distance
        sig1 = self.landing or (math.isfinite(d) and 0.0 <= d <= sw.land_distance)
        self.landing = sig1
        sig2 = c2(pitch, target, sw.press_pitch_tolerance)
        if not (sig1 and sig2):
            self.settled_since = None
        elif self.settled_since is None:
            self.settled_since = t
        self.last = Decisions(Decision("range d", d, sw.land_distance),
                              Decision("|theta - theta_bar|", abs(pitch - target), sw.press_pitch_tolerance), None)
        if self.settled_since is not None and t - self.settled_since >= sw.press_settle:
            self.k, self.mode = j, CLIMB
            self.detector = self._detector()
        # from_pitch: the target plane's too (GaitMode does not carry the plane taken off from: the swim is level)
        return ModeOutput(t=t, mode=self.mode, wall_index=j, wall_pitch=target, leg_wall_pitch=self.legs.copy(),
                          c1=bool(sig1), c2=bool(sig2), from_pitch=target)
