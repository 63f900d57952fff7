"""``huhr sweep``: a small preset of ``huhr campaign`` (huhr_eval.campaign), a grid of friction, wall pitch and current.

    huhr sweep [--base paper] [--mu 0.4 0.6 0.8] [--pitch 45 90] [--current 0 0.1] [--out DIR] [--jobs 2] [--address ADDR]

Exit status 1 when fewer than ``--min-success`` (0.9) of the cells succeed.

The campaign it runs: every cell is the base scenario with the friction of every plane set to mu,
the last plane's pitch set to the given angle (degrees), and a lateral water current (world +y,
m/s), on the nominal plant. Sensor noise is on (the scenario's seed). The controller keeps
assuming ``allocation.mu`` of the parameter file: it is not told the real friction, as on a real
wall.

Each cell runs the in-process reference loop (huhr_eval.inprocess), as a task of a local Ray
cluster of ``--jobs`` CPUs (or the cluster at ``--address``), and is judged by the KPIs of
huhr_eval.kpis against the bounds in the base scenario's ``expect`` (for ``paper``, the paper's
figures: yaw error <= 0.1 rad, transition <= 6 s, climb >= 1.8 m), not fallen off, last plane
reached. The stance slip ratio is reported for every cell but not gated. As in every campaign,
``OUT/cells/<cell id>.json`` holds each finished cell (a rerun skips them), ``OUT/results.csv``,
``OUT/summary.md`` and the plots the whole; ``OUT/sweep.md`` and ``OUT/sweep.json`` hold the
sweep's table, ``OUT/cells/<mu, pitch, current>.yaml`` the cells' scenarios.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from huhr_core.errors import HuhrError
from huhr_eval.campaign import run_campaign, set_scenario_factor, spec_from_dict
from huhr_eval.kpis import LOWER_IS_BETTER

NOT_GATED = ("max_stance_slip_ratio",)
"""Bounds of the base scenario's ``expect`` that the cells report but are not judged by."""

COLUMNS = ("yaw_error_final_rad", "transition_duration_s", "climb_height_m", "max_stance_slip_ratio", "min_normal_force_margin",
           "saturated_fraction")


class SweepError(HuhrError):
    """A bad sweep request (an empty grid, a base scenario that cannot be varied)."""


@dataclass(frozen=True)
class Cell:
    """One point of the grid."""

    mu: float
    pitch_deg: float
    current: float

    @property
    def name(self) -> str:
        return f"mu{self.mu:g}_pitch{self.pitch_deg:g}_current{self.current:g}".replace(".", "p")


def cell_scenario(base: dict[str, Any], cell: Cell) -> dict[str, Any]:
    """The base scenario document with this cell's friction, last-plane pitch and current."""
    doc = json.loads(json.dumps(base))  # deep copy of plain YAML data
    if len(doc.get("planes") or []) < 2:
        raise SweepError(f"the base scenario {doc.get('name', '?')!r} needs a floor and at least one more plane")
    for name, value in (("mu", cell.mu), ("pitch_deg", cell.pitch_deg)):
        set_scenario_factor(doc, name, value)
    doc["current"] = [0.0, cell.current, 0.0]
    doc["name"] = cell.name
    doc["expect"] = {key: bound for key, bound in (base.get("expect") or {}).items() if key not in NOT_GATED}
    return doc


def sweep_spec(base_name: str, mus: list[float], pitches: list[float], currents: list[float],
               duration: float | None = None) -> dict[str, Any]:
    """The campaign spec document of a sweep (huhr_eval.campaign)."""
    from huhr_core.scenario import load_scenario

    base = yaml.safe_load(Path(load_scenario(base_name).source).read_text(encoding="utf-8"))
    body: dict[str, Any] = {
        "base": base_name, "plant": "nominal",
        "not_gated": [k for k in NOT_GATED if k in (base.get("expect") or {})],
        "factors": {"mu": {"values": list(mus)}, "pitch_deg": {"values": list(pitches)}, "current": {"values": list(currents)}},
    }
    if duration is not None:
        body["duration"] = duration
    return {"campaign": body}


def sweep(base_name: str, mus: list[float], pitches: list[float], currents: list[float], out: Path, jobs: int = 2,
          duration: float | None = None, address: str | None = None, progress: bool = False) -> list[dict[str, Any]]:
    """Run the grid as a campaign and write the sweep's tables; returns one row per cell."""
    from huhr_core.scenario import load_scenario

    if not (mus and pitches and currents):
        raise SweepError("the grid is empty: give at least one value each for --mu, --pitch and --current")
    base_path = load_scenario(base_name).source  # validates the base, and names the file in errors
    base = yaml.safe_load(Path(base_path).read_text(encoding="utf-8"))
    if duration is not None:
        base["duration"] = duration
    cells = [Cell(m, p, c) for m in mus for p in pitches for c in currents]
    (out / "cells").mkdir(parents=True, exist_ok=True)
    for cell in cells:
        (out / "cells" / f"{cell.name}.yaml").write_text(yaml.safe_dump(cell_scenario(base, cell), sort_keys=False))
    spec = spec_from_dict(sweep_spec(base_name, mus, pitches, currents, duration), "huhr sweep")
    outcome = run_campaign(spec, out, workers=max(1, jobs), address=address, progress=progress,
                           log=print if progress else (lambda _: None))
    if outcome.lost:
        raise SweepError(f"{len(outcome.lost)} cells lost to dying workers: run the same command again to run them")
    bounds = {key: float(bound) for key, bound in (base.get("expect") or {}).items() if key not in NOT_GATED}
    rows = []
    for result in outcome.rows:
        f, table = result["factors"], result["kpis"]
        rows.append({"mu": f["mu"], "pitch_deg": f["pitch_deg"], "current_mps": f["current"], "success": bool(result["success"]),
                     "failures": result["failures"], "fell_off": table.get("fell_off", False),
                     "bounds": bounds, **{k: table.get(k, math.nan) for k in COLUMNS}})
    (out / "sweep.json").write_text(json.dumps(rows, indent=2) + "\n")
    (out / "sweep.md").write_text(markdown(rows, base_name))
    return rows


def markdown(rows: list[dict[str, Any]], base_name: str) -> str:
    """The success table, one line per cell, and the success rate."""
    ok = sum(r["success"] for r in rows)
    lines = [
        f"# huhr sweep on `{base_name}`: {ok} of {len(rows)} cells succeed ({100.0 * ok / max(len(rows), 1):.0f} %)",
        "",
        f"Success: {_criteria(rows) or 'no bounds'} (the base scenario's expect), last plane reached, not fallen off."
        " Slip is reported, not gated.",
        "",
        "| mu | wall pitch (deg) | current y (m/s) | success | yaw error (rad) | transition (s) | climb (m) | slip ratio | fell off"
        " | why not |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(
            f"| {r['mu']:g} | {r['pitch_deg']:g} | {r['current_mps']:g} | {'yes' if r['success'] else '**no**'} "
            f"| {r['yaw_error_final_rad']:.3f} | {r['transition_duration_s']:.1f} | {r['climb_height_m']:.2f} "
            f"| {r['max_stance_slip_ratio']:.2f} | {r['fell_off']} | {'; '.join(r['failures'])} |"
        )
    return "\n".join(lines) + "\n"


def _criteria(rows: list[dict[str, Any]]) -> str:
    bounds = rows[0]["bounds"] if rows else {}
    return ", ".join(f"{key} {'<=' if key in LOWER_IS_BETTER else '>='} {bound:g}" for key, bound in bounds.items())


def add_parser(sub: Any) -> None:
    """Register ``huhr sweep`` on the CLI's subparsers."""
    s = sub.add_parser("sweep", help="robustness campaign: a grid of mu, wall pitch and current (a huhr campaign preset, on Ray)")
    s.add_argument("--base", default="paper", help="base scenario name or file (default: paper)")
    s.add_argument("--mu", type=float, nargs="+", default=[0.4, 0.6, 0.8], help="friction of every plane")
    s.add_argument("--pitch", type=float, nargs="+", default=[45.0, 90.0], help="pitch of the last plane, degrees")
    s.add_argument("--current", type=float, nargs="+", default=[0.0, 0.1], help="lateral water current (world +y), m/s")
    s.add_argument("--duration", type=float, default=None, help="sim seconds per cell (default: the base scenario's)")
    s.add_argument("--jobs", type=int, default=2, help="cells run at once: the CPUs of the local Ray cluster (default 2)")
    s.add_argument("--address", default=None, help="a Ray cluster's address (default: a local cluster)")
    s.add_argument("--out", default="bags/runs/sweep", help="output directory")
    s.add_argument("--min-success", type=float, default=0.9, help="exit 1 when fewer cells than this share succeed (default 0.9)")
    s.set_defaults(func=_cmd_sweep)


def _cmd_sweep(args: argparse.Namespace) -> int:
    out = Path(args.out)
    print(f"huhr sweep: {len(args.mu) * len(args.pitch) * len(args.current)} cells on {args.base} -> {out}")
    rows = sweep(args.base, args.mu, args.pitch, args.current, out, jobs=args.jobs, duration=args.duration, address=args.address,
                 progress=True)
    print((out / "sweep.md").read_text())
    return 0 if sum(r["success"] for r in rows) >= args.min_success * len(rows) else 1
