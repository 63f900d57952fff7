"""The paper's controller, and what each change of the shipped defaults buys: an ablation over seeds.

    bash tools/in_env.sh nice -n 10 python tools/ablation.py [--scenario paper] [--seeds 0-7] [--jobs 2] [--out DIR]

Row 0 runs the profile ``paper_strict`` (src/huhr_bringup/config/profiles/paper_strict.yaml), the
method as printed. Each following row takes one more group of its keys off the overlay, so that
the parameter file's shipped value applies, in the order of STEPS; the last row is the parameter
file alone. Every (row, seed) is one in-process run (huhr_eval.inprocess) on the nominal plant,
judged by the scenario's bounds (huhr_eval.kpis). ``OUT/ablation.json`` holds every run's figures,
``OUT/ablation.md`` the table: per row the seeds that succeeded, and the median / worst of each
figure ("worst": the largest error, duration or slip, the smallest climb or climb speed; the
transition start as its range). The numbers of the shipped values come from the parameter file,
those of the paper from the profile: none is written here.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import yaml

STEPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("paper_strict", ()),
    ("+ range sensor", ("switching.use_range",)),
    ("+ heading filter and gyro", ("gait.heading_filter", "gait.heading_gyro")),
    ("+ PD gains", ("hip_motor.kp", "hip_motor.kd")),
    ("+ timing law", ("gait.timing",)),
    ("+ stance hold", ("gait.stance_hold",)),
    ("+ swing averaging", ("gait.swing_average",)),
    ("+ yaw moment = shipped", ("allocation.yaw_gain", "allocation.yaw_integral_gain")),
)
"""Each row's name and the keys it gives back to the parameter file (cumulative)."""
COLUMNS = ("yaw_error_final_rad", "yaw_converge_s", "transition_start_s", "transition_duration_s", "climb_height_m",
           "climb_speed_m_s", "max_stance_slip_ratio", "max_abs_thrust_n")
HIGHER_IS_BETTER = {"climb_height_m", "climb_speed_m_s"}
PROFILE = "paper_strict"


def overlays(out: Path) -> list[tuple[str, Path]]:
    """One overlay file per row of STEPS, under ``out``: the profile less the keys given back so far."""
    from huhr_core.params import read_overlay

    _, keys = read_overlay(PROFILE)
    named = {k for _, given in STEPS for k in given}
    if named != set(keys):
        sys.exit(f"tools/ablation.py: STEPS name {sorted(named)}, the profile {PROFILE} holds {sorted(keys)}")
    rows, left = [], dict(keys)
    for k, (name, given) in enumerate(STEPS):
        for key in given:
            left.pop(key)
        nested: dict[str, dict[str, Any]] = {}
        for key, value in left.items():
            section, field = key.split(".")
            nested.setdefault(section, {})[field] = value
        path = out / f"step{k}.yaml"
        path.write_text(yaml.safe_dump({"/**": {"ros__parameters": nested}}, sort_keys=False))
        rows.append((name, path))
    return rows


def run_one(overlay: str, scenario: str, seed: int) -> dict[str, Any]:
    """The KPIs of one in-process run, and the climb speed (picklable, for the process pool)."""
    from huhr_core.mode import CLIMB
    from huhr_core.params import load_params
    from huhr_core.scenario import load_scenario
    from huhr_eval import inprocess, kpis

    params, s = load_params(overlay=overlay), load_scenario(scenario)
    trace = inprocess.run(params, s, seed=seed)
    table = kpis.compute(trace, params, s)
    on_last = np.flatnonzero((np.asarray(trace.wall_index) == len(s.planes) - 1) & (np.asarray(trace.mode) == CLIMB))
    climbing = float(trace.t[-1] - trace.t[on_last[0]]) if on_last.size and len(s.planes) > 1 else 0.0
    table["climb_speed_m_s"] = table["climb_height_m"] / climbing if climbing > 0 else 0.0  # m/s along the last plane
    return {"seed": seed, **{k: v for k, v in table.items() if k != "transitions"}}


def _cell(values: list[float], key: str) -> str:
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return "none"
    median = float(np.median(finite))
    if key == "transition_start_s":
        text = f"{median:.3g} ({min(finite):.3g}-{max(finite):.3g})"
    else:
        worst = min(finite) if key in HIGHER_IS_BETTER else max(finite)
        text = f"{median:.3g} / {worst:.3g}"
    missing = len(values) - len(finite)
    return text + (f", none in {missing}" if missing else "")


def table_md(rows: list[dict[str, Any]], scenario: str, seeds: list[int]) -> str:
    head = (f"`{scenario}`, nominal plant, seeds {', '.join(map(str, seeds))}, in process; median / worst "
            "(transition start: median (range)).\n\n")
    lines = ["| row | success | fell off | " + " | ".join(COLUMNS) + " |", "| --- | --- | --- |" + " --- |" * len(COLUMNS)]
    for row in rows:
        runs = row["runs"]
        cells = [_cell([float(r[k]) for r in runs], k) for k in COLUMNS]
        lines.append(f"| {row['name']} | {sum(bool(r['success']) for r in runs)} of {len(runs)} | "
                     f"{sum(bool(r['fell_off']) for r in runs)} of {len(runs)} | " + " | ".join(cells) + " |")
    return head + "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    from huhr_eval.seeds import parse_seeds

    parser = argparse.ArgumentParser(prog="tools/ablation.py", description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper", help="scenario name or file (default: paper)")
    parser.add_argument("--seeds", default="0-7", help="seeds, e.g. 0-7 (default)")
    parser.add_argument("--jobs", type=int, default=2, help="runs at once (default 2)")
    parser.add_argument("--out", default="bags/runs/ablation", help="output directory")
    args = parser.parse_args(argv)
    seeds = parse_seeds(args.seeds)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="huhr_ablation_") as tmp:
        steps = overlays(Path(tmp))
        with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            futures = [[pool.submit(run_one, str(path), args.scenario, seed) for seed in seeds] for _, path in steps]
            rows = [{"name": name, "overlay": yaml.safe_load(path.read_text()), "runs": [f.result() for f in fs]}
                    for (name, path), fs in zip(steps, futures)]
    (out / "ablation.json").write_text(json.dumps({"scenario": args.scenario, "seeds": seeds, "rows": rows}, indent=2) + "\n")
    text = table_md(rows, args.scenario, seeds)
    (out / "ablation.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
