"""The mode switcher's logic: c1 and c2 of (21), and which plane each leg stands on.

State machine over the planes of a scenario (pitches theta_bar^(0..n-1), increasing):

    CLIMB on plane k --c1--> TRANSITION from k to k+1 --c2--> CLIMB on plane k+1

c1 is (21) on the forward range d when a range sensor is present and ``switching.use_range`` is
1, else the pitch-rise detector of Sec. IV (huhr_core.switching.PitchChangeDetector). During the transition the legs move to the
next plane front first (Fig. 8): the front legs at c1, the middle and rear legs once the body
has pitched the fractions ``switching.middle_legs_at`` and ``switching.rear_legs_at`` of the way
to the new plane (the rear legs at c2 at the latest). The body's pitch, not ground truth, decides.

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

    def __init__(self, params: Params, plane_pitches: Sequence[float]) -> None:
        if not plane_pitches:
            raise ValueError("at least one plane is needed")
        self.params = params
        self.pitches = tuple(float(p) for p in plane_pitches)
        self.k = 0
        self.mode = CLIMB
        self.legs = np.full(N_LEGS, self.pitches[0])
        self.last: Decisions | None = None
        """The inputs and thresholds of the last update's decisions."""
        self.set_params(params)
        self.detector = PitchChangeDetector(self._rise[0], params.switching.pitch_rise_window)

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
        self._rise = tuple(pitch_rise_threshold(s.pitch_rise, c, s.pitch_rise_fraction) if c > 0 else s.pitch_rise for c in changes)
        if hasattr(self, "detector"):
            self.detector.rise = self._rise[min(self.k, len(self._rise) - 1)]
            self.detector.window = s.pitch_rise_window

    def resume(self, mode: int, wall_index: int, leg_wall_pitch: Sequence[float]) -> None:
        """Start from a saved state (the last GaitMode before a restart): the plane being climbed,
        or the transition toward ``wall_index``, and each leg's plane. The pitch-rise detector
        starts empty (it refills within ``switching.pitch_rise_window``). ValueError when the
        state does not fit this switcher's planes."""
        k = int(wall_index) - (1 if mode == TRANSITION else 0)
        if mode not in (CLIMB, TRANSITION) or not 0 <= k < len(self.pitches) or (mode == TRANSITION and k + 1 >= len(self.pitches)):
            raise ValueError(f"mode {mode} on plane {wall_index} does not fit {len(self.pitches)} planes")
        legs = np.asarray(leg_wall_pitch, dtype=float)
        if legs.shape != (N_LEGS,) or not all(any(abs(x - p) <= PITCH_MATCH for p in self.pitches) for x in legs):
            raise ValueError(f"leg_wall_pitch {legs.tolist()} must be 6 of the planes' pitches {self.pitches}")
        self.k, self.mode, self.legs = k, int(mode), legs.copy()
        self.detector = PitchChangeDetector(self._rise[min(k, len(self._rise) - 1)], self.params.switching.pitch_rise_window)

    def update(self, t: float, pitch: float, distance: float | None) -> ModeOutput:
        """Advance with the body pitch theta and the range d (None: no range sensor; with
        ``switching.use_range`` 0 the range is not used)."""
        s = self.params.switching
        if not s.use_range:
            distance = None
        rising = self.detector.update(t, pitch) if math.isfinite(pitch) else False
        has_next = self.k + 1 < len(self.pitches)
        step = min(self.k, len(self._change) - 1)  # on the last plane: its own thresholds, unused
        if distance is None:
            sig1 = rising
            d1 = Decision("pitch rise", self.detector.excess + self.detector.rise, self.detector.rise)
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
            legs = (Decision("pitch", pitch, start + s.middle_legs_at * (target - start)),
                    Decision("pitch", pitch, start + s.rear_legs_at * (target - start)))
            if pitch >= start + s.middle_legs_at * (target - start):
                self.legs[list(MIDDLE_LEGS)] = target
            if pitch >= start + s.rear_legs_at * (target - start):
                self.legs[list(REAR_LEGS)] = target
            if sig2:
                self.k += 1
                self.mode = CLIMB
                self.legs[:] = target
                self.detector = PitchChangeDetector(self._rise[min(self.k, len(self._rise) - 1)], s.pitch_rise_window)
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
