"""Figures of a run, in the layout of the paper's Figs. 13-16 (evaluation: ground truth allowed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from huhr_core.mode import TRANSITION


def _shade(ax, t: np.ndarray, mode: np.ndarray) -> None:
    idx = np.flatnonzero(mode == TRANSITION)
    if idx.size:
        ax.axvspan(t[idx[0]], t[idx[-1]], color="0.9", label="transition")


def write_figures(trace, out: Path, plane_starts: tuple[float, ...] = ()) -> list[Path]:
    """Write fig13_trajectory.png, fig14_yaw_pitch.png, fig15_hip_targets.png, fig16_thrusts.png."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    t, pos = trace.t, trace.position
    paths = []

    fig = plt.figure(figsize=(11, 4))
    ax3 = fig.add_subplot(1, 3, 1, projection="3d")
    ax3.plot(pos[:, 0], pos[:, 1], pos[:, 2])
    ax3.set_xlabel("x (m)")
    ax3.set_ylabel("y (m)")
    ax3.set_zlabel("z (m)")
    ax_h = fig.add_subplot(1, 3, 2)
    ax_h.plot(pos[:, 0], pos[:, 1])
    ax_h.set_xlabel("x (m)")
    ax_h.set_ylabel("y (m)")
    ax_h.set_title("horizontal plane")
    ax_v = fig.add_subplot(1, 3, 3)
    ax_v.plot(pos[:, 0], pos[:, 2])
    for x in plane_starts[1:]:
        ax_v.axvline(x, color="k", lw=2)
    ax_v.set_xlabel("x (m)")
    ax_v.set_ylabel("z (m)")
    ax_v.set_title("vertical plane")
    fig.tight_layout()
    paths.append(out / "fig13_trajectory.png")
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    a1.plot(t, trace.heading)
    a1.axhline(0.2, ls="--", color="0.5")
    a1.axhline(-0.2, ls="--", color="0.5")
    a1.set_ylabel("heading in plane (rad)")
    a2.plot(t, trace.pitch)
    a2.set_ylabel("pitch (rad)")
    a2.set_xlabel("time (s)")
    for a in (a1, a2):
        _shade(a, t, trace.mode)
    fig.tight_layout()
    paths.append(out / "fig14_yaw_pitch.png")
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4))
    for i in range(6):
        ax.plot(t, np.mod(trace.q_desired[:, i], 2 * np.pi), lw=0.7, label=f"leg {i + 1}")
    _shade(ax, t, trace.mode)
    ax.set_ylabel("q_d mod 2 pi (rad)")
    ax.set_xlabel("time (s)")
    ax.legend(ncol=7, fontsize=7)
    fig.tight_layout()
    paths.append(out / "fig15_hip_targets.png")
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4))
    for j in range(8):
        ax.plot(t, trace.thrust[:, j], lw=0.7, label=f"T{j + 1}")
    _shade(ax, t, trace.mode)
    ax.set_ylabel("thrust (N)")
    ax.set_xlabel("time (s)")
    ax.legend(ncol=9, fontsize=7)
    fig.tight_layout()
    paths.append(out / "fig16_thrusts.png")
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)
    return paths
