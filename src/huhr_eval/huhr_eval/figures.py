"""Figures of a run, in the layout of the paper's Figs. 13-16, and beyond (evaluation: ground truth allowed).

``write_figures`` writes the paper's four (fig13_trajectory, fig14_yaw_pitch, fig15_hip_targets,
fig16_thrusts); ``write_sec4_figures`` three more beside them, of what huhr_eval.sec4 compares
(fig_sec4_transition, fig_sec4_stance, fig_sec4_thrust_split); ``write_contact_figure`` the normal
force, its friction margin and the slip per leg; ``write_saturation_figure`` the thrust use and
saturation per thruster. Each takes a run's per-step arrays (an in-process Trace, or run.npz of
``huhr run``) with ``heading`` and ``pitch`` (ground truth) added for Fig. 14.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from huhr_core.mode import TRANSITION
from huhr_core.terrain import Terrain

if TYPE_CHECKING:
    from huhr_eval.sec4 import Series

DPI = 90


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _shade(ax, t: np.ndarray, mode: np.ndarray) -> None:
    """Grey band over each transition (mode == TRANSITION)."""
    idx = np.flatnonzero(np.asarray(mode) == TRANSITION)
    if not idx.size:
        return
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts, ends = np.r_[idx[0], idx[breaks + 1]], np.r_[idx[breaks], idx[-1]]
    for k, (a, b) in enumerate(zip(starts, ends)):
        ax.axvspan(t[a], t[b], color="0.88", label="transition" if k == 0 else None, zorder=0)


def plane_segments(terrain: Terrain, x_min: float) -> list[tuple[float, float, float, float]]:
    """(s0, z0, s1, z1) of each plane's finite surface in the profile (huhr_core.terrain; s is world x
    when the terrain is not turned): the floor from x_min, an open-ended plane as the simulator builds it."""
    segs = []
    for k, plane in enumerate(terrain.planes):
        s0, z0 = plane.start, plane.height
        if k == 0:
            s0 = min(x_min, s0)
        s1, z1 = plane.end()
        segs.append((float(s0), float(z0), float(s1), float(z1)))
    return segs


def _fig13(trace, path: Path, plane_starts: Sequence[float], terrain: Terrain | None) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    plt = _plt()
    pos = np.asarray(trace.position, dtype=float)
    fig = plt.figure(figsize=(14, 4.6))
    grid = fig.add_gridspec(1, 3, width_ratios=(1.25, 1, 1))
    ax3 = fig.add_subplot(grid[0], projection="3d")
    ax_h = fig.add_subplot(grid[1])
    ax_v = fig.add_subplot(grid[2])
    for ax, (i, j) in ((ax_h, (0, 1)), (ax_v, (0, 2))):
        ax.plot(pos[:, i], pos[:, j], lw=1.2, label="base_link")
        ax.plot(pos[0, i], pos[0, j], "go", ms=5, label="start")
        ax.plot(pos[-1, i], pos[-1, j], "rs", ms=5, label="end")
    ax3.plot(pos[:, 0], pos[:, 1], pos[:, 2], lw=1.2)
    if terrain is not None:
        segs = plane_segments(terrain, float(pos[:, 0].min()) - 0.3)
        y0, y1 = float(pos[:, 1].min()) - 0.4, float(pos[:, 1].max()) + 0.4
        for k, (x0, z0, x1, z1) in enumerate(segs):
            ax_v.plot([x0, x1], [z0, z1], color="k", lw=2.5, label="planes" if k == 0 else None)
            quad = [[(x0, y0, z0), (x1, y0, z1), (x1, y1, z1), (x0, y1, z0)]]
            ax3.add_collection3d(Poly3DCollection(quad, alpha=0.18 if k else 0.10, facecolor="0.4", edgecolor="0.3"))
            if k:
                ax_h.axvline(x0, color="k", lw=2.5, label="wall base" if k == 1 else None)
        ax3.set_zlim(min(0.0, float(pos[:, 2].min())), max(float(pos[:, 2].max()), 0.5) + 0.2)
        ax_v.set_xlim(float(pos[:, 0].min()) - 0.5, float(pos[:, 0].max()) + 0.5)
    else:
        for x in plane_starts[1:]:
            ax_v.axvline(x, color="k", lw=2)
            ax_h.axvline(x, color="k", lw=2)
    ax3.set_xlabel("x (m)")
    ax3.set_ylabel("y (m)")
    ax3.set_zlabel("z (m)")
    ax3.zaxis.labelpad = -2
    ax3.set_title("(a) 3-D trajectory")
    ax_h.set_xlabel("x (m)")
    ax_h.set_ylabel("y (m)")
    ax_h.set_title("(b) horizontal plane")
    ax_v.set_xlabel("x (m)")
    ax_v.set_ylabel("z (m)")
    ax_v.set_title("(c) vertical plane")
    for ax in (ax_h, ax_v):
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def write_figures(trace, out: Path, plane_starts: Sequence[float] = (), terrain: Terrain | None = None) -> list[Path]:
    """Write fig13_trajectory.png, fig14_yaw_pitch.png, fig15_hip_targets.png, fig16_thrusts.png.

    With the ``terrain`` Fig. 13 draws the planes themselves (the floor and the
    walls in 3-D and in the vertical plane, the wall bases in the horizontal plane); without, a
    vertical line at each wall's start."""
    plt = _plt()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t = np.asarray(trace.t, dtype=float)
    paths = [out / "fig13_trajectory.png"]
    _fig13(trace, paths[-1], tuple(plane_starts), terrain)

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    heading = np.asarray(trace.heading, dtype=float)
    a1.plot(t, heading, label="heading in the plane")
    desired = np.asarray(getattr(trace, "desired_yaw", np.zeros_like(t)), dtype=float)
    a1.plot(t, desired, "k:", lw=1, label="desired")
    a1.plot(t, desired + 0.2, ls="--", color="0.5", lw=0.8, label="+-0.2 rad")
    a1.plot(t, desired - 0.2, ls="--", color="0.5", lw=0.8)
    a1.set_ylabel("yaw (rad)")
    a2.plot(t, trace.pitch)
    a2.set_ylabel("pitch (rad)")
    a2.set_xlabel("time (s)")
    for a in (a1, a2):
        _shade(a, t, trace.mode)
        a.grid(alpha=0.3)
    a1.legend(fontsize=7, ncol=4)
    fig.tight_layout()
    paths.append(out / "fig14_yaw_pitch.png")
    fig.savefig(paths[-1], dpi=DPI)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4))
    for i in range(6):
        ax.plot(t, np.mod(np.asarray(trace.q_desired)[:, i], 2 * np.pi), lw=0.7, label=f"leg {i + 1}")
    _shade(ax, t, trace.mode)
    ax.set_ylabel("q_d mod 2 pi (rad)")
    ax.set_xlabel("time (s)")
    ax.legend(ncol=7, fontsize=7)
    fig.tight_layout()
    paths.append(out / "fig15_hip_targets.png")
    fig.savefig(paths[-1], dpi=DPI)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4))
    for j in range(8):
        ax.plot(t, np.asarray(trace.thrust)[:, j], lw=0.7, label=f"T{j + 1}")
    _shade(ax, t, trace.mode)
    ax.set_ylabel("thrust (N)")
    ax.set_xlabel("time (s)")
    ax.legend(ncol=9, fontsize=7)
    fig.tight_layout()
    paths.append(out / "fig16_thrusts.png")
    fig.savefig(paths[-1], dpi=DPI)
    plt.close(fig)
    return paths


def contact_margin(trace, mu: float) -> np.ndarray:
    """1 - |f_t| / (mu N) per step and leg where the leg is in stance contact with N > 1 N, else NaN
    (the quantity of the KPI min_normal_force_margin)."""
    normal = np.asarray(trace.normal_force, dtype=float)
    tangential = np.asarray(trace.tangential_force, dtype=float)
    loaded = np.asarray(trace.in_contact, dtype=bool) & np.asarray(trace.stance, dtype=bool) & (normal > 1.0)
    margin = np.full(normal.shape, np.nan)
    margin[loaded] = 1.0 - tangential[loaded] / (mu * normal[loaded])
    return margin


def write_contact_figure(trace, out: Path, mu: float) -> Path:
    """fig_contacts.png: per leg, the normal force, its friction margin and the slip speed in stance."""
    plt = _plt()
    t = np.asarray(trace.t, dtype=float)
    stance = np.asarray(trace.in_contact, dtype=bool) & np.asarray(trace.stance, dtype=bool)
    margin = contact_margin(trace, mu)
    slip = np.where(stance, np.asarray(trace.slip, dtype=float), np.nan)
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    for i in range(6):
        a1.plot(t, np.asarray(trace.normal_force)[:, i], lw=0.6, label=f"leg {i + 1}")
        a2.plot(t, margin[:, i], lw=0.6)
        a3.plot(t, slip[:, i], lw=0.6)
    a1.set_ylabel("normal force N (N)")
    a2.axhline(0.0, color="r", lw=1, label="friction limit")
    a2.set_ylim(-0.5, 1.05)
    a2.set_ylabel(f"1 - |f_t| / (mu N), mu = {mu:g}")
    worst = np.nanmin(margin) if np.isfinite(margin).any() else float("nan")
    a2.set_title(f"normal-force margin in stance (worst {worst:.3f})", fontsize=9)
    a3.set_ylabel("slip speed in stance (m/s)")
    a3.set_xlabel("time (s)")
    for a in (a1, a2, a3):
        _shade(a, t, trace.mode)
        a.grid(alpha=0.3)
    a1.legend(ncol=7, fontsize=7)
    a2.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    path = Path(out) / "fig_contacts.png"
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def write_saturation_figure(trace, out: Path, limit: float) -> Path:
    """fig_saturation.png: |T_j| / limit per thruster, and when each thruster sits at its limit."""
    plt = _plt()
    t = np.asarray(trace.t, dtype=float)
    thrust = np.asarray(trace.thrust, dtype=float)
    saturated = np.asarray(trace.saturated, dtype=bool)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    for j in range(thrust.shape[1]):
        a1.plot(t, np.abs(thrust[:, j]) / limit, lw=0.6, label=f"T{j + 1}")
    a1.axhline(1.0, color="r", lw=1)
    a1.set_ylabel(f"|T_j| / {limit:g} N")
    a1.legend(ncol=9, fontsize=7)
    for j in range(thrust.shape[1]):  # a tick per saturated step: visible even for a single step
        a2.scatter(t[saturated[:, j]], np.full(int(saturated[:, j].sum()), j + 1), marker="|", s=60, color="r", lw=1)
    a2.set_ylim(thrust.shape[1] + 0.5, 0.5)
    a2.set_xlim(t[0], t[-1])
    a2.set_yticks(range(1, thrust.shape[1] + 1), [f"T{j + 1}" for j in range(thrust.shape[1])], fontsize=7)
    share = float(saturated.any(axis=1).mean()) if len(t) else 0.0
    a2.set_title(f"saturated steps (red ticks): {100 * share:.2f} % of the steps have a thruster at its limit", fontsize=9)
    a2.grid(alpha=0.3)
    _shade(a2, t, trace.mode)
    a2.set_xlabel("time (s)")
    _shade(a1, t, trace.mode)
    a1.grid(alpha=0.3)
    fig.tight_layout()
    path = Path(out) / "fig_saturation.png"
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def _window(t: np.ndarray, s: Series, before: float, after: float) -> tuple[float, float]:
    """Time range around the first transition (c1 - before to settle + after); the whole run without one."""
    if s.c1 is None:
        return float(t[0]), float(t[-1])
    end = t[s.settle] if s.settle is not None else t[-1]
    return max(float(t[0]), float(t[s.c1]) - before), min(float(t[-1]), float(end) + after)


def write_sec4_figures(trace, out: Path, s: Series, paper_transition_s: float, band: float, theta_s0: float) -> list[Path]:
    """Sec. IV beside the paper (huhr_eval.sec4; ``s`` its Series of the run):

    - fig_sec4_transition.png: the plane angle through the transition, with the paper's ramp of
      ``paper_transition_s`` from c1 (Fig. 14), and the roll (16) against +-``band``;
    - fig_sec4_stance.png: the stance windows of legs 1, 2, 5, 6 in hip angle (Fig. 15): per window
      a bar from touchdown (theta_c) to lift-off (theta_f), q_d - pi, its mean a dot, and the floor's
      window +-``theta_s0`` / 2;
    - fig_sec4_thrust_split.png: the thrust pressing the body onto its plane from T1-T4 and from
      T5-T8, and the pitch moment of T1-T4 (Fig. 16)."""
    plt = _plt()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t = np.asarray(trace.t, dtype=float)
    paths = []

    lo, hi = _window(t, s, 4.0, 6.0)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    a1.plot(t, s.plane_angle, label="plane angle of the body (ground truth)")
    for k, p in enumerate(sorted({s.pitch_from, s.pitch_to})):
        a1.axhline(p, color="k", lw=0.8, ls=":", label="plane pitches" if k == 0 else None)
    if s.c1 is not None:
        t1 = float(t[s.c1])
        a1.plot([t1, t1 + paper_transition_s], [s.pitch_from, s.pitch_to], "r--", lw=1.2,
                label=f"paper: {paper_transition_s:g} s from c1 (Fig. 14)")
    a1.set_ylabel("pitch (rad)")
    a1.set_title("(a) pitch through the transition", fontsize=9)
    a2.plot(t, s.roll, color="C2", label="roll about the body's forward axis")
    a2.plot(t, np.full_like(t, band), ls="--", color="0.5", lw=0.8, label=f"+-{band:g} rad")
    a2.plot(t, np.full_like(t, -band), ls="--", color="0.5", lw=0.8)
    a2.set_ylabel("roll (rad)")
    a2.set_xlabel("time (s)")
    a2.set_title("(b) roll, which (16) damps", fontsize=9)
    for a in (a1, a2):
        _shade(a, t, trace.mode)
        a.set_xlim(lo, hi)
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="best")
    fig.tight_layout()
    paths.append(out / "fig_sec4_transition.png")
    fig.savefig(paths[-1], dpi=DPI)
    plt.close(fig)

    lo, hi = _window(t, s, 10.0, 10.0)
    legs = (0, 1, 4, 5)
    fig, axes = plt.subplots(len(legs), 1, figsize=(9, 7), sharex=True, sharey=True)
    for ax, leg in zip(axes, legs):
        mine = [w for w in s.windows if w.leg == leg]
        mid = np.array([0.5 * (t[w.start] + t[w.end - 1]) for w in mine])
        ax.vlines(mid, [w.touchdown for w in mine], [w.liftoff for w in mine], color="C0", lw=2.5,
                  label="stance window: theta_c to theta_f")
        ax.plot(mid, [w.mean for w in mine], "k.", ms=5, label="its mean (-Delta theta of (9))")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.axhline(-theta_s0 / 2, color="0.5", ls="--", lw=0.8, label="floor window +-theta_s0/2")
        ax.axhline(theta_s0 / 2, color="0.5", ls="--", lw=0.8)
        ax.set_ylabel(f"leg {leg + 1}\nq_d - pi (rad)", fontsize=8)
        _shade(ax, t, trace.mode)
        ax.grid(alpha=0.3)
    axes[0].set_xlim(lo, hi)
    axes[0].set_title("stance windows in hip angle: legs 1, 2 shift down, 5, 6 up in the transition (Fig. 15)", fontsize=9)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, ncol=4, loc="lower center")
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout(rect=(0.0, 0.04, 1.0, 1.0))
    paths.append(out / "fig_sec4_stance.png")
    fig.savefig(paths[-1], dpi=DPI)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    a1.plot(t, s.press_vertical, lw=0.7, label="T1-T4 (vertical)")
    a1.plot(t, s.press_lateral, lw=0.7, label="T5-T8 (lateral)")
    a1.axhline(0.0, color="k", lw=0.6)
    a1.set_ylabel("thrust onto the plane (N)")
    a1.set_title("(a) thrust pressing the body onto the plane it is judged on (the next one from c1)", fontsize=9)
    a2.plot(t, s.moment_vertical, lw=0.7, color="C3", label="T1-T4")
    a2.axhline(0.0, color="k", lw=0.6)
    a2.set_ylabel("pitch moment (N m)")
    a2.set_xlabel("time (s)")
    a2.set_title("(b) pitch moment of the vertical thrusters, nose up positive", fontsize=9)
    for a in (a1, a2):
        _shade(a, t, trace.mode)
        a.grid(alpha=0.3)
        a.legend(fontsize=7, ncol=3, loc="best")
    fig.tight_layout()
    paths.append(out / "fig_sec4_thrust_split.png")
    fig.savefig(paths[-1], dpi=DPI)
    plt.close(fig)
    return paths
