"""Sec. IV of the paper, figure by figure: what Figs. 13-16 show, measured on a run (evaluation:
ground truth and leg contacts allowed; no controller reads these).

Input: the per-step arrays huhr_eval.kpis reads (t, position, orientation, mode, wall_index,
stance, q_desired, thrust), the run's heading error and its ``yaw_converge_s``. ``series`` turns
them into the per-step quantities the paper's figures show; ``compute`` gives the keys below
(``kpis.compute`` adds them to every run's table); ``rows`` is the report's "Sec. IV, figure by
figure" table: per figure what is compared, the paper's value as its text gives it, ours, and
pass/fail with the tolerance the row names. Only the paper's text is at hand, not its plots: where
the text gives no number the row says so and judges against the equation or band it names.

Phases: the first transition (from plane 0 to plane 1) and the last plane climbed.

- floor: from ``yaw_converge_s`` to c1, the first step in TRANSITION;
- transition: from c1 to the settle, the first step after it whose plane angle lies within
  ``SETTLE_RAD`` of plane 1's pitch (the paper's 34-40 s, Figs. 14-16);
- wall: from the settle onto the last plane (after the last c1) to the end.

The plane angle is the angle of the body's belly normal (base_link z) in the world x-z plane,
measured from world up toward -x: atan2(-b_x, b_z). On a plane of pitch theta_bar it is theta_bar
whatever the heading in the plane (the heading turns the body about that normal), and it passes
through pi/2 smoothly, where asin(x_b . up) folds back.

| key | meaning |
| --- | --- |
| sec4_heading_max_error_rad | max \\|heading error\\| from yaw_converge_s to the end (Fig. 14, whole run) |
| sec4_heading_max_error_{floor,transition,wall}_rad | the same over one phase |
| sec4_approach_speed_mps | horizontal displacement on the floor over its time (yaw_converge_s to c1) |
| sec4_climb_speed_mps | displacement up the last plane, along its slope, over the wall phase's time |
| sec4_speed_ratio | sec4_climb_speed_mps / sec4_approach_speed_mps |
| sec4_pitch_rise_s | (t90 - t10) / 0.8 of the plane angle from plane 0's pitch to plane 1's: the equivalent linear ramp |
| sec4_pitch_max_drop_rad | largest fall of the plane angle below its running maximum, t10 to the settle (0: monotone) |
| sec4_pitch_overshoot_rad | how far the plane angle passes plane 1's pitch after c1 (0: never) |
| sec4_roll_peak_{floor,transition,wall}_rad | max \\|roll\\| over a phase (``plane_roll``: the lean of the body's lateral axis) |
| sec4_stance_shift_rad | per leg 1..6: the stance-window shift of the transition farthest from the floor's |
| sec4_stance_shift_front_rad | legs 1, 2: the higher of their lowest transition windows (both must go down) |
| sec4_stance_shift_rear_rad | legs 5, 6: the lower of their highest transition windows (both must go up) |
| sec4_stance_shift_wall_rad | largest \\|shift\\| of any leg's window on the wall ((18): none) |
| sec4_wall_vertical_press_share | wall: T1-T4's share of the thrust pressing the body onto the wall |
| sec4_wall_pitch_moment_nm | wall: median pitch moment of T1-T4 (paper frame, nose up positive) |
| sec4_wall_pitch_moment_positive_share | wall: share of the steps with that moment > 0 |
| sec4_transition_lateral_press_share | transition: T5-T8's share of the thrust pressing the body onto plane 1 |
| sec4_thrust_fluctuation_ratio | mean over T1..T8 of the std in the transition over the same on the wall |
| sec4_wall_drift_m | world y (along the wall, across the climb) at the end minus at the settle (Fig. 13b) |
| sec4_wall_drift_per_m | \\|sec4_wall_drift_m\\| per metre climbed over the wall phase |
| sec4_settle_s | time of the settle onto plane 1 (the transition's end by the plane angle) |
| sec4_failures | the rows of ``rows`` that fail |

Stance-window shift: the mean of wrap(q_d - pi) over one stance window (the steps of one
contiguous stance, v <= 0), minus the median of that leg's full floor windows. By (14) a stance
sweeps pi - Delta theta_i +- theta_s / 2 symmetrically in time, so the shift is -Delta theta_i
of (9) averaged over the window: the paper's "theta_c and theta_f decrease" (legs 1, 2 on wall 2,
Delta theta_i = theta_bar(2) - theta > 0) is a shift below 0, "increase" (legs 5, 6 on wall 1,
Delta theta_i = 0 - theta < 0) a shift above 0. The timing of the windows is the CPG's and
(14) leaves it alone; what Fig. 15 shows moving is the window in hip angle. A window belongs to
the transition when its middle lies between c1 and the settle.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from huhr_core.angles import wrap_to_pi
from huhr_core.frames import ROS_TO_PAPER
from huhr_core.geometry import N_LEGS, thrust_matrix
from huhr_core.mode import TRANSITION
from huhr_core.params import Params

# --- the paper's values (Sec. IV), each where its text gives it -----------------------------------
PAPER_C1_S = 34.0
"""Fig. 14's text: "the transition phase started at t=34s"."""
PAPER_TRANSITION_S = 6.0
"""Fig. 14's text: "... and lasted 6s"."""
PAPER_CLIMB_FROM_S = 40.0
"""Figs. 15-16's text: the transition is t = 34 s ~ 40 s; "After t = 40 s, the robot climbs up the wall 2"."""
PAPER_CLIMB_M = 1.8
"""Fig. 13's text: "climbing along the O_0Y_0 axis for 1.8m"."""
PAPER_YAW_BAND_RAD = 0.2
"""Fig. 14's text: "The tracking error of the yaw angle can converge to +-0.2rad"."""
PAPER_END_SPREAD_S = 10.0
"""s: the experiment's end is not in the text (the time axes of Figs. 14-16 are not at hand); the
``paper`` scenario's duration stands for it, taken as uncertain by this much either way."""

# --- the tolerances of the comparison (ours, each with its reason) -------------------------------
SETTLE_RAD = 0.1
"""rad: the transition ends when the plane angle comes this near the next plane's pitch."""
RISE_LOW, RISE_HIGH = 0.1, 0.9
"""Fractions of the change in pitch between which the rise is timed (then scaled to the whole ramp)."""
MONOTONE_RAD = 0.05
"""rad: a dip of the plane angle up to this (3 degrees, 3 % of a wall's change) still counts as monotone."""
OVERSHOOT_RAD = 0.05
"""rad: the plane angle may pass the wall's pitch by this much."""
SHIFT_MIN_RAD = 0.1
"""rad: a stance window counts as shifted when its mean hip angle moves by this much (ten times
the floor windows' own offset from pi, about 0.01 rad)."""
SHIFT_WALL_RAD = 0.05
"""rad: on the wall (18) has no Delta theta: the windows are back at the floor's to within this."""
SPEED_TOLERANCE = 0.25
"""Relative: a speed (or their ratio) within 25 % of the value of (2) passes."""
VERTICAL_SHARE_MIN = 0.9
"""On the wall "positive pressure on the leg is provided only by the vertical thrusters": at least 90 %."""
MOMENT_POSITIVE_MIN = 0.9
"""On the wall T1-T4 "generate a positive pitch moment": on at least 90 % of the steps."""
LATERAL_SHARE_MIN = 0.1
"""In the transition "both vertical and lateral thrusters are used": the lateral ones give at least 10 %."""
FLUCTUATION_MIN = 2.0
"""In the transition the inputs "fluctuate significantly", on the wall they are "essentially
stable": the transition's spread at least twice the wall's."""

FRONT = (0, 1)
REAR = (4, 5)

LOWER_IS_BETTER = frozenset({
    "sec4_heading_max_error_rad", "sec4_heading_max_error_floor_rad", "sec4_heading_max_error_transition_rad",
    "sec4_heading_max_error_wall_rad", "sec4_pitch_rise_s", "sec4_pitch_max_drop_rad", "sec4_pitch_overshoot_rad",
    "sec4_roll_peak_floor_rad", "sec4_roll_peak_transition_rad", "sec4_roll_peak_wall_rad", "sec4_stance_shift_wall_rad",
    "sec4_wall_drift_per_m",
})
"""The keys a scenario's ``expect`` bounds from above (huhr_eval.kpis.LOWER_IS_BETTER); the others from below."""


@dataclass(frozen=True)
class Window:
    """One stance window of one leg: steps [start, end), its hip-angle range and its shift."""

    leg: int
    start: int
    end: int
    touchdown: float  # q_d - pi at the first step (theta_c - pi), rad
    liftoff: float  # q_d - pi at the last step (theta_f - pi), rad
    mean: float  # mean of wrap(q_d - pi) over the window, rad


@dataclass(frozen=True)
class Series:
    """Per-step quantities of Figs. 13-16 and the phase boundaries (step indices; None: no such phase)."""

    t: np.ndarray
    plane_angle: np.ndarray  # rad, module docstring
    roll: np.ndarray  # rad, plane_roll
    press_vertical: np.ndarray  # N, T1-T4's thrust along the inward normal of the plane the step is judged on
    press_lateral: np.ndarray  # N, the same of T5-T8
    moment_vertical: np.ndarray  # N m, pitch moment of T1-T4 (paper frame, nose up positive)
    windows: tuple[Window, ...]
    floor_shift: np.ndarray  # (6,) rad, median shift of each leg's full floor windows (nan: none)
    floor_from: int | None  # yaw_converge_s
    c1: int | None  # first step in TRANSITION
    settle: int | None  # transition's end by the plane angle
    wall_from: int | None  # settle onto the last plane
    pitch_from: float  # rad, plane 0
    pitch_to: float  # rad, plane 1 (plane 0 when there is one plane)
    pitch_last: float  # rad, the last plane


def _rotations(orientation: np.ndarray) -> np.ndarray:
    """(N, 3, 3) world-from-body rotations of base_link-in-ENU quaternions (x, y, z, w)."""
    return Rotation.from_quat(np.asarray(orientation, dtype=float)).as_matrix()


def plane_angle(rotations: np.ndarray) -> np.ndarray:
    """atan2(-b_x, b_z) of the belly normal b = base_link z in the world (module docstring)."""
    return np.arctan2(-rotations[:, 0, 2], rotations[:, 2, 2])


def plane_roll(rotations: np.ndarray) -> np.ndarray:
    """asin(y_b . n) with n the normal of the plane through the crease axis (world y) that holds the
    body's forward axis x_b, of pitch atan2(x_b,z, x_b,x): on a plane, whatever the heading, the
    roll the controller's (16) uses (huhr_core.attitude.BodyAttitude.roll); between two planes, the
    lean about the body's own forward axis (the nearer plane's normal would shrink it by the cosine
    of the pitch between them, to 0.71 at 45 degrees)."""
    pitch = np.arctan2(rotations[:, 2, 0], rotations[:, 0, 0])
    return np.arcsin(np.clip(-rotations[:, 0, 1] * np.sin(pitch) + rotations[:, 2, 1] * np.cos(pitch), -1.0, 1.0))


def press_and_moment(rotations: np.ndarray, thrust: np.ndarray, c_t: np.ndarray, judged_pitch: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(vertical press, lateral press, vertical pitch moment) per step: the force of T1-T4 and of
    T5-T8 (C_T of (1), paper frame) along the inward normal of the plane of pitch ``judged_pitch``
    in the body, and the pitch moment (row M_z of (1), nose up positive) of T1-T4."""
    n_world = np.column_stack([-np.sin(judged_pitch), np.zeros_like(judged_pitch), np.cos(judged_pitch)])
    n_ros = np.einsum("nji,nj->ni", rotations, n_world)  # R^T n: the outward normal in base_link
    inward = -(n_ros @ ROS_TO_PAPER.T)
    thrust = np.asarray(thrust, dtype=float)
    f_vertical = thrust[:, :4] @ c_t[:3, :4].T
    f_lateral = thrust[:, 4:] @ c_t[:3, 4:].T
    return (np.einsum("ni,ni->n", f_vertical, inward), np.einsum("ni,ni->n", f_lateral, inward), thrust[:, :4] @ c_t[5, :4])


def stance_windows(stance: np.ndarray, q_desired: np.ndarray) -> list[Window]:
    """Every full stance window of every leg (not the ones cut by the record's start or end)."""
    stance = np.asarray(stance, dtype=bool)
    q = np.asarray(q_desired, dtype=float)
    n = len(stance)
    out = []
    for leg in range(stance.shape[1]):
        edges = np.flatnonzero(np.diff(np.concatenate([[0], stance[:, leg].astype(int), [0]])))
        for a, b in zip(edges[0::2], edges[1::2]):
            if a == 0 or b >= n or b - a < 2:
                continue
            rel = wrap_to_pi(q[a:b, leg] - math.pi)
            out.append(Window(leg, int(a), int(b), float(rel[0]), float(rel[-1]), float(np.mean(rel))))
    return out


def _first(mask: np.ndarray, start: int = 0) -> int | None:
    hit = np.flatnonzero(mask[start:])
    return int(hit[0]) + start if hit.size else None


def series(run: Any, params: Params, pitches: Sequence[float], yaw_converge_s: float, turn: float = 0.0) -> Series:
    """The per-step quantities and phases of a run (module docstring) on planes of ``pitches``,
    their edges turned ``turn`` about world z (huhr_core.terrain: measured in the terrain's frame)."""
    t = np.asarray(run.t, dtype=float)
    mode, wall = np.asarray(run.mode), np.asarray(run.wall_index, dtype=int)
    rot = _rotations(run.orientation)
    if turn:
        c, s_ = math.cos(turn), math.sin(turn)
        rot = np.array([[c, s_, 0.0], [-s_, c, 0.0], [0.0, 0.0, 1.0]]) @ rot  # R_z(-turn) R
    angle = plane_angle(rot)
    roll = plane_roll(rot)
    trans = np.flatnonzero(mode == TRANSITION)
    c1 = int(trans[0]) if trans.size else None
    p_from, p_to, p_last = float(pitches[0]), float(pitches[min(1, len(pitches) - 1)]), float(pitches[-1])
    settle = _first(angle >= p_to - SETTLE_RAD, c1) if c1 is not None else None
    if c1 is not None and len(pitches) > 2:  # onto the last plane: after the last transition's start
        starts = trans[np.concatenate([[True], np.diff(trans) > 1])]
        wall_from = _first(angle >= p_last - SETTLE_RAD, int(starts[-1]))
    else:
        wall_from = settle
    floor_from = _first(t >= yaw_converge_s) if math.isfinite(yaw_converge_s) else None
    # each step judged on the plane it presses onto: plane 0 before c1, plane 1 in the transition, then the one it stands on
    judged = np.asarray(pitches, dtype=float)[wall]
    c_t = thrust_matrix(params)
    press_v, press_l, moment_v = press_and_moment(rot, run.thrust, c_t, judged)
    q_desired = getattr(run, "q_desired", None)
    windows = tuple(stance_windows(run.stance, q_desired)) if q_desired is not None and len(q_desired) == len(t) else ()
    end_floor = c1 if c1 is not None else len(t)
    floor_shift = np.full(N_LEGS, math.nan)
    for leg in range(N_LEGS):
        mine = [w.mean for w in windows if w.leg == leg and w.end <= end_floor]
        if mine:
            floor_shift[leg] = float(np.median(mine))
    return Series(t, angle, roll, press_v, press_l, moment_v, windows, floor_shift, floor_from, c1, settle, wall_from,
                  p_from, p_to, p_last)


def crossing_time(t: np.ndarray, x: np.ndarray, level: float, start: int) -> float:
    """Time at which x first reaches ``level`` rising at or after step ``start``, linearly
    interpolated between the steps; nan when it never does."""
    k = _first(x >= level, start)
    if k is None:
        return math.nan
    if k == 0 or k == start or x[k] == x[k - 1]:
        return float(t[k])
    return float(t[k - 1] + (level - x[k - 1]) * (t[k] - t[k - 1]) / (x[k] - x[k - 1]))


def pitch_rise(t: np.ndarray, angle: np.ndarray, c1: int, p_from: float, p_to: float) -> tuple[float, float]:
    """(duration of the equivalent linear ramp, largest dip below the running maximum) of the
    plane angle's rise from ``p_from`` to ``p_to`` after c1 (a ramp of 6 s gives 6 s, 0). The rise
    is timed from the last step below the low level before the high level is first reached (the
    pitch may start to rise before c1) to that first reach; the dip is measured from there to the
    settle."""
    change = p_to - p_from
    low, high = p_from + RISE_LOW * change, p_from + RISE_HIGH * change
    k_high = _first(angle >= high, c1)
    if k_high is None:
        return math.nan, math.nan
    below = np.flatnonzero(angle[: k_high + 1] < low)
    k_low = int(below[-1]) if below.size else 0
    t_low = crossing_time(t, angle, low, k_low)
    t_high = crossing_time(t, angle, high, k_low)
    k_end = _first(angle >= p_to - SETTLE_RAD, c1)
    span = angle[k_low : (k_end if k_end is not None else len(angle)) + 1]
    drop = float(np.max(np.maximum.accumulate(span) - span)) if span.size else math.nan
    return (t_high - t_low) / (RISE_HIGH - RISE_LOW), drop


def _max_abs(x: np.ndarray, a: int | None, b: int | None) -> float:
    if a is None or b is None or b <= a:
        return math.nan
    return float(np.max(np.abs(x[a:b])))


def _share(part: np.ndarray, other: np.ndarray) -> float:
    total = float(np.sum(np.abs(part) + np.abs(other)))
    return float(np.sum(part)) / total if total > 0.0 else math.nan


def stance_shifts(s: Series) -> dict[str, Any]:
    """sec4_stance_shift_* (module docstring)."""
    out: dict[str, Any] = {}
    per_leg = [math.nan] * N_LEGS
    lows, highs = [math.nan] * N_LEGS, [math.nan] * N_LEGS
    if s.c1 is not None and s.settle is not None:
        for leg in range(N_LEGS):
            shifts = [w.mean - s.floor_shift[leg] for w in s.windows
                      if w.leg == leg and s.c1 <= (w.start + w.end - 1) // 2 <= s.settle]
            if shifts:
                lows[leg], highs[leg] = min(shifts), max(shifts)
                per_leg[leg] = max(shifts, key=abs)
    out["sec4_stance_shift_rad"] = [float(x) for x in per_leg]
    out["sec4_stance_shift_front_rad"] = float(max(lows[i] for i in FRONT)) if not any(math.isnan(lows[i]) for i in FRONT) else math.nan
    out["sec4_stance_shift_rear_rad"] = float(min(highs[i] for i in REAR)) if not any(math.isnan(highs[i]) for i in REAR) else math.nan
    wall = [abs(w.mean - s.floor_shift[w.leg]) for w in s.windows if s.wall_from is not None and w.start >= s.wall_from]
    out["sec4_stance_shift_wall_rad"] = float(max(wall)) if wall else math.nan
    return out


def compute(run: Any, params: Params, pitches: Sequence[float], heading_error: np.ndarray, yaw_converge_s: float,
            s: Series | None = None, turn: float = 0.0) -> dict[str, Any]:
    """The sec4_* keys of the module docstring (without sec4_failures: ``rows`` judges them)."""
    s = s if s is not None else series(run, params, pitches, yaw_converge_s, turn)
    t, n = s.t, len(s.t)
    pos = np.asarray(run.position, dtype=float)
    if turn:  # in the terrain's frame, as the rotations of ``series``
        c, s_ = math.cos(turn), math.sin(turn)
        pos = pos @ np.array([[c, s_, 0.0], [-s_, c, 0.0], [0.0, 0.0, 1.0]]).T
    err = np.asarray(heading_error, dtype=float)
    end_floor = s.c1 if s.c1 is not None else n
    k: dict[str, Any] = {}
    k["sec4_heading_max_error_rad"] = _max_abs(err, s.floor_from, n)
    k["sec4_heading_max_error_floor_rad"] = _max_abs(err, s.floor_from, end_floor)
    k["sec4_heading_max_error_transition_rad"] = _max_abs(err, s.c1, s.settle)
    k["sec4_heading_max_error_wall_rad"] = _max_abs(err, s.wall_from, n)

    approach = climb = math.nan
    if s.floor_from is not None and end_floor - 1 > s.floor_from:
        a, b = s.floor_from, end_floor - 1
        approach = float(np.linalg.norm(pos[b, :2] - pos[a, :2]) / (t[b] - t[a]))
    up = np.array([math.cos(s.pitch_last), 0.0, math.sin(s.pitch_last)])
    climbed = math.nan
    if s.wall_from is not None and n - 1 > s.wall_from:
        climbed = float((pos[-1] - pos[s.wall_from]) @ up)
        climb = climbed / float(t[-1] - t[s.wall_from])
    k["sec4_approach_speed_mps"] = approach
    k["sec4_climb_speed_mps"] = climb
    k["sec4_speed_ratio"] = climb / approach if approach > 0.0 else math.nan

    rise = drop = overshoot = math.nan
    if s.c1 is not None and s.pitch_to != s.pitch_from:
        rise, drop = pitch_rise(t, s.plane_angle, s.c1, s.pitch_from, s.pitch_to)
        overshoot = max(0.0, float(np.max(s.plane_angle[s.c1 :])) - s.pitch_to) if len(pitches) == 2 else math.nan
    k["sec4_pitch_rise_s"] = rise
    k["sec4_pitch_max_drop_rad"] = drop
    k["sec4_pitch_overshoot_rad"] = overshoot
    k["sec4_roll_peak_floor_rad"] = _max_abs(s.roll, s.floor_from, end_floor)
    k["sec4_roll_peak_transition_rad"] = _max_abs(s.roll, s.c1, s.settle)
    k["sec4_roll_peak_wall_rad"] = _max_abs(s.roll, s.wall_from, n)
    k.update(stance_shifts(s))

    wall = slice(s.wall_from, n) if s.wall_from is not None and n - s.wall_from > 1 else None
    trans = slice(s.c1, s.settle) if s.c1 is not None and s.settle is not None and s.settle - s.c1 > 1 else None
    thrust = np.asarray(run.thrust, dtype=float)
    k["sec4_wall_vertical_press_share"] = _share(s.press_vertical[wall], s.press_lateral[wall]) if wall else math.nan
    k["sec4_wall_pitch_moment_nm"] = float(np.median(s.moment_vertical[wall])) if wall else math.nan
    k["sec4_wall_pitch_moment_positive_share"] = float(np.mean(s.moment_vertical[wall] > 0.0)) if wall else math.nan
    k["sec4_transition_lateral_press_share"] = _share(s.press_lateral[trans], s.press_vertical[trans]) if trans else math.nan
    spread_wall = float(np.mean(np.std(thrust[wall], axis=0))) if wall else math.nan
    spread_trans = float(np.mean(np.std(thrust[trans], axis=0))) if trans else math.nan
    k["sec4_thrust_fluctuation_ratio"] = spread_trans / spread_wall if spread_wall > 0.0 else math.nan

    drift = float(pos[-1, 1] - pos[s.wall_from, 1]) if wall else math.nan
    k["sec4_wall_drift_m"] = drift
    k["sec4_wall_drift_per_m"] = abs(drift) / climbed if wall and climbed > 0.0 else math.nan
    k["sec4_settle_s"] = float(t[s.settle]) if s.settle is not None else math.nan
    return k


# --- the figure-by-figure table -----------------------------------------------------------------------


@dataclass(frozen=True)
class Row:
    """One row of the report's "Sec. IV, figure by figure" table."""

    figure: str
    what: str
    paper: str
    ours: str
    verdict: str  # "pass", "fail" or "n/a" (no value: the run has no such phase)


@dataclass(frozen=True)
class _Check:
    figure: str
    what: str
    key: str
    unit: str
    paper: str
    passes: Callable[[float], bool]


def paper_climb_speed(end_s: float) -> tuple[float, float, float]:
    """(m/s) the paper's climbing speed, 1.8 m from t = 40 s to an end of ``end_s``, and its
    range for an end ``PAPER_END_SPREAD_S`` earlier or later."""
    def speed(end: float) -> float:
        return PAPER_CLIMB_M / (end - PAPER_CLIMB_FROM_S)

    return speed(end_s), speed(end_s + PAPER_END_SPREAD_S), speed(end_s - PAPER_END_SPREAD_S)


def gait_speed(params: Params) -> float:
    """m/s: the no-slip speed of the tripod by (2): each tripod's stance moves the hips l_x(theta_s0),
    two stances per period 1 / omega of (12)."""
    from huhr_core.leg import hip_displacement  # scipy.optimize: not at import, which `huhr --help` does

    l_x, _ = hip_displacement(params.gait.theta_s0, params.legs.radius)
    return 2.0 * l_x * params.cpg.omega


def _checks(params: Params, pitches: Sequence[float], paper_end_s: float) -> list[_Check]:
    change = float(pitches[min(1, len(pitches) - 1)] - pitches[0])
    v_paper, v_low, v_high = paper_climb_speed(paper_end_s)
    v_gait = gait_speed(params)
    period = 1.0 / params.cpg.omega
    band = PAPER_YAW_BAND_RAD
    tol = SPEED_TOLERANCE
    drift_bound = math.tan(band)
    return [
        _Check("Fig. 13", "climbed up the wall (climb_height_m)", "climb_height_m", "m",
               f"{PAPER_CLIMB_M:g} m (text of Fig. 13); pass: at least as far", lambda v: v >= PAPER_CLIMB_M),
        _Check("Fig. 13", "climbing speed on the wall (sec4_climb_speed_mps)", "sec4_climb_speed_mps", "m/s",
               f"{PAPER_CLIMB_M:g} m from t = {PAPER_CLIMB_FROM_S:g} s to the end, {paper_end_s:g} s as `paper` takes it "
               f"(the axes of Figs. 14-16 are not in the text): {v_paper:.3f} m/s, {v_low:.3f}-{v_high:.3f} for an end "
               f"+-{PAPER_END_SPREAD_S:g} s; pass: >= {v_low:.3f}", lambda v: v >= v_low),
        _Check("Fig. 13(b)", "approach speed on the floor (sec4_approach_speed_mps)", "sec4_approach_speed_mps", "m/s",
               f"no number (the floor path of Fig. 13b is not in the text); (2) without slip at theta_s0 and omega: "
               f"{v_gait:.3f} m/s; pass: within {tol:.0%}", lambda v: abs(v / v_gait - 1.0) <= tol),
        _Check("Fig. 13 / (2)", "climbing over approach speed (sec4_speed_ratio)", "sec4_speed_ratio", "-",
               f"1: the same gait on both planes, (2) on either; pass: within {tol:.0%}", lambda v: abs(v - 1.0) <= tol),
        _Check("Fig. 13(b)", "lateral drift on the wall per metre climbed (sec4_wall_drift_per_m)", "sec4_wall_drift_per_m", "m/m",
               f"no number in the text; a heading inside Fig. 14's +-{band:g} rad drifts at most tan {band:g} = "
               f"{drift_bound:.3f}; pass: <= {drift_bound:.3f}", lambda v: v <= drift_bound),
        _Check("Fig. 14", "max |heading error| after convergence, whole run (sec4_heading_max_error_rad)",
               "sec4_heading_max_error_rad", "rad", f"+-{band:g} rad (text of Fig. 14); pass: <= {band:g}", lambda v: v <= band),
        _Check("Fig. 14", "transition starts, c1 (transition_start_s)", "transition_start_s", "s",
               f"{PAPER_C1_S:g} s (text of Fig. 14); pass: within one gait period, {period:g} s", lambda v: abs(v - PAPER_C1_S) <= period),
        _Check("Fig. 14", "transition lasts, c1 to c2 (transition_duration_s)", "transition_duration_s", "s",
               f"{PAPER_TRANSITION_S:g} s (text of Fig. 14); pass: <= {PAPER_TRANSITION_S:g}", lambda v: v <= PAPER_TRANSITION_S),
        _Check("Fig. 14", f"pitch {pitches[0]:.2f} -> {pitches[0] + change:.2f} rad: equivalent ramp (sec4_pitch_rise_s)",
               "sec4_pitch_rise_s", "s", f"{PAPER_TRANSITION_S:g} s, the transition of Fig. 14; pass: <= {PAPER_TRANSITION_S:g}",
               lambda v: v <= PAPER_TRANSITION_S),
        _Check("Fig. 14", "pitch monotone in the transition: largest dip (sec4_pitch_max_drop_rad)", "sec4_pitch_max_drop_rad", "rad",
               f"no number (\"varying with the angle of the wall\"); pass: <= {MONOTONE_RAD:g}", lambda v: v <= MONOTONE_RAD),
        _Check("Fig. 14", "pitch overshoot past the wall (sec4_pitch_overshoot_rad)", "sec4_pitch_overshoot_rad", "rad",
               f"no number; pass: <= {OVERSHOOT_RAD:g}", lambda v: v <= OVERSHOOT_RAD),
        _Check("Sec. IV / (16)", "peak |roll| in the transition (sec4_roll_peak_transition_rad)", "sec4_roll_peak_transition_rad",
               "rad", f"no number (\"the attitude slightly fluctuates\"; (16) with k_phi = 10 damps it); pass: <= {band:g}, "
               "Fig. 14's band", lambda v: v <= band),
        _Check("Fig. 15", "legs 1, 2: stance windows shift down in the transition (sec4_stance_shift_front_rad)",
               "sec4_stance_shift_front_rad", "rad", f"theta_c, theta_f decrease (Delta theta_i > 0 by (9)); pass: in "
               f"[-{change + SHIFT_MIN_RAD:.2f}, -{SHIFT_MIN_RAD:g}]", lambda v: -change - SHIFT_MIN_RAD <= v <= -SHIFT_MIN_RAD),
        _Check("Fig. 15", "legs 5, 6: stance windows shift up in the transition (sec4_stance_shift_rear_rad)",
               "sec4_stance_shift_rear_rad", "rad", f"theta_c, theta_f increase (Delta theta_i < 0 by (9)); pass: in "
               f"[{SHIFT_MIN_RAD:g}, {change + SHIFT_MIN_RAD:.2f}]", lambda v: SHIFT_MIN_RAD <= v <= change + SHIFT_MIN_RAD),
        _Check("Fig. 15 / (18)", "stance windows on the wall back at the floor's (sec4_stance_shift_wall_rad)",
               "sec4_stance_shift_wall_rad", "rad", f"0: (18) has no Delta theta; pass: <= {SHIFT_WALL_RAD:g}",
               lambda v: v <= SHIFT_WALL_RAD),
        _Check("Fig. 16", "wall: T1-T4's share of the pressing thrust (sec4_wall_vertical_press_share)",
               "sec4_wall_vertical_press_share", "-", f"1 (\"provided only by the vertical thrusters\"); pass: >= {VERTICAL_SHARE_MIN:g}",
               lambda v: v >= VERTICAL_SHARE_MIN),
        _Check("Fig. 16", "wall: steps with a positive pitch moment of T1-T4 (sec4_wall_pitch_moment_positive_share)",
               "sec4_wall_pitch_moment_positive_share", "-", f"all (\"a positive pitch moment\"); pass: >= {MOMENT_POSITIVE_MIN:g}",
               lambda v: v >= MOMENT_POSITIVE_MIN),
        _Check("Fig. 16", "transition: T5-T8's share of the thrust pressing onto the wall (sec4_transition_lateral_press_share)",
               "sec4_transition_lateral_press_share", "-", f"> 0 (\"both vertical and lateral thrusters\"); pass: >= {LATERAL_SHARE_MIN:g}",
               lambda v: v >= LATERAL_SHARE_MIN),
        _Check("Fig. 16", "thrust spread, transition over wall (sec4_thrust_fluctuation_ratio)", "sec4_thrust_fluctuation_ratio", "-",
               f"> 1 (\"fluctuates significantly\", then \"essentially stable\"); pass: >= {FLUCTUATION_MIN:g}",
               lambda v: v >= FLUCTUATION_MIN),
    ]


def rows(table: dict[str, Any], params: Params, pitches: Sequence[float], paper_end_s: float) -> list[Row]:
    """The figure-by-figure table of a KPI table (``kpis.compute``'s): "n/a" where the run has no
    value (no transition, no wall) and, on a scenario of one plane, in every row but the floor's;
    ``paper_end_s``: the experiment's end (``paper_end``)."""
    out = []
    floor_rows = ("sec4_approach_speed_mps", "sec4_heading_max_error_rad")
    for c in _checks(params, pitches, paper_end_s):
        value = table.get(c.key, math.nan)
        finite = isinstance(value, float) and math.isfinite(value) and (len(pitches) > 1 or c.key in floor_rows)
        ours = (f"{value:.3f}" + ("" if c.unit == "-" else f" {c.unit}")) if finite else "n/a"
        verdict = ("pass" if c.passes(value) else "fail") if finite else "n/a"
        out.append(Row(c.figure, c.what, c.paper, ours, verdict))
    return out


def paper_end() -> float:
    """s: the experiment's end as the ``paper`` scenario takes it (its duration)."""
    from huhr_core.scenario import load_scenario

    return load_scenario("paper").duration


def failures(table: dict[str, Any], params: Params, pitches: Sequence[float], paper_end_s: float) -> list[str]:
    """``sec4_failures``: "FIGURE: WHAT = OURS" of each failing row."""
    return [f"{r.figure}: {r.what} = {r.ours}" for r in rows(table, params, pitches, paper_end_s) if r.verdict == "fail"]
