"""Figures of a run over a terrain of finite planes (huhr_core.terrain), beyond the paper (evaluation: ground truth allowed).

``write_terrain_figures`` writes, each only where it applies:

- fig_profile.png (more than one plane): the profile (s, z) with the planes as built (plane_box), the
  base_link trajectory coloured by mode, the edges marked concave or convex, each transition's start
  labelled with its crossing time.
- fig_edges.png (a transition): the body's pitch and the planes' pitches against time, each
  transition shaded in its edge kind's colour with its duration; the legs in contact and each leg's
  slip speed in stance contact.
- fig_turn.png (``turn`` != 0): top view with the turned wall's base line, and the heading relative
  to the wall normal against time.
- fig_swim.png (``swim``): z and the range to the target plane's surface against time with the swim's
  phases, the cruise and ride heights and the landing height error; the pitch and the legs in contact.

Input: a run's per-step arrays (an in-process Trace, or trace.npz / run.npz): t, position (N, 3),
orientation (N, 4, xyzw), mode, wall_index, in_contact (N, 6), stance (N, 6), slip (N, 6, m/s); the
scenario; and the run's KPI table (huhr_eval.kpis.compute), whose ``transitions`` ([[start, duration],
...]) and ``landing_height_error_m`` the figures write on. Ground truth attitude is
huhr_core.attitude.body_attitude with the terrain's turn.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from huhr_core.attitude import body_attitude
from huhr_core.mode import CLIMB, SWIM, TRANSITION
from huhr_core.params import Params
from huhr_core.scenario import Scenario
from huhr_core.terrain import CONCAVE, CONVEX, Terrain, plane_box
from huhr_eval.figures import DPI, _plt, _shade

SIZES: dict[str, tuple[float, float]] = {
    "fig_profile.png": (10.0, 4.5),
    "fig_edges.png": (9.0, 6.0),
    "fig_turn.png": (11.0, 4.5),
    "fig_swim.png": (9.0, 6.0),
}
"""inches of each figure; at DPI it is SIZES * DPI pixels."""
CAPTIONS: dict[str, tuple[str, str]] = {
    "fig_profile.png": (
        "Beyond the paper: the terrain's profile",
        "The planes in the vertical plane of travel (s along the travel axis, z up), drawn as the simulator builds them, "
        "with base_link's path coloured by mode (CLIMB, TRANSITION, SWIM); each edge is marked concave (the pitch rises "
        "onto the next plane) or convex (it falls), and each transition's start T1, T2, ... with its crossing time."),
    "fig_edges.png": (
        "Beyond the paper: crossing the edges",
        "The body's pitch (ground truth) against the pitch of the plane the mode switcher is on, each transition shaded "
        "in its edge's colour (concave red, convex purple) with its duration; below, the legs in contact and each leg's "
        "slip speed in stance contact, to show where the crossing slips."),
    "fig_turn.png": (
        "Beyond the paper: a turned wall",
        "Top view with the turned wall's base line and its normal, and the heading relative to the wall normal (0: "
        "square to the wall; dashed: world +x, the start heading) on the plane the mode says (in a transition the "
        "nearer by pitch), transitions shaded."),
    "fig_swim.png": (
        "Beyond the paper: the swim",
        "z of base_link and its range to the target plane's surface with the swim (SWIM shaded) from take-off through "
        "lift-off (no leg in contact) and touchdown (the first contact after it) to pressed (the switcher climbs), the "
        "cruise height (dashed) and the ride height (dotted), the landing height error in the title; below, the pitch "
        "and the legs in contact."),
}
"""(title, caption) of each figure, for a report that shows those written."""
MODE_STYLE = {CLIMB: ("CLIMB", "tab:blue"), TRANSITION: ("TRANSITION", "tab:orange"), SWIM: ("SWIM", "tab:green")}
EDGE_STYLE = {CONCAVE: ("concave", "tab:red"), CONVEX: ("convex", "tab:purple"), 0: ("edge unknown", "0.6")}
MARGIN = 0.5
"""m: room around the trajectory and the edges in the profile and the top view."""


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of each run of True in ``mask``."""
    idx = np.flatnonzero(np.diff(np.concatenate([[0], np.asarray(mask, dtype=int), [0]])))
    return [(int(a), int(b) - 1) for a, b in zip(idx[0::2], idx[1::2])]


def _fmt(value: Any, unit: str, digits: int = 2) -> str:
    """``value`` with its unit, or "n/a" when it is missing or not a finite number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return "n/a"
    return f"{v:.{digits}f} {unit}" if math.isfinite(v) else "n/a"


def transitions(run: Any, table: Mapping[str, Any], terrain: Terrain) -> list[tuple[float, float, int]]:
    """(start s, duration s, edge kind) of each transition: the KPI table's ``transitions`` (the
    mode's TRANSITION runs when the table has none). The kind is the edge onto the plane the
    transition ran under (wall_index at its start: CONCAVE, CONVEX, or 0 where that is no edge);
    entries that are not two numbers are left out, a NaN duration stays NaN."""
    t = np.asarray(run.t, dtype=float)
    mode = np.asarray(run.mode)
    wall = np.asarray(run.wall_index)
    rows: list[tuple[float, float]] = []
    listed = table.get("transitions")
    if isinstance(listed, Sequence) and not isinstance(listed, str) and len(listed):
        for entry in listed:
            try:
                start, duration = float(entry[0]), float(entry[1])
            except (TypeError, ValueError, IndexError):
                continue
            if math.isfinite(start):
                rows.append((start, duration))
    elif t.size:
        rows = [(float(t[a]), float(t[min(b + 1, t.size - 1)] - t[a])) for a, b in _runs(mode == TRANSITION)]
    out = []
    for start, duration in rows:
        kind = 0
        if t.size:
            k = int(wall[min(int(np.searchsorted(t, start)), t.size - 1)])
            if 0 < k < len(terrain.planes):
                kind = terrain.edge_kind(k - 1)
        out.append((start, duration, kind))
    return out


def body_pitch(run: Any, turn: float, past_vertical: bool = False) -> np.ndarray:
    """rad: the body's pitch from ground truth (body_attitude(q, 0, turn, past_vertical).pitch) per
    step; ``past_vertical``: the terrain has a plane beyond 90 degrees."""
    return np.array([body_attitude(q, 0.0, turn, past_vertical).pitch for q in np.asarray(run.orientation, dtype=float)])


def plane_of_heading(run: Any, pitches: Sequence[float], pitch: np.ndarray) -> np.ndarray:
    """The plane each step's heading is taken on: the plane the mode says (wall_index in CLIMB);
    in a TRANSITION or a SWIM the nearer by pitch of the plane it left and the one it goes to."""
    mode, wall = np.asarray(run.mode), np.asarray(run.wall_index).astype(int)
    n_planes = len(pitches)
    wall = np.clip(wall, 0, n_planes - 1)
    origin = np.clip(wall - 1, 0, n_planes - 1)
    for a, _ in _runs(mode == SWIM):
        origin[mode == SWIM] = wall[a - 1] if a > 0 else 0
    out = wall.copy()
    between = (mode == TRANSITION) | (mode == SWIM)
    p = np.asarray(pitches, dtype=float)
    nearer_origin = np.abs(p[origin] - pitch) < np.abs(p[wall] - pitch)
    out[between & nearer_origin] = origin[between & nearer_origin]
    return out


def _shade_transitions(ax, rows: Sequence[tuple[float, float, int]], label: bool) -> None:
    """A band over each transition in its edge kind's colour, its duration written at the top."""
    seen: set[int] = set()
    for start, duration, kind in rows:
        name, colour = EDGE_STYLE[kind]
        if math.isfinite(duration):
            ax.axvspan(start, start + duration, color=colour, alpha=0.18, zorder=0,
                       label=f"{name} transition" if label and kind not in seen else None)
            seen.add(kind)
        else:
            ax.axvline(start, color=colour, lw=1, ls=":")
        if label:
            mid = start + 0.5 * duration if math.isfinite(duration) else start
            ax.text(mid, 0.97, _fmt(duration, "s"), transform=ax.get_xaxis_transform(), ha="center", va="top", fontsize=7,
                    color=colour)


def _by_mode(ax, x: np.ndarray, y: np.ndarray, mode: np.ndarray) -> None:
    """x against y, each run of one mode in its colour (each joined to the next step)."""
    labelled: set[int] = set()
    for value, (name, colour) in MODE_STYLE.items():
        for a, b in _runs(mode == value):
            stop = min(b + 2, x.size)
            ax.plot(x[a:stop], y[a:stop], color=colour, lw=1.6, label=name if value not in labelled else None)
            labelled.add(value)


def _fig_profile(run: Any, path: Path, scenario: Scenario, rows: Sequence[tuple[float, float, int]]) -> None:
    plt = _plt()
    terrain = scenario.terrain
    t = np.asarray(run.t, dtype=float)
    prof = np.array([terrain.profile_point(p) for p in np.asarray(run.position, dtype=float)])
    s, z = prof[:, 0], prof[:, 1]
    fig, ax = plt.subplots(figsize=SIZES[path.name])
    for k, plane in enumerate(terrain.planes):
        centre, (half_l, _, half_t) = plane_box(terrain, k)
        cs, cz, _ = terrain.profile_point(centre)
        d, n = np.array(plane.direction), np.array(plane.normal)
        c = np.array([cs, cz])
        corners = np.array([c + a * half_l * d + b * half_t * n for a, b in ((1, 1), (-1, 1), (-1, -1), (1, -1))])
        ax.fill(corners[:, 0], corners[:, 1], color="0.85", ec="0.55", lw=0.8, zorder=1, label="planes (as built)" if k == 0 else None)
        ax.plot(corners[:2, 0], corners[:2, 1], color="k", lw=1.8, zorder=2)
        begin = np.array([plane.start, plane.height])
        mid = begin + 0.5 * min(float(np.hypot(*(np.array(plane.end()) - begin))), 2.0) * d  # on the part in view
        ax.text(*(mid - 0.32 * n), f"plane {k}: {math.degrees(plane.pitch):g} deg", fontsize=7, color="0.3",
                zorder=3, ha="center", va="center", rotation=math.degrees(plane.pitch) if abs(plane.pitch) <= 0.5 * math.pi else 0.0,
                rotation_mode="anchor", clip_on=True)
    edge_pts = [terrain.planes[k + 1].start for k in range(len(terrain.planes) - 1)]
    edge_z = [terrain.planes[k + 1].height for k in range(len(terrain.planes) - 1)]
    shown: set[int] = set()
    for k in range(len(terrain.planes) - 1):
        kind = terrain.edge_kind(k)
        name, colour = EDGE_STYLE[kind]
        ax.plot(edge_pts[k], edge_z[k], "D", color=colour, ms=7, zorder=5, label=f"{name} edge" if kind not in shown else None)
        shown.add(kind)
        ax.annotate(f"{name} {math.degrees(terrain.change(k)):+g} deg", (edge_pts[k], edge_z[k]),
                    xytext=(-8 if kind == CONCAVE else 8, -4), textcoords="offset points", fontsize=7, color=colour,
                    ha="right" if kind == CONCAVE else "left", va="top")
    _by_mode(ax, s, z, np.asarray(run.mode))
    lines = []
    for j, (start, duration, kind) in enumerate(rows):
        i = min(int(np.searchsorted(t, start)), t.size - 1)
        ax.plot(s[i], z[i], "kx", ms=7, zorder=6, label="transition start" if j == 0 else None)
        ax.annotate(f"T{j + 1}", (s[i], z[i]), xytext=(-4, 6), textcoords="offset points", fontsize=8, ha="right",
                    color=EDGE_STYLE[kind][1], weight="bold")
        lines.append(f"T{j + 1} at {start:.1f} s ({EDGE_STYLE[kind][0]}): crossing {_fmt(duration, 's')}")
    if lines:
        ax.text(0.01, 0.98, "\n".join(lines), transform=ax.transAxes, fontsize=7, va="top", ha="left",
                bbox={"boxstyle": "round", "fc": "white", "ec": "0.7", "alpha": 0.9})
    xs = np.r_[s, edge_pts]
    zs = np.r_[z, edge_z]
    # the view: the trajectory and the edges (not the planes' full extent), widened to equal scales
    ax.ignore_existing_data_limits = True
    ax.update_datalim([(float(xs.min()) - MARGIN, float(zs.min()) - MARGIN), (float(xs.max()) + MARGIN, float(zs.max()) + MARGIN)])
    ax.margins(0.0)
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("s along the travel axis (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"{scenario.name}: profile, base_link by mode")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def _legs_and_slip(ax, run: Any, t: np.ndarray) -> None:
    """Legs in contact (left axis) and each leg's slip speed in stance contact (right axis)."""
    contact = np.asarray(run.in_contact, dtype=bool)
    ax.step(t, contact.sum(axis=1), where="post", color="0.35", lw=0.8, label="legs in contact")
    ax.set_ylim(-0.3, 6.6)
    ax.set_ylabel("legs in contact")
    right = ax.twinx()
    slip = np.where(contact & np.asarray(run.stance, dtype=bool), np.asarray(run.slip, dtype=float), np.nan)
    for leg in range(slip.shape[1]):
        right.plot(t, slip[:, leg], lw=0.7, label=f"leg {leg + 1}")
    right.set_ylabel("stance slip speed (m/s)")
    right.legend(fontsize=6, ncol=6, loc="upper right")
    ax.legend(fontsize=7, loc="upper left")


def _fig_edges(run: Any, path: Path, scenario: Scenario, rows: Sequence[tuple[float, float, int]], pitch: np.ndarray) -> None:
    plt = _plt()
    t = np.asarray(run.t, dtype=float)
    pitches = np.degrees(np.array(scenario.pitches))
    wall = np.clip(np.asarray(run.wall_index).astype(int), 0, len(pitches) - 1)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=SIZES[path.name], sharex=True)
    a1.plot(t, np.degrees(pitch), color="tab:blue", lw=1.2, label="body pitch (ground truth)")
    a1.step(t, pitches[wall], where="post", color="k", lw=1.0, ls="--", label="pitch of the plane (wall_index)")
    for p in np.unique(pitches):
        same = [str(k) for k, q in enumerate(pitches) if q == p]
        a1.axhline(p, color="0.6", lw=0.6, ls=":")
        a1.text(t[0], p, f" plane{'s' if len(same) > 1 else ''} {', '.join(same)}", fontsize=6, color="0.4", va="bottom")
    shown = np.r_[np.degrees(pitch), pitches]
    span = float(shown.max() - shown.min()) or 10.0
    a1.set_ylim(float(shown.min()) - 0.08 * span, float(shown.max()) + 0.2 * span)  # room for the durations at the top
    a1.set_ylabel("pitch (deg)")
    _shade_transitions(a1, rows, label=True)
    a1.legend(fontsize=7, loc="lower right")
    _shade_transitions(a2, rows, label=False)
    _legs_and_slip(a2, run, t)
    a2.set_xlabel("time (s)")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    a1.set_title(f"{scenario.name}: pitch over the edges; contact and slip")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def _fig_turn(run: Any, path: Path, scenario: Scenario, pitch: np.ndarray) -> None:
    plt = _plt()
    terrain = scenario.terrain
    t = np.asarray(run.t, dtype=float)
    pos = np.asarray(run.position, dtype=float)
    mode = np.asarray(run.mode)
    lateral = pos @ terrain.lateral
    fig, (a1, a2) = plt.subplots(1, 2, figsize=SIZES[path.name], gridspec_kw={"width_ratios": (1, 1.4)})
    lo, hi = float(lateral.min()) - 1.0, float(lateral.max()) + 1.0
    for k, plane in enumerate(terrain.planes[1:], start=1):
        a, b = terrain.world_point(plane.start, plane.height, lo), terrain.world_point(plane.start, plane.height, hi)
        name, colour = EDGE_STYLE[terrain.edge_kind(k - 1)]
        a1.plot([a[0], b[0]], [a[1], b[1]], color="k" if k == 1 else colour, lw=2.5 if k == 1 else 1.2, ls="-" if k == 1 else "--",
                label=f"wall base (turn {math.degrees(terrain.turn):+g} deg)" if k == 1 else f"{name} edge {k - 1}-{k}")
    base = terrain.world_point(terrain.planes[1].start, terrain.planes[1].height, float(np.median(lateral)))
    axis = terrain.axis
    a1.annotate("", base[:2] - 0.6 * axis[:2], base[:2], arrowprops={"arrowstyle": "->", "color": "0.3"})
    a1.text(*(base[:2] - 0.7 * axis[:2]), "wall normal", fontsize=7, color="0.3", ha="center")
    _by_mode(a1, pos[:, 0], pos[:, 1], mode)
    a1.plot(pos[0, 0], pos[0, 1], "go", ms=5, label="start")
    a1.plot(pos[-1, 0], pos[-1, 1], "rs", ms=5, label="end")
    a1.set_aspect("equal", adjustable="datalim")
    a1.set_xlabel("x (m)")
    a1.set_ylabel("y (m)")
    a1.set_title("top view")
    a1.legend(fontsize=7, loc="best")
    planes = plane_of_heading(run, scenario.pitches, pitch)
    heading = np.array([body_attitude(q, scenario.pitches[k], terrain.turn).heading
                        for q, k in zip(np.asarray(run.orientation, dtype=float), planes)])
    a2.plot(t, np.degrees(heading), lw=1.2, label="heading to the wall normal (ground truth)")
    a2.axhline(0.0, color="k", lw=0.8, ls=":", label="square to the wall")
    a2.axhline(-math.degrees(terrain.turn), color="0.5", lw=0.8, ls="--", label="world +x")
    _shade(a2, t, mode)
    a2.set_xlabel("time (s)")
    a2.set_ylabel("heading (deg)")
    a2.set_title("heading on the plane the mode says")
    a2.grid(alpha=0.3)
    a2.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def swim_steps(run: Any, scenario: Scenario | None = None, params: Params | None = None) -> dict[str, int | None]:
    """Step indices of a swim: take-off (first SWIM step), lift-off (first SWIM step with no leg in
    contact), touchdown (the first step after lift-off, in SWIM, with a contact: with ``scenario``
    and ``params``, only one with base_link within twice the ride height of the target plane, so
    that a leg brushing the floor again while lifting off is no landing) and pressed (the step after
    the last in SWIM, when the switcher climbs); None for each that does not happen. The kpis'
    swim figures (huhr_eval.kpis.swim_kpis) are measured between these steps."""
    mode = np.asarray(run.mode)
    swim = np.flatnonzero(mode == SWIM)
    out: dict[str, int | None] = dict.fromkeys(("take_off", "lift_off", "touchdown", "pressed"))
    if not swim.size:
        return out
    first, last = int(swim[0]), int(swim[-1])
    contacts = np.asarray(run.in_contact, dtype=bool).sum(axis=1)
    out["take_off"] = first
    free = np.flatnonzero(contacts[first:last + 1] == 0)
    if free.size:
        after = first + int(free[0])
        out["lift_off"] = after
        touching = contacts[after:last + 1] > 0
        if scenario is not None and params is not None and scenario.swim is not None:
            target, terrain = scenario.swim[1], scenario.terrain
            position = np.asarray(run.position, dtype=float)[after:last + 1]
            touching &= np.array([terrain.height_above(target, p) <= 2.0 * params.ride_height for p in position])
        touch = np.flatnonzero(touching)
        if touch.size:
            out["touchdown"] = after + int(touch[0])
    if last + 1 < mode.size:
        out["pressed"] = last + 1
    return out


def swim_events(run: Any, scenario: Scenario | None = None, params: Params | None = None) -> dict[str, float]:
    """s: the times of ``swim_steps``; NaN for each that does not happen."""
    t = np.asarray(run.t, dtype=float)
    return {k: math.nan if i is None else float(t[i]) for k, i in swim_steps(run, scenario, params).items()}


def swim_window(t: np.ndarray, events: Mapping[str, float]) -> tuple[float, float]:
    """s: the time span fig_swim shows: the run's start to a while after pressed (the swim and
    the start of the climb, a third of the swim's length and at least 5 s), or the whole run."""
    end = float(t[-1])
    if math.isfinite(events["pressed"]):
        end = min(end, events["pressed"] + max(5.0, (events["pressed"] - events["take_off"]) / 3.0))
    return float(t[0]), max(end, float(t[0]) + 1e-6)


def _fig_swim(run: Any, path: Path, scenario: Scenario, table: Mapping[str, Any], pitch: np.ndarray, params: Params | None) -> None:
    assert scenario.swim is not None
    plt = _plt()
    terrain = scenario.terrain
    target = scenario.swim[1]
    t = np.asarray(run.t, dtype=float)
    pos = np.asarray(run.position, dtype=float)
    mode = np.asarray(run.mode)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=SIZES[path.name], sharex=True)
    height = np.array([terrain.height_above(target, p) for p in pos])
    a1.plot(t, pos[:, 2], color="tab:blue", lw=1.2, label="z of base_link")
    a1.plot(t, height, color="tab:brown", lw=1.2, label=f"range to plane {target}'s surface")
    levels = []
    if params is not None:
        levels = [params.swim.cruise_height, params.ride_height]
        a1.axhline(levels[0], color="tab:blue", lw=0.9, ls="--", label="swim.cruise_height")
        a1.axhline(levels[1], color="tab:brown", lw=0.9, ls=":", label="ride_height")
    events = swim_events(run, scenario, params)
    lo, hi = swim_window(t, events)
    shown = (t >= lo) & (t <= hi)
    values = np.r_[pos[shown, 2], height[shown], levels]
    a1.set_xlim(lo, hi)
    a1.set_ylim(float(values.min()) - 0.1, float(values.max()) + 0.3)
    styles = {"take_off": "tab:green", "lift_off": "tab:olive", "touchdown": "tab:red", "pressed": "k"}
    for a in (a1, a2):
        for k, (first, last) in enumerate(_runs(mode == SWIM)):
            a.axvspan(t[first], t[last], color="tab:green", alpha=0.12, zorder=0, label="SWIM" if k == 0 and a is a1 else None)
        for name, colour in styles.items():
            if math.isfinite(events[name]):
                a.axvline(events[name], color=colour, lw=0.9, ls="-.", label=name.replace("_", "-") if a is a1 else None)
        a.grid(alpha=0.3)
    a1.set_ylabel("m")
    a1.legend(fontsize=7, loc="upper right", ncol=2)
    a1.set_title(f"{scenario.name}: swim to plane {target}; landing height error {_fmt(table.get('landing_height_error_m'), 'm', 3)}, "
                 f"above the ride height at touchdown {_fmt(table.get('landing_distance_error_m'), 'm', 3)}", fontsize=10)
    a2.plot(t, np.degrees(pitch), color="tab:blue", lw=1.2, label="body pitch (ground truth)")
    a2.set_ylabel("pitch (deg)")
    a2.legend(fontsize=7, loc="upper left")
    right = a2.twinx()
    right.step(t, np.asarray(run.in_contact, dtype=bool).sum(axis=1), where="post", color="0.35", lw=0.8, label="legs in contact")
    right.set_ylim(-0.3, 6.6)
    right.set_ylabel("legs in contact")
    right.legend(fontsize=7, loc="upper right")
    a2.set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def write_terrain_figures(run: Any, out: Path, scenario: Scenario, table: Mapping[str, Any], params: Params | None = None) -> list[Path]:
    """Write the figures of the module docstring that apply to ``scenario``; return their paths.

    ``table``: the run's KPI table (huhr_eval.kpis.compute); missing or non-finite entries are
    written as "n/a". ``params``: the run's parameters, for the cruise and ride heights drawn in
    fig_swim (left out without them). A run without steps writes nothing."""
    out = Path(out)
    t = np.asarray(run.t, dtype=float)
    if not t.size:
        return []
    out.mkdir(parents=True, exist_ok=True)
    terrain = scenario.terrain
    rows = transitions(run, table, terrain)
    has_transition = bool(rows) or bool(np.any(np.asarray(run.mode) == TRANSITION))
    pitch = body_pitch(run, terrain.turn, max(terrain.pitches) > 0.5 * math.pi)
    paths: list[Path] = []
    if len(terrain.planes) > 1:
        paths.append(out / "fig_profile.png")
        _fig_profile(run, paths[-1], scenario, rows)
    if has_transition:
        paths.append(out / "fig_edges.png")
        _fig_edges(run, paths[-1], scenario, rows, pitch)
    if terrain.turn != 0.0 and len(terrain.planes) > 1:
        paths.append(out / "fig_turn.png")
        _fig_turn(run, paths[-1], scenario, pitch)
    if scenario.swim is not None:
        paths.append(out / "fig_swim.png")
        _fig_swim(run, paths[-1], scenario, table, pitch, params)
    return paths

