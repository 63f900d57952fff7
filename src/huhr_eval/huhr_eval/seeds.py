"""``huhr seeds``: each scenario over several noise seeds, judged on its worst seed.

    huhr seeds [--scenario paper slope10 ...] [--seeds 0-7] [--plant nominal|realistic|FILE] [--params-overlay FILE|PROFILE]
               [--out DIR] [--jobs 2]

One trajectory is not a result: another seed or another CPU gives another one. Every
(scenario, seed) runs the in-process reference loop (huhr_eval.inprocess) on the given plant
(huhr_sim_bridge.plant), with the parameter file (and an overlay over it,
huhr_core.params.load_params), and is judged by its scenario's ``expect`` bounds (huhr_eval.kpis). A
scenario succeeds when every seed does. The table gives, per scenario, the number of seeds that
succeeded and the median and the worst of the figures ("worst": the largest error, duration or
slip, the smallest climb), and the spread of the pitch over the seeds 1-4 s after the first c1.
``OUT/seeds.json`` holds every run's KPIs, ``OUT/seeds.md`` the tables.

Exit status 1 when a scenario fails on any seed.
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from huhr_core.errors import HuhrError
from huhr_eval.kpis import LOWER_IS_BETTER

COLUMNS = ("transition_duration_s", "climb_height_m", "yaw_error_final_rad", "max_stance_slip_ratio", "max_abs_thrust_n")
"""The figures of the table, in its order."""
PITCH_AFTER_S = (1.0, 2.0, 3.0, 4.0)
"""s after the first c1: where the pitch trajectories of the seeds are compared."""


class SeedsError(HuhrError):
    """A bad ``huhr seeds`` request."""


def parse_seeds(text: str) -> list[int]:
    """'0-7' or '0,3,5' (or a mix) to a sorted list of distinct seeds; SeedsError on anything else."""
    seeds: set[int] = set()
    for part in text.split(","):
        lo, sep, hi = part.strip().partition("-")
        try:
            a, b = int(lo), int(hi) if sep else int(lo)
        except ValueError:
            raise SeedsError(f"--seeds: {part.strip()!r} is not a seed or a range such as 0-7") from None
        if a < 0 or b < a:
            raise SeedsError(f"--seeds: {part.strip()!r} must be seeds >= 0, low to high")
        seeds.update(range(a, b + 1))
    return sorted(seeds)


def run_one(scenario: str, seed: int, plant: str, overlay: str | None = None) -> dict[str, Any]:
    """The KPIs of one in-process run (picklable, for the process pool); ``overlay``: a params
    overlay file or profile over the parameter file."""
    from huhr_core.params import load_params
    from huhr_core.scenario import load_scenario
    from huhr_eval import inprocess, kpis
    from huhr_sim_bridge.plant import load_plant

    params, s, p = load_params(overlay=overlay), load_scenario(scenario), load_plant(plant)
    trace = inprocess.run(params, s, seed=seed, plant=p)
    table = kpis.compute(trace, params, s)
    return {"scenario": s.name, "seed": seed, "plant": p.name, **table, "pitch_after_c1": pitch_after_c1(trace)}


def pitch_after_c1(trace: Any) -> list[float] | None:
    """The controller's pitch (rad) PITCH_AFTER_S after the first transition starts; None without one."""
    from huhr_core.mode import TRANSITION

    t, mode = np.asarray(trace.t, dtype=float), np.asarray(trace.mode)
    first = np.flatnonzero(mode == TRANSITION)
    if not first.size:
        return None
    at = [int(np.searchsorted(t, t[first[0]] + dt)) for dt in PITCH_AFTER_S]
    return [float(trace.pitch[min(i, len(t) - 1)]) for i in at]


def worst(values: list[float], key: str) -> float:
    return float(max(values) if key in LOWER_IS_BETTER or key.startswith("max_") else min(values))


def summarise(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per scenario: seeds, successes, and the median and worst of each column."""
    out = []
    for name in dict.fromkeys(r["scenario"] for r in rows):
        mine = [r for r in rows if r["scenario"] == name]
        line: dict[str, Any] = {"scenario": name, "seeds": len(mine), "succeeded": sum(bool(r["success"]) for r in mine),
                                "failures": sorted({f for r in mine for f in r.get("failures", [])})}
        for key in COLUMNS:
            values = [float(r[key]) for r in mine if isinstance(r.get(key), (int, float))]
            if values:
                line[key] = {"median": float(np.median(values)), "worst": worst(values, key)}
        pitches = np.array([r["pitch_after_c1"] for r in mine if r.get("pitch_after_c1")])
        if pitches.size:
            line["pitch_after_c1"] = {"after_s": list(PITCH_AFTER_S), "min": pitches.min(axis=0).tolist(),
                                      "max": pitches.max(axis=0).tolist()}
        out.append(line)
    return out


def table_md(summary: list[dict[str, Any]], plant: str, seeds: list[int], params: str | None = None) -> str:
    with_params = f", parameters `{params}`" if params is not None else ""
    head = f"Plant `{plant}`{with_params}, seeds {seeds[0]}-{seeds[-1]} ({len(seeds)}), in process; each figure median / worst.\n\n"
    cols = " | ".join(COLUMNS)
    lines = [f"| scenario | success | {cols} |", "| --- | --- |" + " --- |" * len(COLUMNS)]
    for s in summary:
        cells = [f"{s[k]['median']:.3g} / {s[k]['worst']:.3g}" if k in s else "" for k in COLUMNS]
        lines.append(f"| `{s['scenario']}` | {s['succeeded']} of {s['seeds']} | " + " | ".join(cells) + " |")
    pitch = [s for s in summary if "pitch_after_c1" in s]
    if pitch:
        lines += ["", "The spread of the pitch (rad, lowest-highest over the seeds) after the first c1:", "",
                  "| scenario | " + " | ".join(f"{a:g} s" for a in PITCH_AFTER_S) + " |", "| --- |" + " --- |" * len(PITCH_AFTER_S)]
        for s in pitch:
            p = s["pitch_after_c1"]
            lines.append(f"| `{s['scenario']}` | " + " | ".join(f"{lo:.2f}-{hi:.2f}" for lo, hi in zip(p["min"], p["max"])) + " |")
    return head + "\n".join(lines) + "\n"


def seeds_campaign(scenarios: list[str], seeds: list[int], plant: str, out: Path, jobs: int = 2,
                   overlay: str | None = None) -> list[dict[str, Any]]:
    """Run every (scenario, seed), write OUT/seeds.json and OUT/seeds.md; returns the summary."""
    from huhr_core.params import load_params
    from huhr_core.scenario import load_scenario
    from huhr_sim_bridge.plant import load_plant

    for name in scenarios:
        load_scenario(name)  # a bad name is named before anything runs
    plant_name = load_plant(plant).name
    params_source = load_params(overlay=overlay).source  # a bad overlay is named before anything runs
    out.mkdir(parents=True, exist_ok=True)
    cells = [(s, seed) for s in scenarios for seed in seeds]
    with ProcessPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = [pool.submit(run_one, s, seed, plant, overlay) for s, seed in cells]
        rows = [f.result() for f in futures]
    summary = summarise(rows)
    record = {"plant": plant_name, **({"params": params_source} if overlay is not None else {}), "seeds": seeds, "summary": summary,
              "runs": rows}
    (out / "seeds.json").write_text(json.dumps(record, indent=2) + "\n")
    (out / "seeds.md").write_text(table_md(summary, plant_name, seeds, params_source if overlay is not None else None))
    return summary


def add_parser(sub: Any) -> None:
    """Register ``huhr seeds`` on the CLI's subparsers."""
    s = sub.add_parser("seeds", help="each scenario over several noise seeds, judged on the worst, in process")
    s.add_argument("--scenario", nargs="+", default=["paper"], help="scenario names or files (default: paper)")
    s.add_argument("--seeds", default="0-7", help="seeds, e.g. 0-7 or 0,3,5 (default 0-7)")
    s.add_argument("--plant", default="nominal", help="the simulated robot: nominal, realistic or a plant file")
    s.add_argument("--params-overlay", default=None, metavar="FILE",
                   help="a params file with only some keys over the parameter file, or a shipped profile (paper_strict)")
    s.add_argument("--jobs", type=int, default=2, help="runs at once (default 2)")
    s.add_argument("--out", default="bags/runs/seeds", help="output directory")
    s.set_defaults(func=_cmd_seeds)


def _cmd_seeds(args: argparse.Namespace) -> int:
    seeds = parse_seeds(args.seeds)
    out = Path(args.out)
    with_overlay = f", parameters + {args.params_overlay}" if args.params_overlay is not None else ""
    print(f"huhr seeds: {len(args.scenario)} scenarios x {len(seeds)} seeds on the {args.plant} plant{with_overlay} -> {out}")
    summary = seeds_campaign(args.scenario, seeds, args.plant, out, jobs=args.jobs, overlay=args.params_overlay)
    print((out / "seeds.md").read_text())
    return 0 if all(s["succeeded"] == s["seeds"] for s in summary) else 1
