"""How close a recorded run comes to the edges of the controller's discrete decisions.

A discrete decision (a leg's stance flag, c1 and c2 of (21), the pitch-rise detector of Sec. IV,
the middle and rear legs moving to the next plane, a thruster at its limit) compares a computed
number with a threshold. Where the number lies within rounding noise of the threshold (1e-15 of
it), another CPU can decide the other way, and everything after that step follows the other
branch. This module measures, from the bag alone, the *margin* of every decision at every step:
the distance of its input from its threshold.

- ``stance[i]``, ``cycle[i]`` (cpg_state): a_i of (6) is v_i <= 0, so the margin is |v_i|;
- ``c1`` with a range sensor: the distance to the line where the planes meet, worked out from the
  range d and the pitch, against its threshold (huhr_core.switching.c1_from_range); on the last
  plane the recorded d against D (its bits are the same anywhere: the margin is reported but
  cannot be crossed by rounding); without a range sensor, the pitch rise of
  huhr_core.switching.PitchChangeDetector against its rise;
- ``c2``: | |theta - theta_bar| - vartheta_k | (21), vartheta_k sized to the change in pitch;
- ``leg_wall_pitch`` of the middle and rear legs in a transition: the body pitch against
  ``switching.middle_legs_at`` and ``rear_legs_at`` of the way to the next plane (huhr_core.mode);
- ``saturated[j]`` (thrust): | |T_j| - limit (1 - 1e-9) | (huhr_core.allocation).

The mode switcher's decisions are recomputed with huhr_core's ModeSwitcher on the bag's IMU and
range, as the node computes them, and read from its record of each decision's input and
threshold (``ModeSwitcher.last``), so the margins follow the rules wherever they change.
``huhr golden list`` prints the closest edge of each golden bag; ``huhr replay`` names the
decision behind the first discrete field that flips, with its margin, so that a flip by noise is
told from a change of behaviour.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from huhr_bag.reader import RunBag, decode
from huhr_core.attitude import body_attitude
from huhr_core.geometry import FRONT_LEGS
from huhr_core.mode import MIDDLE_LEGS, REAR_LEGS, ModeSwitcher
from huhr_core.params import Params
from huhr_ros import msgs

NOISE = 1e-9
"""A margin below this is within reach of rounding on another CPU (the drift between CPUs is
below 1e-12; huhr_eval.compare): a flip there is machine noise, not a change of behaviour."""
SATURATION = 1.0 - 1e-9
"""huhr_core.allocation.Allocator: a thruster counts as saturated at |T| >= limit (1 - 1e-9)."""


@dataclass(frozen=True)
class Edge:
    """One decision at one step: how far its input was from the threshold."""

    decision: str
    """What decides, in words: ``leg 3's stance flag``."""
    t_ns: int
    value: float
    """The decision's input: v_i, |theta - theta_bar|, d, ..."""
    threshold: float
    detail: str
    """The input and the threshold in words: ``v_3 = -3e-15, threshold 0``."""
    computed: bool = True
    """False when the input is a recorded sensor value (its bits are the same on any CPU)."""

    @property
    def margin(self) -> float:
        return abs(self.value - self.threshold)

    def text(self) -> str:
        where = f"{self.decision} at t = {self.t_ns / 1e9:.2f} s: {self.detail}, {self.margin:.3g} from its threshold"
        return where if self.computed else where + " (a recorded input: the same on any CPU)"


@dataclass
class _Step:
    c1: Edge | None = None
    c2: Edge | None = None
    legs: dict[int, Edge] | None = None


class Edges:
    """The margins of the decisions of one recorded run (``params``, ``pitches``: the replay's)."""

    def __init__(self, run: RunBag, params: Params, pitches: tuple[float, ...], use_range: bool = True) -> None:
        self.run = run
        self.params = params
        self.pitches = pitches
        self.use_range = use_range and bool(run.stepped.get("wall_distance"))
        self._mode: dict[int, _Step] = self._mode_margins()

    def _decode(self, topic: str, stamp: int) -> Any:
        data = self.run.stepped.get(topic, {}).get(stamp)
        return None if data is None else decode(self.run, topic, data)

    def _mode_margins(self) -> dict[int, _Step]:
        """The mode switcher run on the bag's IMU and range, as the node runs it, with the margin
        of c1, c2 and the legs' plane at each step that has an IMU sample (ModeSwitcher.last: the
        inputs and thresholds of its decisions)."""
        switcher = ModeSwitcher(self.params, self.pitches)
        out: dict[int, _Step] = {}
        for stamp in self.run.steps:
            imu = self._decode("imu", stamp)
            quat = None if imu is None else msgs.imu_orientation(imu)[0]
            if quat is None:
                continue  # a dropout tick or a rejected sample: the node holds its last output
            pitch = body_attitude(quat, 0.0, past_vertical=switcher.past_vertical).pitch  # as the mode switcher node
            d = None
            if self.use_range:
                r = self._decode("wall_distance", stamp)
                d = None if r is None else msgs.range_distance(r)[0]
            switcher.update(stamp / 1e9, pitch, d)
            last = switcher.last
            assert last is not None
            step = _Step()
            c1 = last.c1
            name = "c1 (the pitch-rise detector of Sec. IV)" if d is None else "c1 of (21)"
            step.c1 = Edge(name, stamp, c1.value, c1.threshold, f"{c1.what} = {c1.value:.17g}, threshold {c1.threshold:.17g}",
                           computed=c1.what != "range d")
            c2 = last.c2
            step.c2 = Edge("c2 of (21)", stamp, c2.value, c2.threshold,
                           f"{c2.what} = {c2.value:.17g} rad, vartheta = {c2.threshold:.17g} rad")
            if last.legs is not None:
                step.legs = {}
                for legs, e in zip((MIDDLE_LEGS, REAR_LEGS), last.legs):
                    for leg in legs:
                        step.legs[leg] = Edge(f"leg {leg + 1}'s plane", stamp, e.value, e.threshold,
                                              f"theta = {e.value:.17g} rad against {e.threshold:.17g} rad")
            out[stamp] = step
        return out

    # --- one decision at one step ---

    def stance(self, stamp: int, leg: int) -> Edge | None:
        msg = self._decode("cpg_state", stamp)
        if msg is None:
            return None
        v = float(msg.v[leg])
        return Edge(f"leg {leg + 1}'s stance flag", stamp, v, 0.0, f"v_{leg + 1} = {v:.3g}, threshold 0")

    def saturation(self, stamp: int, thruster: int) -> Edge | None:
        msg = self._decode("thrust", stamp)
        if msg is None:
            return None
        level = self.params.thrusters.limit * SATURATION
        t = float(msg.thrust[thruster])
        return Edge(f"thruster {thruster + 1}'s saturated flag", stamp, abs(t), level,
                    f"T_{thruster + 1} = {t:.17g} N against the limit {level:.17g} N")

    def mode_edge(self, stamp: int, which: str, leg: int | None = None) -> Edge | None:
        """``which``: c1, c2, legs (``leg``'s plane), or mode (the nearer of c1 and c2)."""
        step = self._mode.get(stamp)
        if step is None:
            return None
        if which == "legs":
            if leg in FRONT_LEGS or not step.legs or leg not in step.legs:
                return min((e for e in (step.c1, step.c2) if e is not None), key=lambda e: e.margin, default=None)
            return step.legs[leg]
        if which == "mode":
            return min((e for e in (step.c1, step.c2) if e is not None), key=lambda e: e.margin, default=None)
        return step.c1 if which == "c1" else step.c2

    def for_field(self, topic: str, name: str, index: int | None, stamp: int) -> Edge | None:
        """The decision behind a discrete field (``cpg_state``, ``stance``, leg 2, t) at a stamp."""
        i = 0 if index is None else index
        if topic == "cpg_state" and name in ("stance", "cycle"):
            return self.stance(stamp, i)
        if topic == "thrust" and name == "saturated":
            return self.saturation(stamp, i)
        if topic == "gait_mode" and name in ("c1", "c2"):
            return self.mode_edge(stamp, name)
        if topic == "gait_mode" and name in ("mode", "wall_index", "wall_pitch"):
            return self.mode_edge(stamp, "mode")
        if (topic, name) in (("gait_mode", "leg_wall_pitch"), ("hip_targets", "wall_pitch")):
            return self.mode_edge(stamp, "legs", i)
        return None

    # --- over the run ---

    def closest(self) -> list[Edge]:
        """The closest edge of each decision over the run: stance, c1, c2, the legs' plane,
        saturation; nearest first (decisions the run never takes, e.g. the legs' plane on the
        floor, are left out)."""
        found: dict[str, Edge] = {}

        def keep(kind: str, e: Edge | None) -> None:
            if e is not None and math.isfinite(e.margin) and (kind not in found or e.margin < found[kind].margin):
                found[kind] = e

        for stamp in self.run.steps:
            cpg = self._decode("cpg_state", stamp)
            if cpg is not None:
                v = np.abs(np.asarray(cpg.v, dtype=float))
                keep("stance", self.stance(stamp, int(np.argmin(v))))
            thrust = self._decode("thrust", stamp)
            if thrust is not None:
                level = self.params.thrusters.limit * SATURATION
                gap = np.abs(np.abs(np.asarray(thrust.thrust, dtype=float)) - level)
                keep("saturation", self.saturation(stamp, int(np.argmin(gap))))
            step = self._mode.get(stamp)
            if step is not None:
                keep("c1", step.c1)
                keep("c2", step.c2)
                for e in (step.legs or {}).values():
                    keep("legs", e)
        return sorted(found.values(), key=lambda e: (not e.computed, e.margin))


def explain(edge: Edge | None, field: str, stamp: int) -> str:
    """The first line of a replay whose first difference is the discrete ``field`` at ``stamp``."""
    t = f"t = {stamp / 1e9:.2f} s"
    if edge is None:
        return f"{field} flipped at {t} (no decision of the controller is known behind it)"
    head = f"{edge.decision} flipped at {t} ({field}); its input was {edge.margin:.3g} from the threshold ({edge.detail})"
    if edge.computed and edge.margin < NOISE:
        return head + ": within rounding noise, so a decision flipped by this CPU's last bits, not a change of behaviour"
    return head + ": beyond rounding noise, a change of behaviour"
