"""The terrain: a profile of finite planes, one after another, and its checks.

A scenario's planes form a profile in the vertical plane of travel: the travel axis s runs along
world x turned by ``turn`` about world z (ENU), z is world up, and the edges between planes run
along the lateral axis (world y turned by ``turn``). Plane k begins on a line at (s_k, z_k) and
rises at its pitch theta_bar^(k) along +s over ``length`` metres of its surface:

    direction d_k = (cos theta_bar^(k), sin theta_bar^(k)),   outward normal n_k = (-sin, cos)

in (s, z), so n_k in world is (-sin theta_bar cos turn, -sin theta_bar sin turn, cos theta_bar). Plane
k + 1 begins where plane k ends. The change of pitch Delta_k = theta_bar^(k+1) - theta_bar^(k) makes
the edge concave (Delta > 0: a wall ahead, the paper's case) or convex (Delta < 0: over the top
of a wall, or down a ramp). Pitches lie in [-90, 180] degrees: below -90 the surface would face
the floor's underside; past 90 it is an overhang the robot hangs under, up to 180, a ceiling.

Geometric checks (``check_profile``, robot-independent, when a scenario loads): the first plane is
the floor; no two planes in a row have the same pitch; a change is at most 90 degrees either way
(the aperiodic mapping (9)-(11) and its convex extension span at most a wall's quarter turn); no
plane crosses another that is not its neighbour. Robot checks (``check_robot``, with a parameter
file): every plane between two edges is at least the robot's hip span L long (else it would
stand on three planes at once, which the mode switcher's one-transition-at-a-time logic of (21)
cannot do), and on an overhang the thrusters can press the legs on with more than the net
weight pulling them off.

Pure geometry: no ROS, no MuJoCo.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from huhr_core.errors import ScenarioError

BEHIND = 10.0
"""m: how far behind its start line the floor extends (the robot starts on it)."""
OPEN_LENGTH = 20.0
"""m: the extent built for a plane the scenario leaves open-ended (the last one, by default)."""
MAX_CHANGE = 0.5 * math.pi
"""rad: the largest change of pitch at one edge, either way (module docstring)."""
MIN_PITCH, MAX_PITCH = -0.5 * math.pi, math.pi
"""rad: the pitches a plane may have (module docstring)."""
PLANE_THICKNESS = 0.5
"""m: how thick each plane's box is, below its surface (deeper than a leg can press into it)."""
PLANE_HALF_WIDTH = 20.0
"""m: each plane's half extent along the edges."""
CONCAVE, CONVEX = 1, -1
"""The kinds of edge: the pitch rises (concave) or falls (convex) onto the next plane."""


@dataclass(frozen=True)
class Plane:
    """One plane: pitch theta_bar (rad), where it begins along the travel axis (s, m) and at
    which height (z, m), its friction mu and its length along its surface (m; inf: open-ended)."""

    pitch: float
    start: float
    mu: float
    height: float = 0.0
    length: float = math.inf

    @property
    def direction(self) -> tuple[float, float]:
        """d: the unit up-slope direction in (s, z)."""
        return math.cos(self.pitch), math.sin(self.pitch)

    @property
    def normal(self) -> tuple[float, float]:
        """n: the outward unit normal in (s, z)."""
        return -math.sin(self.pitch), math.cos(self.pitch)

    def end(self, open_length: float = OPEN_LENGTH) -> tuple[float, float]:
        """(s, z) where the plane ends; an open-ended plane is taken ``open_length`` long."""
        length = self.length if math.isfinite(self.length) else open_length
        ds, dz = self.direction
        return self.start + length * ds, self.height + length * dz


@dataclass(frozen=True)
class Terrain:
    """The planes in the order the robot meets them, and the turn of the travel axis (rad)."""

    planes: tuple[Plane, ...]
    turn: float = 0.0

    @classmethod
    def from_lists(cls, pitches: Sequence[float], starts: Sequence[float], frictions: Sequence[float], turn: float = 0.0) -> Terrain:
        """Open-ended planes that each begin on the one before at s = ``starts[k]`` (rising pitches
        below 90 degrees before the last, as a list of (pitch, start) gives them)."""
        planes = [Plane(float(pitches[0]), float(starts[0]), float(frictions[0]))]
        for pitch, start, mu in zip(pitches[1:], starts[1:], frictions[1:]):
            prev = planes[-1]
            z = prev.height + (start - prev.start) * math.tan(prev.pitch)
            planes[-1] = Plane(prev.pitch, prev.start, prev.mu, prev.height, math.hypot(start - prev.start, z - prev.height))
            planes.append(Plane(float(pitch), float(start), float(mu), z))
        return cls(tuple(planes), turn)

    @property
    def pitches(self) -> tuple[float, ...]:
        return tuple(p.pitch for p in self.planes)

    @property
    def starts(self) -> tuple[float, ...]:
        return tuple(p.start for p in self.planes)

    @property
    def frictions(self) -> tuple[float, ...]:
        return tuple(p.mu for p in self.planes)

    @property
    def anchors(self) -> list[tuple[float, float]]:
        """(s, z) of the line where each plane begins."""
        return [(p.start, p.height) for p in self.planes]

    def change(self, k: int) -> float:
        """Delta_k: the change of pitch from plane k to plane k + 1 (rad)."""
        return self.planes[k + 1].pitch - self.planes[k].pitch

    def edge_kind(self, k: int) -> int:
        """CONCAVE or CONVEX: the edge between plane k and plane k + 1."""
        return CONCAVE if self.change(k) > 0.0 else CONVEX

    @property
    def axis(self) -> NDArray[np.float64]:
        """The travel axis s in world (unit, horizontal)."""
        return np.array([math.cos(self.turn), math.sin(self.turn), 0.0])

    @property
    def lateral(self) -> NDArray[np.float64]:
        """The edges' direction in world (unit, horizontal, the axis s turned by +90 degrees)."""
        return np.array([-math.sin(self.turn), math.cos(self.turn), 0.0])

    def world_point(self, s: float, z: float, lateral: float = 0.0) -> NDArray[np.float64]:
        """The world point at (s, z) of the profile, ``lateral`` metres along the edges."""
        point: NDArray[np.float64] = s * self.axis + lateral * self.lateral + np.array([0.0, 0.0, z])
        return point

    def profile_point(self, point: ArrayLike) -> tuple[float, float, float]:
        """(s, z, lateral) of a world point."""
        p = np.asarray(point, dtype=float)
        return float(p @ self.axis), float(p[2]), float(p @ self.lateral)

    def world_normal(self, k: int) -> NDArray[np.float64]:
        """Plane k's outward unit normal in world."""
        ns, nz = self.planes[k].normal
        normal: NDArray[np.float64] = ns * self.axis + np.array([0.0, 0.0, nz])
        return normal

    def world_direction(self, k: int) -> NDArray[np.float64]:
        """Plane k's unit up-slope direction in world."""
        ds, dz = self.planes[k].direction
        direction: NDArray[np.float64] = ds * self.axis + np.array([0.0, 0.0, dz])
        return direction

    def height_above(self, k: int, point: ArrayLike) -> float:
        """Signed distance of a world point above plane k's surface (its infinite extension)."""
        s, z, _ = self.profile_point(point)
        p = self.planes[k]
        ns, nz = p.normal
        return (s - p.start) * ns + (z - p.height) * nz

    def along(self, k: int, point: ArrayLike) -> float:
        """How far along plane k (from where it begins, up-slope) a world point lies."""
        s, z, _ = self.profile_point(point)
        p = self.planes[k]
        ds, dz = p.direction
        return (s - p.start) * ds + (z - p.height) * dz

    def segment_distance(self, k: int, point: ArrayLike) -> float:
        """Distance of a world point from plane k's finite surface (the floor extends BEHIND back)."""
        s, z, _ = self.profile_point(point)
        p = self.planes[k]
        a = self.along(k, point)
        lo = -BEHIND if k == 0 else 0.0
        hi = p.length if math.isfinite(p.length) else OPEN_LENGTH
        a = min(max(a, lo), hi)
        ds, dz = p.direction
        return math.hypot(s - (p.start + a * ds), z - (p.height + a * dz))

    def nearest(self, point: ArrayLike) -> int:
        """The plane whose finite surface is nearest a world point (evaluation: which plane the
        robot stands on)."""
        return int(np.argmin([self.segment_distance(k, point) for k in range(len(self.planes))]))


def plane_box(terrain: Terrain, k: int) -> tuple[NDArray[np.float64], tuple[float, float, float]]:
    """Plane k as a box, as the simulator and the viewers build it: its centre (world) and half
    sizes along its surface (``Terrain.world_direction``), along the edges (``Terrain.lateral``)
    and through it (the outward normal). Its top face is the plane's finite surface: the floor
    extends BEHIND back, an open-ended plane OPEN_LENGTH on; the box is PLANE_THICKNESS thick."""
    plane = terrain.planes[k]
    back = BEHIND if k == 0 else 0.0
    length = (plane.length if math.isfinite(plane.length) else OPEN_LENGTH) + back
    half_t = 0.5 * PLANE_THICKNESS
    centre = (terrain.world_point(plane.start, plane.height) + (0.5 * length - back) * terrain.world_direction(k)
              - half_t * terrain.world_normal(k))
    return centre, (0.5 * length, PLANE_HALF_WIDTH, half_t)


def _cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def segments_cross(p1: tuple[float, float], p2: tuple[float, float], q1: tuple[float, float], q2: tuple[float, float]) -> bool:
    """True when the closed segments p1-p2 and q1-q2 of the profile meet."""
    d1, d2 = _cross(q1, q2, p1), _cross(q1, q2, p2)
    d3, d4 = _cross(p1, p2, q1), _cross(p1, p2, q2)
    if ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and d1 * d2 != 0 and d3 * d4 != 0:
        return True

    def on(a: tuple[float, float], b: tuple[float, float], c: tuple[float, float]) -> bool:
        return min(a[0], b[0]) - 1e-12 <= c[0] <= max(a[0], b[0]) + 1e-12 and min(a[1], b[1]) - 1e-12 <= c[1] <= max(a[1], b[1]) + 1e-12

    return any(abs(d) <= 1e-12 and on(*seg, pt) for d, seg, pt in (
        (d1, (q1, q2), p1), (d2, (q1, q2), p2), (d3, (p1, p2), q1), (d4, (p1, p2), q2)))


def check_profile(terrain: Terrain, source: str) -> None:
    """The robot-independent rules of the module docstring; ScenarioError names the plane and the rule."""
    planes = terrain.planes
    if planes[0].pitch != 0.0:
        raise ScenarioError(source, "planes[0].pitch_deg", "must be 0: the first plane is the floor")
    for k, p in enumerate(planes):
        if not MIN_PITCH <= p.pitch <= MAX_PITCH:
            raise ScenarioError(source, f"planes[{k}].pitch_deg", f"must lie in [-90, 180], got {math.degrees(p.pitch):g}")
        if k == 0:
            continue
        change = terrain.change(k - 1)
        if change == 0.0:
            raise ScenarioError(source, f"planes[{k}].pitch_deg", "equals the pitch of the plane before: one plane, not two (merge them)")
        if abs(change) > MAX_CHANGE + 1e-12:
            kind = "rises" if change > 0 else "falls"
            raise ScenarioError(source, f"planes[{k}].pitch_deg", f"{kind} {abs(math.degrees(change)):g} deg from the plane before: "
                                "one edge changes the pitch by at most 90 deg")
    ends = [((p.start, p.height), p.end()) for p in planes]
    ends[0] = ((planes[0].start - BEHIND, planes[0].height), ends[0][1])
    for k in range(len(planes)):
        for j in range(k + 2, len(planes)):
            if segments_cross(*ends[k], *ends[j]):
                raise ScenarioError(source, f"planes[{j}]", f"crosses plane {k}: the profile folds onto itself")


def press_capacity(thrust_pinv_column: ArrayLike, limit: float) -> float:
    """N: the largest pure force along the paper body frame's pressing axis the thrusters give,
    each within +-limit: limit / max_j |(C_T^+)_{j, axis}| (``thrust_pinv_column``: that column of C_T^+)."""
    return float(limit / np.max(np.abs(np.asarray(thrust_pinv_column, dtype=float))))


def overhang_pull(pitch: float, weight: float, buoyancy: float) -> float:
    """N: how hard the net weight pulls the robot off a plane of this pitch (negative: it presses
    the robot on). The net force (B - G) e_up has the component -(B - G) cos(theta_bar) toward the
    surface, so the pull off it is (B - G) cos(theta_bar); on a floor (B < G) it is negative."""
    return (buoyancy - weight) * math.cos(pitch)


def check_robot(terrain: Terrain, source: str, hip_span: float, press: float, weight: float, buoyancy: float,
                min_press: float) -> None:
    """The robot checks of the module docstring: ``hip_span`` L (m), ``press`` the thrusters'
    pressing capacity (N, ``press_capacity``), weight G and buoyancy B (N), ``min_press`` the
    pressing force the legs need beyond the net weight's pull (N)."""
    for k, p in enumerate(terrain.planes):
        key = f"planes[{k}]"
        if 0 < k < len(terrain.planes) - 1 and p.length < hip_span:
            raise ScenarioError(source, f"{key}.length", f"is {p.length:g} m, shorter than the hip span L = {hip_span:g} m: "
                                "the robot would stand on three planes at once")
        pull = overhang_pull(p.pitch, weight, buoyancy)
        if pull + min_press > press:
            raise ScenarioError(source, f"{key}.pitch_deg",
                                f"{math.degrees(p.pitch):g} deg needs {pull + min_press:.3g} N of pressing, more than the thrusters' "
                                f"{press:.3g} N")
