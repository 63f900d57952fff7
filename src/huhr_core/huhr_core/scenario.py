"""Scenarios: a sequence of planes for the robot to walk, transition and climb.

Scenario files live in huhr_bringup (``src/huhr_bringup/scenarios/*.yaml``); this loader is here,
ROS-free, so that the simulator, the nodes and the tools share it. A scenario file lists the
planes in the order the robot meets them (huhr_core.terrain: a profile along the travel axis,
world x turned by ``turn_deg``). The first plane is the floor (pitch 0); each plane has a
``pitch_deg`` in [-90, 180], a friction coefficient ``mu`` and, optionally, a ``length`` along its
surface (m; open-ended without). Each later plane begins where the one before ends: at its
``length``, or, for a plane before that rises less than 90 degrees and has no length, at a
``distance`` along the travel axis from where it begins (m). The pitch may rise (a concave edge)
or fall (a convex edge) by up to 90 degrees at each edge. ``huhr_core.terrain`` checks the
profile and names any impossible sequence. It also gives:

    turn_deg:     the travel axis (and the edges, across it) turned about world z, in [-45, 45]
    start:        {x, y, yaw}   start position on the floor (m) and heading psi_0 (rad)
    desired_yaw:  psi_d at t = 0 (rad, heading in the plane the robot stands on)
    yaw_commands: [{t, yaw}]    operator commands of psi_d at given sim times, in time order
    current:      [vx, vy, vz]  water velocity, world ENU (m/s)
    seed:         sensor-noise seed
    duration:     sim seconds
    expect:       {kpi: bound}  what a successful run must achieve (huhr_eval.kpis)
    swim:         {at, to}      take off at sim time ``at`` and swim to plane ``to`` (huhr_core.mode, .swim)
    faults:       [{drop, at, duration} | {kill, at}]  fault injection:
                  ``drop: imu`` (or joint_states, wall_distance): the sim bridge publishes none of
                  that sensor for ``duration`` sim seconds from ``at``; ``kill: allocator`` (or
                  mode_switcher, cpg, hip_pd, recorder): ``huhr run`` sends that process SIGKILL
                  once sim time reaches ``at`` (and its supervisor restarts it)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, cast

from huhr_core.errors import ScenarioError, read_yaml
from huhr_core.graph import CONTROLLERS, SENSORS
from huhr_core.params import Params, bringup_dir
from huhr_core.terrain import Plane, Terrain, check_profile, check_robot, press_capacity

__all__ = ["Fault", "Plane", "Scenario", "Terrain", "check_for_robot", "load_scenario", "resolve", "scenario_dirs"]


DROPPABLE = SENSORS
"""Sensor topics a scenario may silence (``faults: - {drop: ...}``)."""
KILLABLE = (*(node.name for node in CONTROLLERS), "recorder")
"""Processes of ``huhr run`` a scenario may kill (``faults: - {kill: ...}``): those it restarts."""


@dataclass(frozen=True)
class Fault:
    """One injected fault: ``kind`` "drop" (a sensor topic is silent over [at, at + duration)) or
    "kill" (SIGKILL to a process at ``at``); ``target`` the topic or process name."""

    kind: str
    target: str
    at: float
    duration: float = 0.0

    def covers(self, t: float) -> bool:
        """A drop in force at sim time t (compared in integer ns: 0.1 + 0.2 drops the steps it should)."""
        t_ns, at_ns = round(t * 1e9), round(self.at * 1e9)
        return self.kind == "drop" and at_ns <= t_ns < at_ns + round(self.duration * 1e9)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: planes in order along world +x, start and desired yaw, duration."""

    name: str
    planes: tuple[Plane, ...]
    start_yaw: float
    desired_yaw: float
    duration: float
    source: str
    start_xy: tuple[float, float] = (0.0, 0.0)
    yaw_commands: tuple[tuple[float, float], ...] = ()
    current: tuple[float, float, float] = (0.0, 0.0, 0.0)
    seed: int = 0
    expect: tuple[tuple[str, float], ...] = ()
    faults: tuple[Fault, ...] = ()
    turn: float = 0.0
    """rad: the terrain's travel axis, world x turned about z (``turn_deg``; huhr_core.terrain)."""
    swim: tuple[float, int] | None = None
    """(take-off time, target plane) of the swim (``swim: {at, to}``), or None."""

    def dropped(self, topic: str, t: float) -> bool:
        """True while a ``drop`` fault silences sensor ``topic`` at sim time t."""
        return any(f.target == topic and f.covers(t) for f in self.faults)

    def kills(self) -> tuple[Fault, ...]:
        """The ``kill`` faults, in time order."""
        return tuple(sorted((f for f in self.faults if f.kind == "kill"), key=lambda f: f.at))

    def desired_yaw_at(self, t: float) -> float:
        """psi_d in force at sim time t: the last operator command at or before t."""
        yaw = self.desired_yaw
        for when, value in self.yaw_commands:
            if when <= t:
                yaw = value
        return yaw

    @cached_property
    def terrain(self) -> Terrain:
        """The planes as a profile (huhr_core.terrain): their pitches, starts, frictions, anchors."""
        return Terrain(self.planes, self.turn)

    @property
    def pitches(self) -> tuple[float, ...]:
        return self.terrain.pitches

    @property
    def starts(self) -> tuple[float, ...]:
        return self.terrain.starts

    @property
    def frictions(self) -> tuple[float, ...]:
        return self.terrain.frictions

    @property
    def anchors(self) -> list[tuple[float, float]]:
        """(s, z) of the line where each plane begins."""
        return self.terrain.anchors


def check_for_robot(scenario: Scenario, params: Params) -> None:
    """The robot checks of huhr_core.terrain (a plane between two edges shorter than the hip span,
    an overhang the thrusters cannot press on) for this parameter file: ScenarioError names them.
    The legs need one tripod's ``allocation.min_normal_force`` beyond the net weight's pull."""
    import numpy as np

    from huhr_core.geometry import thrust_matrix

    press = press_capacity(np.linalg.pinv(thrust_matrix(params))[:, 1], params.thrusters.limit)  # along -Y_p, onto the plane
    check_robot(scenario.terrain, scenario.source, params.hip_span, press, params.weight, params.buoyancy,
                3 * params.allocation.min_normal_force)


def scenario_dirs() -> list[Path]:
    """Where named scenarios are looked up: huhr_bringup's scenarios/ (huhr_core.params.bringup_dir)."""
    return [bringup_dir() / "scenarios"]


def resolve(name_or_file: str) -> Path:
    """A scenario name (``paper``) or a path to a scenario file."""
    path = Path(name_or_file)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    for d in scenario_dirs():
        candidate = d / f"{name_or_file}.yaml"
        if candidate.is_file():
            return candidate
    known = sorted({p.stem for d in scenario_dirs() if d.is_dir() for p in d.glob("*.yaml")})
    raise ScenarioError(name_or_file, "<name>", f"is not a known scenario (known: {', '.join(known)})")


def _number(source: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(source, key, f"must be a finite number, got {value!r}")
    return float(value)


def load_scenario(name_or_file: str) -> Scenario:
    """Load and validate a scenario; raises ScenarioError naming the file, the key and the rule."""
    path = resolve(name_or_file)
    source = str(path)
    doc = read_yaml(path, ScenarioError)
    if not isinstance(doc, dict):
        raise ScenarioError(source, "<file>", "must be a mapping")
    planes_doc = doc.get("planes")
    if not isinstance(planes_doc, list) or len(planes_doc) < 1:
        raise ScenarioError(source, "planes", "must be a list of at least one plane")
    planes = _planes(source, planes_doc)
    terrain = Terrain(tuple(planes), math.radians(_number(source, "turn_deg", doc.get("turn_deg", 0.0))))
    if abs(terrain.turn) > MAX_TURN + 1e-12:
        raise ScenarioError(source, "turn_deg", f"must lie in [-45, 45], got {math.degrees(terrain.turn):g}")
    check_profile(terrain, source)
    unknown = set(doc) - TOP_KEYS
    if unknown:
        raise ScenarioError(source, sorted(unknown)[0], f"is not a known key (known: {', '.join(sorted(TOP_KEYS))})")
    start_doc = doc.get("start", {})
    if not isinstance(start_doc, dict) or set(start_doc) - {"x", "y", "yaw"}:
        raise ScenarioError(source, "start", "must be a mapping with keys among x, y, yaw")
    duration = _number(source, "duration", doc.get("duration"))
    if duration <= 0:
        raise ScenarioError(source, "duration", f"must be > 0 s, got {duration:g}")
    commands: list[tuple[float, float]] = []
    for i, entry in enumerate(doc.get("yaw_commands", []) or []):
        key = f"yaw_commands[{i}]"
        if not isinstance(entry, dict) or set(entry) != {"t", "yaw"}:
            raise ScenarioError(source, key, "must be a mapping {t, yaw}")
        t = _number(source, f"{key}.t", entry["t"])
        if t < 0 or (commands and t < commands[-1][0]):
            raise ScenarioError(source, f"{key}.t", "must be >= 0 and in time order")
        commands.append((t, _number(source, f"{key}.yaw", entry["yaw"])))
    current = doc.get("current", [0.0, 0.0, 0.0])
    if not isinstance(current, list) or len(current) != 3:
        raise ScenarioError(source, "current", "must be a list of 3 numbers (m/s, ENU)")
    seed = doc.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ScenarioError(source, "seed", f"must be an integer >= 0, got {seed!r}")
    expect_doc = doc.get("expect", {}) or {}
    if not isinstance(expect_doc, dict):
        raise ScenarioError(source, "expect", "must be a mapping {kpi: bound}")
    faults = _faults(source, doc.get("faults", []))
    swim = _swim(source, doc.get("swim"), len(planes), duration)
    return Scenario(
        name=str(doc.get("name", path.stem)),
        planes=tuple(planes),
        turn=terrain.turn,
        swim=swim,
        start_yaw=_number(source, "start.yaw", start_doc.get("yaw", 0.0)),
        desired_yaw=_number(source, "desired_yaw", doc.get("desired_yaw", 0.0)),
        duration=duration,
        source=source,
        start_xy=(_number(source, "start.x", start_doc.get("x", 0.0)), _number(source, "start.y", start_doc.get("y", 0.0))),
        yaw_commands=tuple(commands),
        # A tuple of 3: the list has 3 entries (checked above).
        current=cast(tuple[float, float, float], tuple(_number(source, f"current[{i}]", v) for i, v in enumerate(current))),
        seed=seed,
        expect=tuple((str(k), _number(source, f"expect.{k}", v)) for k, v in expect_doc.items()),
        faults=faults,
    )


def _planes(source: str, doc: list[Any]) -> list[Plane]:
    """The planes of a scenario file, each beginning where the one before ends (module docstring)."""
    planes: list[Plane] = []
    for i, entry in enumerate(doc):
        key = f"planes[{i}]"
        if not isinstance(entry, dict):
            raise ScenarioError(source, key, "must be a mapping {pitch_deg, mu, length or the next plane's distance}")
        unknown = set(entry) - {"pitch_deg", "distance", "length", "mu"}
        if unknown:
            raise ScenarioError(source, f"{key}.{sorted(unknown)[0]}", "is not a known key")
        pitch = math.radians(_number(source, f"{key}.pitch_deg", entry.get("pitch_deg")))
        mu = _number(source, f"{key}.mu", entry.get("mu"))
        if mu <= 0:
            raise ScenarioError(source, f"{key}.mu", f"must be > 0, got {mu:g}")
        length = math.inf
        if "length" in entry:
            length = _number(source, f"{key}.length", entry["length"])
            if length <= 0:
                raise ScenarioError(source, f"{key}.length", f"must be > 0 m, got {length:g}")
        if i == 0:
            if "distance" in entry:
                raise ScenarioError(source, f"{key}.distance", "is not allowed on the floor")
            planes.append(Plane(pitch, 0.0, mu, 0.0, length))
            continue
        prev = planes[-1]
        if "distance" in entry:
            if math.isfinite(prev.length):
                raise ScenarioError(source, f"{key}.distance", f"and planes[{i - 1}].length both place this plane: give one")
            if not -0.5 * math.pi < prev.pitch < 0.5 * math.pi:
                raise ScenarioError(source, f"{key}.distance", f"is measured along x, which planes[{i - 1}] (a wall or an overhang) "
                                    f"does not advance: give planes[{i - 1}].length")
            distance = _number(source, f"{key}.distance", entry["distance"])
            if distance <= 0:
                raise ScenarioError(source, f"{key}.distance", f"must be > 0 m, got {distance:g}")
            prev = Plane(prev.pitch, prev.start, prev.mu, prev.height, distance / math.cos(prev.pitch))
            planes[-1] = prev
        elif not math.isfinite(prev.length):
            raise ScenarioError(source, key, f"needs a distance (along x from where planes[{i - 1}] begins) or planes[{i - 1}].length")
        s_end, z_end = prev.end()
        planes.append(Plane(pitch, s_end, mu, z_end, length))
    return planes


def _swim(source: str, doc: Any, n_planes: int, duration: float) -> tuple[float, int] | None:
    """``swim: {at: S, to: K}``: take off at sim time S and swim to plane K (huhr_core.mode)."""
    if doc is None:
        return None
    if not isinstance(doc, dict) or set(doc) != {"at", "to"}:
        raise ScenarioError(source, "swim", "must be a mapping {at: S, to: PLANE}")
    at = _number(source, "swim.at", doc["at"])
    if not 0.0 <= at < duration:
        raise ScenarioError(source, "swim.at", f"must lie in [0, duration), got {at:g}")
    to = doc["to"]
    if isinstance(to, bool) or not isinstance(to, int) or not 1 <= to < n_planes:
        raise ScenarioError(source, "swim.to", f"must be the index of a plane after the floor (1..{n_planes - 1}), got {to!r}")
    return at, to


def _faults(source: str, doc: Any) -> tuple[Fault, ...]:
    if doc is None:
        return ()
    if not isinstance(doc, list):
        raise ScenarioError(source, "faults", "must be a list of {drop, at, duration} or {kill, at}")
    out = []
    for i, entry in enumerate(doc):
        key = f"faults[{i}]"
        allowed: tuple[str, ...]
        if isinstance(entry, dict) and set(entry) == {"drop", "at", "duration"}:
            kind, allowed = "drop", DROPPABLE
        elif isinstance(entry, dict) and set(entry) == {"kill", "at"}:
            kind, allowed = "kill", KILLABLE
        else:
            raise ScenarioError(source, key, "must be a mapping {drop: TOPIC, at: S, duration: S} or {kill: PROCESS, at: S}")
        target = entry[kind]
        if target not in allowed:
            raise ScenarioError(source, f"{key}.{kind}", f"must be one of {', '.join(allowed)}, got {target!r}")
        at = _number(source, f"{key}.at", entry["at"])
        if at < 0:
            raise ScenarioError(source, f"{key}.at", f"must be >= 0 s, got {at:g}")
        duration = 0.0
        if kind == "drop":
            duration = _number(source, f"{key}.duration", entry["duration"])
            if duration <= 0:
                raise ScenarioError(source, f"{key}.duration", f"must be > 0 s, got {duration:g}")
        out.append(Fault(kind, str(target), at, duration))
    return tuple(out)


MAX_TURN = math.radians(45.0)
"""rad: the largest turn of the terrain (``turn_deg``) a scenario may give."""
TOP_KEYS = {"name", "planes", "turn_deg", "swim", "start", "desired_yaw", "yaw_commands", "current", "seed", "duration", "expect", "faults"}
