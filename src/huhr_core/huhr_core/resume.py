"""Resume files: the state a restarted cpg node (or mode switcher) starts from.

When the cpg node dies, its supervisor (``huhr run``) writes the last ``cpg_state`` and
``hip_targets`` it saw (one stamp) and the desired yaw in use to this small YAML file, and starts
the node again with ``-p resume_from:=FILE``. The node then sets the Hopf network of (12)-(13) to
u, v and the cycle counts, the held support angles theta_si to the targets' support angles, and
repeats those targets exactly at its first step: the hip targets have no jump at the restart,
and the gait goes on from there (the outage itself is a pause of the gait). The heading filter
of (19) and the slew of the desired heading go on from their saved states (CpgState's
``heading_error`` and ``desired_heading``), so a restart in the middle of a commanded turn goes
on with the turn where it was.

    stamp_ns: 12340000000
    desired_yaw: 0.0             # the operator's command in force
    heading_error: 0.01          # the low-passed error of (19)
    desired_heading: 0.0         # psi_d in use (slewed toward desired_yaw)
    u: [6 floats]    v: [6 floats]    stance: [6 bools]    cycle: [6 ints]
    position, velocity, support_angle, swing_angle, wall_pitch, delta_theta: [6 floats]

The mode switcher's (``write_mode``/``load_mode``) is its last GaitMode: ``mode``, ``wall_index``
and ``leg_wall_pitch`` (huhr_core.mode.ModeSwitcher.resume), so that a restart on a wall does
not start again on the floor.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from huhr_core.errors import ResumeError, read_yaml
from huhr_core.planner import CpgOutput, GaitPlanner

N_LEGS = 6
FLOAT_KEYS = ("u", "v", "position", "velocity", "support_angle", "swing_angle", "wall_pitch", "delta_theta")
SCALAR_KEYS = ("heading_error", "desired_heading")
"""The planner's heading filter and slew states, one number each (CpgState)."""


@dataclass(frozen=True)
class ResumeState:
    """The content of a resume file."""

    stamp_ns: int
    desired_yaw: float
    values: dict[str, Any]
    """u, v, stance, cycle and the HipTargets arrays, 6 entries each; heading_error and
    desired_heading, one float each."""


def write(path: str | os.PathLike[str], stamp_ns: int, desired_yaw: float, values: dict[str, Any]) -> None:
    """Write a resume file atomically (a reader never sees half of one)."""
    doc: dict[str, Any] = {"stamp_ns": int(stamp_ns), "desired_yaw": float(desired_yaw)}
    for key in SCALAR_KEYS:
        doc[key] = float(values[key])
    for key in FLOAT_KEYS:
        doc[key] = [float(x) for x in values[key]]
    doc["stance"] = [bool(x) for x in values["stance"]]
    doc["cycle"] = [int(x) for x in values["cycle"]]
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    tmp.replace(path)


def load(path: str | os.PathLike[str]) -> ResumeState:
    """Read and check a resume file; ResumeError names the file, the key and the rule."""
    source = str(path)
    doc = _read(path)
    stamp = doc.get("stamp_ns")
    if isinstance(stamp, bool) or not isinstance(stamp, int) or stamp < 0:
        raise ResumeError(source, "stamp_ns", f"must be an integer >= 0, got {stamp!r}")
    yaw = doc.get("desired_yaw")
    if isinstance(yaw, bool) or not isinstance(yaw, (int, float)) or not math.isfinite(yaw):
        raise ResumeError(source, "desired_yaw", f"must be a finite number, got {yaw!r}")
    values: dict[str, Any] = {}
    for key in SCALAR_KEYS:
        x = doc.get(key)
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) or abs(x) > math.pi:
            raise ResumeError(source, key, f"must be an angle in [-pi, pi] (rad), got {x!r}")
        values[key] = float(x)
    for key in (*FLOAT_KEYS, "stance", "cycle"):
        v = doc.get(key)
        if not isinstance(v, list) or len(v) != N_LEGS:
            raise ResumeError(source, key, f"must be a list of {N_LEGS} values, got {v!r}")
        if key == "stance":
            if not all(isinstance(x, bool) for x in v):
                raise ResumeError(source, key, "must be 6 booleans")
            values[key] = np.array(v, dtype=bool)
        elif key == "cycle":
            if not all(isinstance(x, int) and not isinstance(x, bool) and x >= 0 for x in v):
                raise ResumeError(source, key, "must be 6 integers >= 0")
            values[key] = np.array(v, dtype=np.int64)
        else:
            if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v):
                raise ResumeError(source, key, "must be 6 finite numbers")
            values[key] = np.array(v, dtype=float)
    return ResumeState(stamp, float(yaw), values)


def write_mode(path: str | os.PathLike[str], stamp_ns: int, mode: int, wall_index: int, leg_wall_pitch: Any) -> None:
    """The mode switcher's resume file: its last GaitMode (mode, wall_index, leg_wall_pitch)."""
    doc = {"stamp_ns": int(stamp_ns), "mode": int(mode), "wall_index": int(wall_index),
           "leg_wall_pitch": [float(x) for x in leg_wall_pitch]}
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    tmp.replace(path)


def load_mode(path: str | os.PathLike[str]) -> tuple[int, int, list[float]]:
    """(mode, wall_index, leg_wall_pitch) of a mode switcher resume file; ResumeError naming the key."""
    source = str(path)
    doc = _read(path)
    out = []
    for key in ("mode", "wall_index"):
        v = doc.get(key)
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise ResumeError(source, key, f"must be an integer >= 0, got {v!r}")
        out.append(v)
    legs = doc.get("leg_wall_pitch")
    if not isinstance(legs, list) or len(legs) != N_LEGS or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in legs):
        raise ResumeError(source, "leg_wall_pitch", f"must be {N_LEGS} finite numbers, got {legs!r}")
    return out[0], out[1], [float(x) for x in legs]


def _read(path: str | os.PathLike[str]) -> dict[str, Any]:
    source = str(path)
    doc = read_yaml(path, ResumeError)
    if not isinstance(doc, dict):
        raise ResumeError(source, "<file>", "must be a mapping")
    return doc


def apply(state: ResumeState, planner: GaitPlanner) -> CpgOutput:
    """Set ``planner`` to the saved state; return the output to repeat at the first step
    (the saved targets, target velocity 0)."""
    v = state.values
    planner.network.set_state(np.column_stack([v["u"], v["v"]]), v["cycle"])
    planner.was_stance = v["stance"].copy()
    planner.held_support = v["support_angle"].copy()
    planner.heading_error = v["heading_error"]
    planner.desired_heading = v["desired_heading"]
    planner.last_t = state.stamp_ns / 1e9
    return CpgOutput(
        t=planner.last_t, u=v["u"].copy(), v=v["v"].copy(), phase=np.arctan2(v["v"], v["u"]), stance=v["stance"].copy(),
        cycle=v["cycle"].copy(), position=v["position"].copy(), velocity=np.zeros(N_LEGS), support_angle=v["support_angle"].copy(),
        swing_angle=v["swing_angle"].copy(), wall_pitch=v["wall_pitch"].copy(), delta_theta=v["delta_theta"].copy(),
        heading_error=v["heading_error"], desired_heading=v["desired_heading"])
