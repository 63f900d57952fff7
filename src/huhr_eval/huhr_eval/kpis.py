"""KPIs of a run, computed from ground truth (evaluation only; no controller reads these).

Input: per-control-step arrays (an in-process Trace, or the same arrays read back from a bag):
t, position (N, 3) and orientation (N, 4, xyzw) of base_link in ENU, mode, wall_index,
desired_yaw, q (encoder angles), stance (a_i), in_contact, slip, normal_force,
tangential_force, thrust, saturated.

``compute`` gives the table below; ``evaluate`` is a run's whole evaluation, shared by ``huhr sim``
and ``huhr run``: the table with the plant and the timing, ``kpis.json``, ``timing.json`` and the figures.

| key | meaning |
| --- | --- |
| yaw_error_final_rad | mean |heading error| over the last 5 s on the floor before the first transition |
| yaw_converge_s | first time from which the floor heading stays inside +-0.2 rad until the transition |
| transition_start_s, transition_duration_s | c1 and c2 of the first transition (the longest, if several) |
| concave_crossing_s, convex_crossing_s | the longest transition at a concave (pitch rising) and at a convex edge (NaN: none) |
| final_plane | the plane whose finite surface is nearest base_link at the end (huhr_core.terrain) |
| climb_height_m | distance climbed up the last plane, along its slope |
| max_stance_slip_ratio | worst per-leg slip distance in stance contact over the distance the body rolled meanwhile |
| min_normal_force_margin | worst 1 - |f_t| / (mu N) over stance contacts with N > 1 N (0: at the friction limit) |
| max_abs_thrust_n, saturated_fraction | thrust peak, and the share of steps with any thruster saturated |
| swim_lift_off_s, swim_to_pressed_s | from the take-off (mode SWIM) to no leg in contact, and to pressed on the target plane (CLIMB) |
| landing_height_error_m | |z - swim.cruise_height| of base_link when the first leg touches the target plane (terrain_figures.swim_steps) |
| landing_distance_error_m | base_link's height above the target plane at that touchdown less the ride height |
| landing_all_legs_s | from that touchdown to all six legs in contact |
| yaw_step_error_rad | after the last operator yaw command + 10 s: mean |heading error| (yaw_step) |
| fell_off | the robot ended more than 0.5 m from every plane's surface |
| success | reached the last plane (in the mode switcher's count and by ground truth), did not fall off, and met every ``expect`` bound |
| sec4_* | Sec. IV of the paper figure by figure (huhr_eval.sec4): after the keys above, which they leave alone |
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from huhr_core.angles import wrap_to_pi
from huhr_core.attitude import body_attitude
from huhr_core.mode import CLIMB, TRANSITION
from huhr_core.params import Params
from huhr_core.scenario import Scenario
from huhr_core.terrain import CONCAVE, CONVEX
from huhr_eval import figures, sec4, terrain_figures

YAW_BAND = 0.2
FALL_DISTANCE = 0.5
LOWER_IS_BETTER = {"yaw_error_final_rad", "transition_duration_s", "max_stance_slip_ratio", "yaw_step_error_rad", "yaw_converge_s",
                   "concave_crossing_s", "convex_crossing_s", "swim_lift_off_s", "landing_height_error_m", "swim_to_pressed_s",
                   "landing_all_legs_s", *sec4.LOWER_IS_BETTER}


def _segments(mask: np.ndarray) -> list[tuple[int, int]]:
    idx = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return list(zip(idx[0::2], idx[1::2]))


def ground_truth_heading(run: Any, scenario: Scenario) -> np.ndarray:
    """Heading of the true orientation in the plane the robot stands on (nearest by pitch)."""
    pitches = np.array(scenario.pitches)
    out = np.empty(len(run.t))
    for k, (q, wall) in enumerate(zip(run.orientation, run.wall_index)):
        candidates = pitches[max(int(wall) - 1, 0) : int(wall) + 1]
        pitch = body_attitude(q, 0.0, past_vertical=bool(candidates.max() > 0.5 * math.pi)).pitch
        ref = float(candidates[np.argmin(np.abs(candidates - pitch))])
        out[k] = body_attitude(q, ref, scenario.turn).heading
    return out


def compute(run: Any, params: Params, scenario: Scenario) -> dict[str, Any]:
    """The KPI table of the module docstring."""
    t = np.asarray(run.t, dtype=float)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else params.control.period
    mode, wall = np.asarray(run.mode), np.asarray(run.wall_index)
    heading = ground_truth_heading(run, scenario)
    error = np.abs(wrap_to_pi(heading - np.asarray(run.desired_yaw, dtype=float)))
    k: dict[str, Any] = {}

    trans = _segments(mode == TRANSITION)
    first = trans[0][0] if trans else len(t)
    floor = np.arange(first)
    last5 = floor[t[floor] >= t[first - 1] - 5.0] if first > 0 else floor
    k["yaw_error_final_rad"] = float(np.mean(error[last5])) if last5.size else math.nan
    outside = np.flatnonzero(error[floor] > YAW_BAND)
    k["yaw_converge_s"] = float(t[outside[-1] + 1]) if outside.size and outside[-1] + 1 < first else (0.0 if not outside.size else math.nan)
    if trans:
        durations = [t[min(b, len(t) - 1)] - t[a] for a, b in trans]
        k["transition_start_s"] = float(t[trans[0][0]])
        k["transition_duration_s"] = float(max(durations))
        k["transitions"] = [[float(t[a]), float(d)] for (a, _), d in zip(trans, durations)]
    else:
        k["transition_start_s"] = k["transition_duration_s"] = math.nan
        k["transitions"] = []

    terrain = scenario.terrain
    # each transition's edge: the plane it went to is the wall_index it ran under
    kinds = [terrain.edge_kind(int(wall[a]) - 1) if 0 < int(wall[a]) < len(scenario.planes) else 0 for a, _ in trans]
    for name, kind in (("concave_crossing_s", CONCAVE), ("convex_crossing_s", CONVEX)):
        mine = [d for (_, d), kd in zip(k["transitions"], kinds) if kd == kind]
        k[name] = float(max(mine)) if mine else math.nan
    last = len(scenario.planes) - 1
    on_last = np.flatnonzero((wall == last) & (mode == CLIMB))
    k["final_plane"] = terrain.nearest(run.position[-1])
    reached = last == 0 or (bool(on_last.size) and k["final_plane"] == last)
    if last > 0 and on_last.size:
        k["climb_height_m"] = float((run.position[-1] - run.position[on_last[0]]) @ terrain.world_direction(last))
    else:
        k["climb_height_m"] = 0.0

    travel = np.linalg.norm(np.diff(np.asarray(run.position, dtype=float), axis=0), axis=1)
    contact = np.asarray(run.in_contact, dtype=bool)[1:] & np.asarray(run.stance, dtype=bool)[1:]
    slip = (np.asarray(run.slip)[1:] * contact).sum(axis=0) * dt
    rolled = (travel[:, None] * contact).sum(axis=0)  # body travel while each leg is in stance contact
    ratio = np.where(rolled > 1e-6, slip / np.maximum(rolled, 1e-9), 0.0)
    k["max_stance_slip_ratio"] = float(ratio.max())
    k["stance_slip_ratio_per_leg"] = [float(r) for r in ratio]

    normal = np.asarray(run.normal_force, dtype=float)
    tangential = np.asarray(run.tangential_force, dtype=float)
    loaded = np.asarray(run.in_contact, dtype=bool) & np.asarray(run.stance, dtype=bool) & (normal > 1.0)
    margin = 1.0 - tangential[loaded] / (params.allocation.mu * normal[loaded])
    k["min_normal_force_margin"] = float(margin.min()) if margin.size else math.nan

    thrust = np.asarray(run.thrust, dtype=float)
    k["max_abs_thrust_n"] = float(np.abs(thrust).max())
    k["saturated_fraction"] = float(np.asarray(run.saturated, dtype=bool).any(axis=1).mean())

    if scenario.yaw_commands:
        after = t >= scenario.yaw_commands[-1][0] + 10.0
        k["yaw_step_error_rad"] = float(np.mean(error[after])) if after.any() else math.nan

    k["fell_off"] = bool(terrain.segment_distance(k["final_plane"], run.position[-1]) > FALL_DISTANCE)

    if scenario.swim is not None:
        k.update(swim_kpis(run, params, scenario))

    s4 = sec4.compute(run, params, scenario.pitches, error, k["yaw_converge_s"], turn=scenario.turn)

    failures = [] if reached else ["did not reach the last plane"]
    if k["fell_off"]:
        failures.append("fell off")
    for key, bound in scenario.expect:
        value = k.get(key, s4.get(key, math.nan))
        ok = value <= bound if key in LOWER_IS_BETTER else value >= bound
        if not (isinstance(value, float) and math.isfinite(value) and ok):
            failures.append(f"{key} = {value:.3g} (bound {bound:g})")
    k["failures"] = failures
    k["success"] = not failures
    k.update(s4)
    k["sec4_failures"] = sec4.failures(k, params, scenario.pitches, sec4.paper_end())
    return k


def swim_kpis(run: Any, params: Params, scenario: Scenario) -> dict[str, float]:
    """The swim's figures (module docstring), from ground truth and the recorded mode, between the
    steps of huhr_eval.terrain_figures.swim_steps."""
    assert scenario.swim is not None
    t = np.asarray(run.t, dtype=float)
    contacts = np.asarray(run.in_contact, dtype=bool).sum(axis=1)
    position = np.asarray(run.position, dtype=float)
    steps = terrain_figures.swim_steps(run, scenario, params)
    take_off, lift_off, touch, pressed = (steps[k] for k in ("take_off", "lift_off", "touchdown", "pressed"))
    out = dict.fromkeys(("swim_lift_off_s", "landing_height_error_m", "landing_distance_error_m", "swim_to_pressed_s",
                         "landing_all_legs_s"), math.nan)
    if take_off is None:
        return out
    if lift_off is not None:
        out["swim_lift_off_s"] = float(t[lift_off] - t[take_off])
    if touch is not None:
        out["landing_height_error_m"] = float(abs(position[touch, 2] - params.swim.cruise_height))
        # how far from the ride height above the target plane it touched down (+: still above it)
        out["landing_distance_error_m"] = float(scenario.terrain.height_above(scenario.swim[1], position[touch]) - params.ride_height)
        six = np.flatnonzero(contacts[touch:] == 6)
        out["landing_all_legs_s"] = float(t[touch + six[0]] - t[touch]) if six.size else math.nan
    if pressed is not None:
        out["swim_to_pressed_s"] = float(t[pressed] - t[take_off])
    return out


TIMING_KEYS = ("wall_time_s", "real_time_factor")
"""Entries of a KPI table that depend on the machine, not on the run: kept out of kpis.json."""


def write_tables(out: Path, table: dict[str, Any]) -> None:
    """``out/kpis.json`` (the KPIs: identical for two runs of one scenario on one machine) and
    ``out/timing.json`` (wall time and real-time factor of this run)."""
    kpis = {key: value for key, value in table.items() if key not in TIMING_KEYS}
    (out / "kpis.json").write_text(json.dumps(kpis, indent=2) + "\n")
    timing = {key: table[key] for key in TIMING_KEYS if key in table}
    (out / "timing.json").write_text(json.dumps(timing, indent=2) + "\n")


class Evaluation(NamedTuple):
    """What ``evaluate`` gives: the KPI table and the figures it wrote."""

    table: dict[str, Any]
    figures: list[Path]


def evaluate(run: Any, params: Params, scenario: Scenario, out: Path, *, plant: str, wall_s: float, sim_s: float,
             extra: Mapping[str, Any] | None = None) -> Evaluation:
    """The evaluation of a run, in-process (``huhr sim``) or on the stack (``huhr run``): the KPI table
    (``compute``) with the plant's name, ``wall_time_s`` and ``real_time_factor`` (``sim_s`` of sim time
    over ``wall_s``), then ``extra``; writes it (``write_tables``) and the paper's figures
    (huhr_eval.figures.write_figures: ``run`` has the ``heading`` and ``pitch`` that Fig. 14 plots)
    and those of Sec. IV (``sec4_figures``)."""
    table = compute(run, params, scenario)
    table["plant"] = plant
    table["wall_time_s"] = wall_s
    table["real_time_factor"] = sim_s / wall_s
    table.update(extra or {})
    write_tables(out, table)
    paths = figures.write_figures(run, out, scenario.starts, terrain=scenario.terrain)
    paths += terrain_figures.write_terrain_figures(run, out, scenario, table, params)
    return Evaluation(table, paths + sec4_figures(run, params, scenario, table, out))


def sec4_figures(run: Any, params: Params, scenario: Scenario, table: Mapping[str, Any], out: Path) -> list[Path]:
    """The figures of Sec. IV beside the paper's (huhr_eval.figures.write_sec4_figures) of a run
    whose KPI table (``compute``) is ``table``."""
    s = sec4.series(run, params, scenario.pitches, float(table["yaw_converge_s"]), scenario.turn)
    return figures.write_sec4_figures(run, out, s, sec4.PAPER_TRANSITION_S, sec4.PAPER_YAW_BAND_RAD, params.gait.theta_s0)
