"""``huhr report RUN_DIR``: paper-style figures, the KPI table beside the paper's, MuJoCo snapshots.

    huhr report bags/runs/paper [--out DIR] [--scenario S] [--params P] [--gif] [--no-snapshots]

It reads the run's per-step arrays (``run.npz`` of ``huhr run``, or ``trace.npz`` of ``huhr sim``)
and writes into ``RUN_DIR/report/`` (or ``--out``):

- ``fig13_trajectory.png``: the trajectory in 3-D and in the horizontal and vertical planes, with
  the planes (floor, walls) drawn; ``fig14_yaw_pitch.png``: yaw and pitch against time, the
  transition shaded, the +-0.2 rad band; ``fig15_hip_targets.png``: the desired hip angles;
  ``fig16_thrusts.png``: the eight thruster inputs (the paper's Figs. 13-16);
- ``fig_contacts.png``: per leg the normal force, its friction margin ``1 - |f_t| / (mu N)`` and
  the slip speed in stance; ``fig_saturation.png``: thrust use and saturation per thruster;
- ``snapshot_floor.png``, ``snapshot_transition.png``, ``snapshot_wall.png``: MuJoCo offscreen
  pictures (headless; huhr_eval.snapshots) of the robot posed from the recorded ground truth
  and hip angles, in the middle of the floor phase, of the first transition, and at the end;
  with ``--gif`` also ``run.gif`` (40 frames, 4x real time);
- ``fig_sec4_transition.png``, ``fig_sec4_stance.png``, ``fig_sec4_thrust_split.png``: what the
  "Sec. IV, figure by figure" table compares (huhr_eval.figures.write_sec4_figures);
- beyond the paper, where they apply (huhr_eval.terrain_figures): ``fig_profile.png`` (the terrain's
  profile, the path by mode, the edges and crossing times), ``fig_edges.png`` (pitch through each
  transition, concave or convex, and where the legs slip), ``fig_turn.png`` (a turned wall: top view
  and the heading square to it), ``fig_swim.png`` (height and range through take-off, touchdown and
  pressing, the landing error);
- ``report.md``: the KPI table side by side with the paper's results (Sec. IV: yaw error within
  +-0.2 rad, a 6 s transition starting at 34 s, 1.8 m climbed) and the scenario's bounds; the
  "Sec. IV, figure by figure" table (huhr_eval.sec4: figure, what, paper, ours, pass/fail); then the
  figures with what the paper's show.

The scenario and parameter file are ``--scenario`` / ``--params``, else the copies ``huhr run``
keeps in RUN_DIR (``scenario.yaml``, ``params.yaml``), else those named in
``logs/sim_bridge.log``, else (parameters only) the installed file. The KPIs are recomputed from
the arrays (huhr_eval.kpis); the timing of ``timing.json`` is shown when present.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from huhr_core.errors import HuhrError
from huhr_eval import sec4, terrain_figures

REQUIRED = ("t", "position", "orientation", "mode", "wall_index", "desired_yaw", "q", "q_desired", "stance",
            "in_contact", "normal_force", "tangential_force", "slip", "thrust", "saturated")
ARRAY_FILES = ("run.npz", "trace.npz")
GIF_FRAMES = 40
SNAPSHOT_TIMEOUT_S = 300

PAPER = {  # Sec. IV of the paper, as huhr_eval.sec4 cites it (shared/notes/paper-notes.md section 9)
    "yaw_error_final_rad": (f"within +-{sec4.PAPER_YAW_BAND_RAD:g} rad", sec4.PAPER_YAW_BAND_RAD, "le"),
    "transition_start_s": (f"{sec4.PAPER_C1_S:g} s", sec4.PAPER_C1_S, None),
    "transition_duration_s": (f"{sec4.PAPER_TRANSITION_S:g} s", sec4.PAPER_TRANSITION_S, "le"),
    "climb_height_m": (f"{sec4.PAPER_CLIMB_M:g} m up the wall", sec4.PAPER_CLIMB_M, "ge"),
}
ROWS = (
    ("yaw_error_final_rad", "yaw error on the floor (mean over the last 5 s before the wall)", "rad"),
    ("yaw_converge_s", "yaw inside +-0.2 rad for good from", "s"),
    ("transition_start_s", "transition starts", "s"),
    ("transition_duration_s", "transition lasts", "s"),
    ("climb_height_m", "climbed up the last plane, along its slope", "m"),
    ("max_stance_slip_ratio", "worst slip in stance / distance rolled", "-"),
    ("min_normal_force_margin", "worst normal-force margin 1 - |f_t| / (mu N) in stance", "-"),
    ("max_abs_thrust_n", "largest |thrust|", "N"),
    ("saturated_fraction", "share of steps with a thruster at its limit", "-"),
    ("yaw_step_error_rad", "yaw error after the last operator command + 10 s", "rad"),
    ("fell_off", "fell off", ""),
    ("success", "success (reached and climbed the last plane, every bound met)", ""),
)


class ReportError(HuhrError):
    """A run directory that cannot be reported on (the message names the file and the rule)."""


# --- inputs ------------------------------------------------------------------------------------


def load_run(run_dir: Path) -> tuple[SimpleNamespace, Path]:
    """The run's per-step arrays and the file they came from."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ReportError(f"{run_dir}: not a run directory (no such directory)")
    for name in ARRAY_FILES:
        path = run_dir / name
        if path.is_file():
            break
    else:
        raise ReportError(f"{run_dir}: holds neither {' nor '.join(ARRAY_FILES)} (written by huhr run / huhr sim)")
    try:
        with np.load(path) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except (OSError, ValueError) as exc:
        raise ReportError(f"{path}: not a readable .npz file ({exc})") from None
    missing = [k for k in REQUIRED if k not in arrays]
    if missing:
        raise ReportError(f"{path}: array '{missing[0]}' is missing (a run needs {', '.join(REQUIRED)})")
    if len(arrays["t"]) < 2:
        raise ReportError(f"{path}: array 't' must hold at least 2 steps, it holds {len(arrays['t'])}")
    return SimpleNamespace(**arrays), path


def _from_bridge_log(run_dir: Path, what: str) -> str | None:
    log = run_dir / "logs" / "sim_bridge.log"
    if not log.is_file():
        return None
    pattern = r"scenario '([^']+)'" if what == "scenario" else r"params (\S+?),"
    m = re.search(pattern, log.read_text(errors="replace"))
    return m.group(1) if m else None


def resolve_inputs(run_dir: Path, scenario: str | None = None, params: str | None = None) -> tuple[Any, Any]:
    """(Params, Scenario) of a run directory (module docstring)."""
    from huhr_core.params import load_params
    from huhr_core.scenario import load_scenario

    run_dir = Path(run_dir)
    if scenario is None:
        scenario = str(run_dir / "scenario.yaml") if (run_dir / "scenario.yaml").is_file() else _from_bridge_log(run_dir, "scenario")
    if scenario is None:
        raise ReportError(f"{run_dir}: no scenario.yaml and no logs/sim_bridge.log naming one; pass --scenario NAME|FILE")
    if params is None:
        params = str(run_dir / "params.yaml") if (run_dir / "params.yaml").is_file() else _from_bridge_log(run_dir, "params")
    if params is not None and not Path(params).is_file() and not (run_dir / "params.yaml").is_file():
        params = None  # the bridge log names an installed file that has moved: use the installed one
    return load_params(params), load_scenario(scenario)


def snapshot_steps(run: SimpleNamespace) -> list[tuple[str, int]]:
    """(name, step index): the middle of the floor phase, of the first transition, and the end."""
    from huhr_core.mode import TRANSITION

    n = len(run.t)
    trans = np.flatnonzero(np.asarray(run.mode) == TRANSITION)
    if not trans.size:
        return [("floor", n // 2), ("end", n - 1)]
    first_end = trans[0]
    while first_end + 1 < n and run.mode[first_end + 1] == TRANSITION:
        first_end += 1
    return [("floor", int(trans[0] // 2)), ("transition", int((trans[0] + first_end) // 2)), ("wall", n - 1)]


# --- the report -----------------------------------------------------------------------------------


def _fmt(value: Any) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return "n/a" if not math.isfinite(value) else f"{value:.3f}"
    return str(value)


def _vs_paper(key: str, value: Any) -> str:
    if key not in PAPER or not isinstance(value, float) or not math.isfinite(value):
        return ""
    text, ref, sense = PAPER[key]
    if sense == "le":
        return "as good or better" if value <= ref else "worse"
    if sense == "ge":
        return "as good or better" if value >= ref else "worse"
    return f"{value - ref:+.1f} s"


def kpi_table(table: dict[str, Any], scenario: Any) -> list[str]:
    """The markdown KPI table: this run, the paper, the scenario's bound, met."""
    from huhr_eval.kpis import LOWER_IS_BETTER

    bounds = dict(scenario.expect)
    lines = ["| KPI | this run | paper (Sec. IV) | vs paper | scenario bound | met |", "| --- | ---: | --- | --- | --- | --- |"]
    for key, label, unit in ROWS:
        if key not in table:
            continue
        value = table[key]
        bound, met = "", ""
        if key in bounds:
            sense = "<=" if key in LOWER_IS_BETTER else ">="
            bound = f"{sense} {bounds[key]:g}"
            ok = isinstance(value, float) and math.isfinite(value) and (
                value <= bounds[key] if key in LOWER_IS_BETTER else value >= bounds[key])
            met = "yes" if ok else "**no**"
        paper = PAPER.get(key, ("not reported", None, None))[0]
        shown = _fmt(value) + (f" {unit}" if unit and unit != "-" and isinstance(value, float) and math.isfinite(value) else "")
        cells = (f"{label} (`{key}`)", shown, paper, _vs_paper(key, value), bound, met)
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return lines


def sec4_table(table: dict[str, Any], params: Any, scenario: Any) -> list[str]:
    """The markdown "Sec. IV, figure by figure" table (huhr_eval.sec4.rows): figure, what, paper, ours, pass/fail."""
    lines = ["| figure | what | paper | ours | pass/fail |", "| --- | --- | --- | ---: | --- |"]
    for r in sec4.rows(table, params, scenario.pitches, sec4.paper_end()):
        verdict = "**fail**" if r.verdict == "fail" else r.verdict
        cells = (r.figure, r.what, r.paper, r.ours, verdict)
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return lines


def _render_snapshots(npz: Path, params: Any, scenario: Any, steps: list[tuple[str, int]], out: Path, gif: bool) -> tuple[list[Path], str]:
    """Run huhr_eval.snapshots in a child (MuJoCo picks its GL at import): osmesa, then egl."""
    args = [sys.executable, "-m", "huhr_eval.snapshots", "--run", str(npz), "--scenario", scenario.source,
            "--params", params.source, "--out", str(out)]
    for name, k in steps:
        args += ["--at", f"{name}:{k}"]
    if gif:
        args += ["--gif", str(out / "run.gif"), "--gif-frames", str(GIF_FRAMES)]
    backends = [os.environ["MUJOCO_GL"]] if os.environ.get("MUJOCO_GL") else ["osmesa", "egl"]
    why = ""
    for backend in backends:
        env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend)
        try:
            proc = subprocess.run(args, capture_output=True, text=True, timeout=SNAPSHOT_TIMEOUT_S, env=env)
        except subprocess.TimeoutExpired:
            why = f"MUJOCO_GL={backend}: timed out after {SNAPSHOT_TIMEOUT_S} s"
            continue
        if proc.returncode == 0:
            return [Path(line) for line in proc.stdout.splitlines() if line.strip()], backend
        tail = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
        why = f"MUJOCO_GL={backend}: {tail}"
    return [], why


def write_report(run_dir: Path, params: Any = None, scenario: Any = None, out: Path | None = None,
                 gif: bool = False, snapshots: bool = True) -> Path:
    """Write the report of a run directory (module docstring); returns the path of report.md."""
    from huhr_core.attitude import body_attitude
    from huhr_eval import figures, kpis

    run_dir = Path(run_dir)
    run, npz = load_run(run_dir)
    if params is None or scenario is None:
        p, s = resolve_inputs(run_dir, None if scenario is None else scenario.source, None if params is None else params.source)
        params, scenario = params or p, scenario or s
    out = Path(out) if out is not None else run_dir / "report"
    out.mkdir(parents=True, exist_ok=True)

    table = kpis.compute(run, params, scenario)
    extra: dict[str, Any] = {}
    for saved in (run_dir / "kpis.json", run_dir / "timing.json"):
        try:
            timing = json.loads(saved.read_text())
            extra.update({k: v for k, v in timing.items() if k in ("wall_time_s", "real_time_factor", "steps_evaluated")})
        except (OSError, ValueError):
            pass
    run.heading = kpis.ground_truth_heading(run, scenario)
    over = max(scenario.pitches) > 0.5 * np.pi  # an overhang: the pitch runs on past 90 degrees
    run.pitch = np.array([body_attitude(q, 0.0, past_vertical=over).pitch for q in run.orientation])
    paths = figures.write_figures(run, out, scenario.starts, terrain=scenario.terrain)
    paths += kpis.sec4_figures(run, params, scenario, table, out)
    paths.append(figures.write_contact_figure(run, out, params.allocation.mu))
    paths.append(figures.write_saturation_figure(run, out, params.thrusters.limit))
    paths += terrain_figures.write_terrain_figures(run, out, scenario, table, params)

    steps = snapshot_steps(run)
    shots: list[Path] = []
    shot_note = "not rendered (--no-snapshots)"
    if snapshots:
        shots, backend = _render_snapshots(npz, params, scenario, steps, out, gif)
        shot_note = f"rendered offscreen with MUJOCO_GL={backend}" if shots else f"not rendered: {backend}"
        if not shots:
            print(f"huhr report: warning: snapshots {shot_note}", file=sys.stderr)

    md = _markdown(run_dir, npz, run, params, scenario, table, extra, steps, shots, shot_note, out)
    path = out / "report.md"
    path.write_text(md)
    (out / "kpis.json").write_text(json.dumps(table, indent=2) + "\n")
    return path


def _markdown(run_dir: Path, npz: Path, run: SimpleNamespace, params: Any, scenario: Any, table: dict[str, Any],
              extra: dict[str, Any], steps: list[tuple[str, int]], shots: list[Path], shot_note: str, out_dir: Path) -> str:
    t = np.asarray(run.t, dtype=float)
    lines = [
        f"# HUHR run report: {scenario.name}",
        "",
        f"- run: `{run_dir}` ({npz.name}: {len(t)} steps, t = {t[0]:.2f} .. {t[-1]:.2f} s)",
        f"- scenario: `{scenario.source}`",
        f"- parameters: `{params.source}`",
    ]
    if extra:
        lines.append("- timing: " + ", ".join(f"{k} = {_fmt(v)}" for k, v in extra.items()))
    lines += ["", "## KPIs beside the paper", ""]
    lines += kpi_table(table, scenario)
    failures = table.get("failures", [])
    lines += ["", "Not met: " + "; ".join(failures) if failures else "Every bound of the scenario is met.", ""]
    lines += ["## Sec. IV, figure by figure", "",
              "Each figure of the paper's experiment (Sec. IV), what its text says, and this run beside it "
              "(huhr_eval.sec4; the paper's plots are not at hand, so a row without a number in the text "
              "judges against the equation or band it names).", ""]
    lines += sec4_table(table, params, scenario)
    failing = [r for r in sec4.rows(table, params, scenario.pitches, sec4.paper_end()) if r.verdict == "fail"]
    lines += ["", f"{len(failing)} row(s) fail." if failing else "Every row with a value passes.", ""]
    figs = [
        ("Fig. 13: trajectory", "fig13_trajectory.png",
         "The paper's Fig. 13: the robot walks across the floor, turns to the wall and climbs it; here in 3-D, "
         "in the horizontal (x-y) and vertical (x-z) planes, with the planes drawn."),
        ("Fig. 14: yaw and pitch", "fig14_yaw_pitch.png",
         "The paper's Fig. 14: the yaw error converges into +-0.2 rad on the floor; the pitch goes from 0 to pi/2 "
         "during the transition (shaded), which lasts about 6 s in the paper."),
        ("Fig. 15: desired hip angles", "fig15_hip_targets.png",
         "The paper's Fig. 15: the desired hip angles q_d (mod 2 pi), periodic while climbing, aperiodic in the transition."),
        ("Fig. 16: thruster inputs", "fig16_thrusts.png", "The paper's Fig. 16: the eight thruster inputs T1..T8."),
        ("Sec. IV: pitch and roll through the transition", "fig_sec4_transition.png",
         f"Fig. 14's pitch beside the paper's {sec4.PAPER_TRANSITION_S:g} s ramp from c1 (dashed red), and the roll "
         f"that (16) damps against +-{sec4.PAPER_YAW_BAND_RAD:g} rad."),
        ("Sec. IV: stance windows of legs 1, 2, 5, 6", "fig_sec4_stance.png",
         "Fig. 15 read as the paper's text does: each stance window in hip angle, from touchdown theta_c to lift-off "
         "theta_f (q_d - pi); in the transition those of legs 1, 2 move down, those of 5, 6 up, by -Delta theta_i of (9)."),
        ("Sec. IV: thrust split", "fig_sec4_thrust_split.png",
         "Fig. 16 read as the paper's text does: the thrust pressing the body onto its plane from T1-T4 and from T5-T8 "
         "(both in the transition, T1-T4 alone on the wall), and the pitch moment of T1-T4 (positive on the wall)."),
        ("Beyond the paper: contacts", "fig_contacts.png",
         f"Normal force, friction margin 1 - |f_t| / (mu N) with mu = {params.allocation.mu:g} (0: at the friction "
         "limit), and slip speed, per leg in stance."),
        ("Beyond the paper: saturation", "fig_saturation.png",
         f"|T_j| against the thrust limit ({params.thrusters.limit:g} N), and the steps where each thruster saturates."),
    ]
    figs += [(title, name, caption) for name, (title, caption) in terrain_figures.CAPTIONS.items() if (out_dir / name).exists()]
    for title, name, caption in figs:
        lines += [f"## {title}", "", f"![{title}]({name})", "", caption, ""]
    lines += ["## Snapshots (MuJoCo)", ""]
    if shots:
        pngs = {p.stem.removeprefix("snapshot_"): p for p in shots if p.suffix == ".png"}
        cells = [(name, k) for name, k in steps if name in pngs]
        lines.append("| " + " | ".join(f"{name} (t = {t[k]:.1f} s)" for name, k in cells) + " |")
        lines.append("| " + " | ".join("---" for _ in cells) + " |")
        lines.append("| " + " | ".join(f"![{name}]({pngs[name].name})" for name, _ in cells) + " |")
        if any(p.suffix == ".gif" for p in shots):
            lines += ["", "The whole run, 4x real time: ![run](run.gif)"]
        lines += ["", f"Posed from the recorded ground truth and hip angles, {shot_note}.", ""]
    else:
        lines += [f"Snapshots {shot_note}.", ""]
    return "\n".join(lines)


# --- the command line --------------------------------------------------------------------------------


def _cmd_report(args: argparse.Namespace) -> int:
    from huhr_core.params import load_params
    from huhr_core.scenario import load_scenario

    run_dir = Path(args.run_dir)
    params = load_params(args.params) if args.params else None
    scenario = load_scenario(args.scenario) if args.scenario else None
    path = write_report(run_dir, params, scenario, Path(args.out) if args.out else None, gif=args.gif,
                        snapshots=not args.no_snapshots)
    print(f"huhr report: wrote {path} and its figures in {path.parent}")
    return 0


def add_parser(sub: Any) -> None:
    """Add ``huhr report`` to the ``huhr`` command's subparsers."""
    r = sub.add_parser("report", help="paper-style figures, the KPI table beside the paper's, MuJoCo snapshots")
    r.add_argument("run_dir", help="a run directory (huhr run --out / huhr sim --out)")
    r.add_argument("--out", default=None, help="output directory (default: RUN_DIR/report)")
    r.add_argument("--scenario", default=None, help="scenario name or file (default: RUN_DIR/scenario.yaml, or the bridge log's)")
    r.add_argument("--params", default=None, help="parameter file (default: RUN_DIR/params.yaml, or the bridge log's)")
    r.add_argument("--gif", action="store_true", help=f"also write run.gif ({GIF_FRAMES} frames)")
    r.add_argument("--no-snapshots", action="store_true", help="skip the MuJoCo snapshots")
    r.set_defaults(func=_cmd_report)
