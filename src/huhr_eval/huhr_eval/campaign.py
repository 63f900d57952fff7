"""``huhr campaign``: a robustness campaign over scenario and plant parameters, on a Ray cluster.

    huhr campaign SPEC --out DIR [--address ADDR] [--workers N]

SPEC is a YAML file:

    campaign:
      base: paper                    # the base scenario: a name or a file
      duration: 70.0                 # sim seconds per cell (default: the base scenario's)
      plant: realistic               # nominal, a shipped plant profile or a plant file (huhr_sim_bridge.plant)
      not_gated: []                  # bounds of the base's ``expect`` reported but not judged
      min_success: 0.9               # exit 1 when a smaller share of the cells succeeds
      samples: 500                   # draws of the random factors (needed with ``range`` or ``choice``)
      sampling: {method: lhs, seed: 1}   # lhs (Latin hypercube) or uniform; the seed of the draws
      factors:
        mu: {range: [0.4, 0.8]}                  # drawn from [lo, hi]
        pitch_deg: {values: [45, 90]}            # a grid axis
        seed: {choice: [0, 1, 2, 3, 4, 5, 6, 7]} # drawn from a list
        plant.contact.friction_scale: {range: [0.8, 1.0]}

The factors (``FACTORS``; ``plant.SECTION.KEY`` is any key of a plant file, set over the base
plant's). The cells are the product of the ``values`` axes, in the spec's order, with the same
``samples`` draws of the ``range`` and ``choice`` factors at every grid point (a paired design).
The Latin hypercube stratifies each random factor: with 500 draws and 8 choices every choice comes
62 or 63 times. A draw is scipy's sampler with the seed, rounded to 6 significant digits: the same
spec gives the same cells.

Each cell runs the in-process reference loop (huhr_eval.inprocess) on its plant and is judged by
huhr_eval.kpis against the base scenario's ``expect`` (less ``not_gated``, which the results
report: a cell runs with every bound, so that a change of ``not_gated`` needs no rerun), the last
plane reached and not fallen off. The controller keeps the parameter file's assumptions (``allocation.mu``
included): it is told neither the friction nor the plant.

The cells run as Ray tasks, one CPU each: a local cluster of ``--workers`` CPUs by default, the
cluster at ``--address`` otherwise (every node with this workspace installed and sourced). A task
whose worker dies is run again on another (Ray's ``max_retries``); a cell that raises is a failed
cell with the cause ``error``. Each finished cell is written at once, atomically, to
``DIR/cells/<cell id>.json`` (the id: a hash of the cell's scenario and plant documents), and a
rerun skips the cells already there: an interrupted campaign goes on where it stopped.

Outputs: ``DIR/results.csv`` (one row per cell: id, factors, success, failure cause, failures,
KPIs, wall and CPU time), ``DIR/summary.md`` (success rate, failures by cause and where in the factor space
they sit), the plots ``DIR/success_map.png`` (the two leading varying factors),
``DIR/distributions.png`` (stance slip and transition time) and ``DIR/failure_causes.png``.
Exit status 1 when fewer than ``min_success`` of the cells succeed or a cell is lost.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import itertools
import json
import math
import os
import re
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from huhr_core.errors import FileRuleError, HuhrError, read_yaml
from huhr_eval.kpis import LOWER_IS_BETTER

FACTORS = {
    "mu": "friction coefficient of every plane",
    "pitch_deg": "pitch of the last plane, degrees",
    "distance": "distance of the last plane from the plane before, m",
    "current": "water current along world +y (lateral), m/s",
    "current_x": "water current along world +x, m/s",
    "current_z": "water current along world +z, m/s",
    "start_yaw": "start heading psi_0, rad",
    "desired_yaw": "desired heading psi_d, rad",
    "seed": "sensor-noise seed (an integer >= 0)",
}
"""The scenario factors a spec may vary, with what each sets; ``plant.SECTION.KEY`` sets a plant key."""
PLANT_PREFIX = "plant."
SPEC_KEYS = ("base", "duration", "plant", "not_gated", "min_success", "samples", "sampling", "factors")
METHODS = ("lhs", "uniform")
SIGNIFICANT = 6
"""Significant digits of a drawn value."""
MAX_RETRIES = 3
"""Times Ray runs a cell again whose worker died."""
MAX_CELLS = 100_000


class CampaignError(FileRuleError):
    """A campaign spec breaks a rule."""

    what = "campaign key"


# --------------------------------------------------------------------------- the spec
@dataclass(frozen=True)
class Factor:
    """One factor: ``kind`` values (a grid axis), range (drawn in [lo, hi]) or choice (drawn from values)."""

    name: str
    kind: str
    values: tuple[Any, ...] = ()
    lo: float = 0.0
    hi: float = 0.0

    @property
    def random(self) -> bool:
        return self.kind != "values"


@dataclass(frozen=True)
class Cell:
    """One run of a campaign: its factor values, the scenario and plant documents it runs, its id."""

    factors: dict[str, Any]
    scenario: dict[str, Any]
    plant: dict[str, Any]
    id: str


@dataclass(frozen=True)
class Spec:
    """A parsed campaign spec (module docstring)."""

    source: str
    base: str
    base_doc: dict[str, Any]
    plant: str
    plant_doc: dict[str, Any]
    factors: tuple[Factor, ...]
    not_gated: tuple[str, ...] = ()
    min_success: float = 0.9
    samples: int | None = None
    method: str = "lhs"
    sampling_seed: int = 0
    duration: float | None = None

    @property
    def factor_names(self) -> list[str]:
        return [f.name for f in self.factors]

    def cells(self) -> list[Cell]:
        """Every cell of the campaign, in a stable order; CampaignError on a value a scenario or plant refuses."""
        self._validate()
        grid = [f for f in self.factors if not f.random]
        drawn = [f for f in self.factors if f.random]
        points = list(itertools.product(*(f.values for f in grid)))
        draws = self._draws(drawn)
        cells = []
        for point in points:
            for draw in draws:
                values = dict(zip((f.name for f in grid), point)) | draw
                cells.append(self.cell({name: values[name] for name in self.factor_names}))
        return cells

    def _draws(self, drawn: list[Factor]) -> list[dict[str, Any]]:
        if not drawn:
            return [{}]
        assert self.samples is not None  # spec_from_dict requires it with random factors
        if self.method == "lhs":
            from scipy.stats import qmc

            u = qmc.LatinHypercube(d=len(drawn), seed=self.sampling_seed).random(self.samples)
        else:
            u = np.random.default_rng(self.sampling_seed).random((self.samples, len(drawn)))
        out = []
        for row in u:
            draw: dict[str, Any] = {}
            for f, x in zip(drawn, row):
                if f.kind == "range":
                    draw[f.name] = float(f"{f.lo + float(x) * (f.hi - f.lo):.{SIGNIFICANT}g}")
                else:
                    draw[f.name] = f.values[min(int(x * len(f.values)), len(f.values) - 1)]
            out.append(draw)
        return out

    def cell(self, factors: dict[str, Any]) -> Cell:
        """The cell of these factor values."""
        scenario = json.loads(json.dumps(self.base_doc))
        plant = json.loads(json.dumps(self.plant_doc))
        if self.duration is not None:
            scenario["duration"] = self.duration
        scenario["name"] = f"{scenario.get('name', 'base')}_cell"
        for name, value in factors.items():
            if name.startswith(PLANT_PREFIX):
                section, key = name[len(PLANT_PREFIX):].split(".", 1)
                plant["plant"].setdefault(section, {})[key] = value
            else:
                set_scenario_factor(scenario, name, value)
        digest = hashlib.sha256(json.dumps({"scenario": scenario, "plant": plant}, sort_keys=True).encode()).hexdigest()
        return Cell(dict(factors), scenario, plant, digest[:16])

    def _validate(self) -> None:
        """Every value of every factor loads as a scenario and a plant (huhr_core.scenario, huhr_sim_bridge.plant),
        the others at their first value: no scenario rule ties two factors, and a range is an interval, checked at its ends."""
        from huhr_core.scenario import load_scenario
        from huhr_sim_bridge.plant import plant_from_dict

        first = {f.name: f.values[0] if f.values else f.lo for f in self.factors}
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "cell.yaml"
            for f in self.factors:
                for value in f.values or (f.lo, f.hi):
                    cell = self.cell(first | {f.name: value})
                    try:
                        plant_from_dict(cell.plant, "<plant>")
                        path.write_text(yaml.safe_dump(cell.scenario, sort_keys=False), encoding="utf-8")
                        load_scenario(str(path))
                    except FileRuleError as exc:
                        raise CampaignError(self.source, f"campaign.factors.{f.name}", f"gives {value!r}, which the {exc.what} "
                                            f"'{exc.key}' refuses: it {exc.rule}") from None


def set_scenario_factor(doc: dict[str, Any], name: str, value: Any) -> None:
    """Set one scenario factor (``FACTORS``) on a scenario document."""
    planes = doc["planes"]
    if name == "mu":
        for plane in planes:
            plane["mu"] = value
    elif name in ("pitch_deg", "distance"):
        planes[-1][name] = value
    elif name.startswith("current"):
        current = list(doc.get("current") or [0.0, 0.0, 0.0])
        current["xyz".index(name[-1]) if name != "current" else 1] = value
        doc["current"] = current
    elif name == "start_yaw":
        doc["start"] = {**(doc.get("start") or {}), "yaw": value}
    else:  # desired_yaw, seed
        doc[name] = value


def _number(source: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CampaignError(source, key, f"must be a finite number, got {value!r}")
    return float(value)


def _factor(source: str, name: str, body: Any) -> Factor:
    key = f"campaign.factors.{name}"
    if not (name in FACTORS or re.fullmatch(r"plant\.[a-z_]+\.[a-z_]+", name)):
        raise CampaignError(source, key, f"is not a factor (known: {', '.join(FACTORS)}, plant.SECTION.KEY)")
    if not isinstance(body, dict) or len(body) != 1 or next(iter(body)) not in ("values", "range", "choice"):
        raise CampaignError(source, key, "must be one of {values: [...]}, {range: [lo, hi]}, {choice: [...]}")
    kind, raw = next(iter(body.items()))
    if name == "seed" and isinstance(raw, str):
        from huhr_eval.seeds import SeedsError, parse_seeds

        try:
            raw = parse_seeds(raw)
        except SeedsError as exc:
            raise CampaignError(source, f"{key}.{kind}", str(exc).replace("--seeds: ", "")) from None
    if kind == "range":
        if name == "seed":
            raise CampaignError(source, f"{key}.range", "is not for the seed, an integer: use values or choice")
        if not isinstance(raw, list) or len(raw) != 2:
            raise CampaignError(source, f"{key}.range", f"must be [lo, hi], got {raw!r}")
        lo, hi = (_number(source, f"{key}.range", x) for x in raw)
        if not lo < hi:
            raise CampaignError(source, f"{key}.range", f"must be [lo, hi] with lo < hi, got {raw!r}")
        return Factor(name, kind, lo=lo, hi=hi)
    if not isinstance(raw, list) or not raw:
        raise CampaignError(source, f"{key}.{kind}", f"must be a non-empty list, got {raw!r}")
    if len({json.dumps(v, sort_keys=True) for v in raw}) != len(raw):
        raise CampaignError(source, f"{key}.{kind}", f"holds a value twice: {raw!r}")
    return Factor(name, kind, values=tuple(raw))


def _plant_doc(source: str, plant: str) -> dict[str, Any]:
    """The plant file's document (``{"plant": {"name": ...}}`` for the nominal plant)."""
    from huhr_sim_bridge.plant import NOMINAL, PlantError, load_plant

    try:
        loaded = load_plant(plant)
    except PlantError as exc:
        raise CampaignError(source, "campaign.plant", f"{plant!r}: {exc}") from None
    if loaded.source == "<nominal>" or plant == NOMINAL:
        return {"plant": {"name": NOMINAL}}
    return read_yaml(loaded.source, CampaignError)


def spec_from_dict(doc: Any, source: str) -> Spec:
    """A Spec from a parsed spec document; raises CampaignError naming the key."""
    from huhr_core.scenario import load_scenario

    if not isinstance(doc, dict) or set(doc) != {"campaign"} or not isinstance(doc["campaign"], dict):
        raise CampaignError(source, "<file>", "must hold one mapping 'campaign:'")
    body = doc["campaign"]
    for key in body:
        if key not in SPEC_KEYS:
            raise CampaignError(source, f"campaign.{key}", f"is not a key (known: {', '.join(SPEC_KEYS)})")
    base = body.get("base", "paper")
    if not isinstance(base, str) or not base:
        raise CampaignError(source, "campaign.base", f"must be a scenario name or file, got {base!r}")
    try:
        base_path = load_scenario(base).source
    except FileRuleError as exc:
        raise CampaignError(source, "campaign.base", f"{base!r}: {exc}") from None
    base_doc = yaml.safe_load(Path(base_path).read_text(encoding="utf-8"))
    if len(base_doc.get("planes") or []) < 2:
        raise CampaignError(source, "campaign.base", f"{base!r} needs a floor and at least one more plane")
    duration = body.get("duration")
    if duration is not None and not _number(source, "campaign.duration", duration) > 0:
        raise CampaignError(source, "campaign.duration", f"must be > 0 s, got {duration!r}")
    plant = body.get("plant", "nominal")
    if not isinstance(plant, str) or not plant:
        raise CampaignError(source, "campaign.plant", f"must be a plant name or file, got {plant!r}")
    not_gated = body.get("not_gated", []) or []
    expect = base_doc.get("expect") or {}
    if not isinstance(not_gated, list) or any(k not in expect for k in not_gated):
        raise CampaignError(source, "campaign.not_gated", f"must list bounds of the base's expect (known: {', '.join(expect)})")
    min_success = _number(source, "campaign.min_success", body.get("min_success", 0.9))
    if not 0.0 <= min_success <= 1.0:
        raise CampaignError(source, "campaign.min_success", f"must lie in [0, 1], got {min_success:g}")
    factors_doc = body.get("factors")
    if not isinstance(factors_doc, dict) or not factors_doc:
        raise CampaignError(source, "campaign.factors", "must map at least one factor to its values, range or choice")
    factors = tuple(_factor(source, str(name), f) for name, f in factors_doc.items())
    samples = body.get("samples")
    if any(f.random for f in factors):
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise CampaignError(source, "campaign.samples", f"must be an integer >= 1 with range or choice factors, got {samples!r}")
    elif samples is not None:
        raise CampaignError(source, "campaign.samples", "is for range or choice factors: every factor here is a grid axis (values)")
    sampling = body.get("sampling", {}) or {}
    if not isinstance(sampling, dict) or set(sampling) - {"method", "seed"}:
        raise CampaignError(source, "campaign.sampling", "must be a mapping with keys among method, seed")
    method = sampling.get("method", "lhs")
    if method not in METHODS:
        raise CampaignError(source, "campaign.sampling.method", f"must be one of {', '.join(METHODS)}, got {method!r}")
    seed = sampling.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise CampaignError(source, "campaign.sampling.seed", f"must be an integer >= 0, got {seed!r}")
    count = math.prod(len(f.values) for f in factors if not f.random) * (samples or 1)
    if count > MAX_CELLS:
        raise CampaignError(source, "campaign.factors", f"give {count} cells, more than {MAX_CELLS}")
    spec = Spec(source=source, base=base, base_doc=base_doc, plant=plant, plant_doc=_plant_doc(source, plant), factors=factors,
                not_gated=tuple(not_gated), min_success=min_success, samples=samples, method=method, sampling_seed=seed,
                duration=None if duration is None else float(duration))
    for f in factors:
        if f.name.startswith(PLANT_PREFIX):
            section = f.name.split(".")[1]
            if not isinstance(spec.plant_doc["plant"].get(section, {}), dict):
                raise CampaignError(source, f"campaign.factors.{f.name}", f"sets a key of plant.{section}, which is not a mapping")
    return spec


def load_spec(path: str | os.PathLike[str]) -> Spec:
    """Read and check a spec file (module docstring); raises CampaignError."""
    return spec_from_dict(read_yaml(path, CampaignError), str(path))


# --------------------------------------------------------------------------- a cell's run (a worker's job)
def run_cell(cell: Cell) -> dict[str, Any]:
    """Run one cell in process on its plant; its result: factors, success, failures, cause, KPIs, wall and CPU time."""
    from huhr_core.params import load_params
    from huhr_core.scenario import load_scenario
    from huhr_eval import inprocess, kpis
    from huhr_sim_bridge.plant import plant_from_dict

    start, cpu = time.perf_counter(), time.process_time()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"{cell.id}.yaml"
            path.write_text(yaml.safe_dump(cell.scenario, sort_keys=False), encoding="utf-8")
            scenario = load_scenario(str(path))
        params, plant = load_params(), plant_from_dict(cell.plant, "<campaign cell>")
        table = kpis.compute(inprocess.run(params, scenario, plant=plant), params, scenario)
        failures = list(table["failures"])
    except Exception as exc:  # a cell that raises is a failed cell, recorded with its error
        table, failures = {}, [f"error: {type(exc).__name__}: {exc}"]
    return {"id": cell.id, "factors": cell.factors, "success": not failures, "cause": cause_of(failures[0]) if failures else "",
            "failures": failures, "kpis": {k: v for k, v in table.items() if k not in ("failures", "success")},
            "wall_s": time.perf_counter() - start, "cpu_s": time.process_time() - cpu, "scenario": cell.scenario, "plant": cell.plant}


def cause_of(failure: str) -> str:
    """The cause of one failure line of huhr_eval.kpis: the KPI of a bound, or the event."""
    if failure.startswith("error:"):
        return "error"
    match = re.match(r"(\w+) = ", failure)
    return match[1] if match else failure


def judged(spec: Spec, result: dict[str, Any]) -> dict[str, Any]:
    """A stored result judged by the spec: its failures less the ``not_gated`` bounds' (a cell runs with every bound
    of the base, so that ``not_gated`` changes the verdict of stored cells without running them again)."""
    failures = [f for f in result["failures"] if cause_of(f) not in spec.not_gated]
    return {**result, "failures": failures, "success": not failures, "cause": cause_of(failures[0]) if failures else ""}


# --------------------------------------------------------------------------- the campaign
@dataclass
class Outcome:
    """What ``run_campaign`` did: ``rows`` the finished cells' results in cell order."""

    rows: list[dict[str, Any]]
    cells: int
    skipped: int
    ran: int
    lost: list[str] = field(default_factory=list)

    @property
    def succeeded(self) -> int:
        return sum(bool(r["success"]) for r in self.rows)


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so that a reader sees the old file or the whole new one, never a part."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def finished(cells_dir: Path, cell: Cell) -> dict[str, Any] | None:
    """The stored result of a cell, or None when it has not run (or its file does not parse)."""
    path = cells_dir / f"{cell.id}.json"
    try:
        result = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return result if isinstance(result, dict) and result.get("id") == cell.id else None


Runner = Callable[[Cell], dict[str, Any]]


def run_campaign(spec: Spec, out: Path, workers: int = 2, address: str | None = None, runner: Runner = run_cell,
                 progress: bool = True, log: Callable[[str], None] = print, run: bool = True) -> Outcome:
    """Run the spec's cells not yet in ``out/cells`` on Ray (none unless ``run``), then write the tables and plots
    of the finished cells."""
    cells = spec.cells()
    cells_dir = out / "cells"
    cells_dir.mkdir(parents=True, exist_ok=True)
    done = {c.id: r for c in cells if (r := finished(cells_dir, c)) is not None}
    todo = [c for c in cells if c.id not in done]
    log(f"huhr campaign: {len(cells)} cells on {spec.base} (plant {spec.plant}) -> {out}: "
        f"{len(done)} finished already, skipped; {len(todo) if run else 0} to run")
    lost: list[str] = []
    before = len(done)
    try:
        if todo and run:
            lost = _run_on_ray(todo, cells_dir, done, workers, address, runner, progress)
    finally:  # interrupted too: the tables and plots of the cells finished so far
        rows = [judged(spec, done[c.id]) for c in cells if c.id in done]
        outcome = Outcome(rows=rows, cells=len(cells), skipped=before, ran=len(done) - before, lost=lost)
        write_outputs(spec, out, outcome)
    return outcome


def _task(runner: Runner, cell: Cell) -> dict[str, Any]:
    """One Ray task: ``runner(cell)`` (a plain function, which ``ray.remote`` needs, around any callable)."""
    return runner(cell)


def _run_on_ray(todo: list[Cell], cells_dir: Path, done: dict[str, dict[str, Any]], workers: int, address: str | None,
                runner: Runner, progress: bool) -> list[str]:
    """Run the cells as Ray tasks and store each result as it comes; the ids of the cells lost."""
    import logging

    import ray
    from tqdm import tqdm

    started = not ray.is_initialized()
    if started:
        if address is None:
            # Ray starts its workers 15 nicer than itself (worker_niceness) to keep its daemons responsive; here the
            # workers are the work: they run at the command's own priority (``nice huhr campaign ...`` ranks it all).
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, logging_level=logging.ERROR,
                     _system_config={"worker_niceness": 0})
        else:
            ray.init(address=address, log_to_driver=False, logging_level=logging.WARNING)
    lost: list[str] = []
    try:
        task = ray.remote(num_cpus=1, max_retries=MAX_RETRIES)(_task)
        pending = {task.remote(runner, cell): cell for cell in todo}
        bar = tqdm(total=len(todo), unit="cell", desc="  huhr campaign", file=sys.stdout, disable=not progress,
                   mininterval=1.0 if sys.stdout.isatty() else 30.0)
        with bar:
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                for ref in ready:
                    cell = pending.pop(ref)
                    try:
                        result = ray.get(ref)
                    except ray.exceptions.RayError:  # its workers died MAX_RETRIES + 1 times: a rerun tries it again
                        lost.append(cell.id)
                        continue
                    write_atomic(cells_dir / f"{cell.id}.json", json.dumps(result, indent=1) + "\n")
                    done[cell.id] = result
                    bar.set_postfix_str(f"{sum(bool(r['success']) for r in done.values())}/{len(done)} ok", refresh=False)
                    bar.update(1)
    finally:
        if started:
            ray.shutdown()
    return lost


# --------------------------------------------------------------------------- tables and plots
def kpi_columns(rows: Sequence[dict[str, Any]]) -> list[str]:
    """The scalar KPIs of the rows, in the order huhr_eval.kpis gives them."""
    keys: dict[str, None] = {}
    for r in rows:
        for k, v in r["kpis"].items():
            if isinstance(v, (int, float, bool)) or v is None:
                keys.setdefault(k, None)
    return list(keys)


def write_outputs(spec: Spec, out: Path, outcome: Outcome) -> None:
    """``results.csv``, ``summary.md`` and the three plots of the finished cells."""
    rows = outcome.rows
    names = spec.factor_names
    columns = kpi_columns(rows)
    with (out / "results.csv.tmp").open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["cell_id", *names, "success", "failure_cause", "failures", *columns, "wall_s", "cpu_s"])
        for r in rows:
            w.writerow([r["id"], *(r["factors"][n] for n in names), r["success"], r["cause"], "; ".join(r["failures"]),
                        *(r["kpis"].get(k, "") for k in columns), f"{r['wall_s']:.3f}", f"{r['cpu_s']:.3f}" if "cpu_s" in r else ""])
    os.replace(out / "results.csv.tmp", out / "results.csv")
    write_atomic(out / "summary.md", summary_md(spec, outcome))
    if rows:
        plot_success_map(spec, rows, out / "success_map.png")
        plot_distributions(spec, rows, out / "distributions.png")
        plot_failure_causes(rows, out / "failure_causes.png")


def varying(spec: Spec, rows: Sequence[dict[str, Any]]) -> list[str]:
    """The factors that take more than one value over the rows, in the spec's order."""
    return [n for n in spec.factor_names if len({json.dumps(r["factors"][n]) for r in rows}) > 1]


def _numeric(rows: Sequence[dict[str, Any]], name: str) -> bool:
    return all(isinstance(r["factors"][name], (int, float)) and not isinstance(r["factors"][name], bool) for r in rows)


def where(spec: Spec, rows: Sequence[dict[str, Any]], among: Sequence[dict[str, Any]]) -> str:
    """Where ``rows`` sit in the factor space of ``among``: per varying numeric factor, their range and median."""
    parts = []
    for n in varying(spec, among):
        if _numeric(among, n):
            v = np.array([float(r["factors"][n]) for r in rows])
            parts.append(f"{n} {v.min():.3g}-{v.max():.3g} (median {np.median(v):.3g})")
        else:
            parts.append(f"{n} " + ", ".join(sorted({str(r['factors'][n]) for r in rows})))
    return "; ".join(parts)


def summary_md(spec: Spec, outcome: Outcome) -> str:
    """The success rate, the failures by cause with where they sit, and the medians and worst of the KPIs."""
    rows, n = outcome.rows, len(outcome.rows)
    ok = outcome.succeeded
    gated = [k for k in (spec.base_doc.get("expect") or {}) if k not in spec.not_gated]
    bounds = ", ".join(f"{k} {'<=' if k in LOWER_IS_BETTER else '>='} {spec.base_doc['expect'][k]:g}" for k in gated)
    lines = [f"# huhr campaign `{Path(spec.source).name}`: {ok} of {n} cells succeed ({100.0 * ok / max(n, 1):.1f} %)", "",
             f"Base `{spec.base}` ({spec.duration or spec.base_doc.get('duration')} s), plant `{spec.plant}`, "
             f"{outcome.cells} cells ({n} finished, {len(outcome.lost)} lost); factors: "
             + ", ".join(_describe(f) for f in spec.factors) + ".", "",
             f"Success: {bounds or 'no bounds'}, last plane reached, not fallen off"
             + (f"; reported, not gated: {', '.join(spec.not_gated)}." if spec.not_gated else "."), ""]
    failed = [r for r in rows if not r["success"]]
    if failed:
        lines += ["| cause (the first failure of a cell) | cells | share | cells failing it at all | where |",
                  "| --- | --- | --- | --- | --- |"]
        anywhere = Counter(cause_of(f) for r in failed for f in set(r["failures"]))
        for cause, count in Counter(r["cause"] for r in failed).most_common():
            mine = [r for r in failed if r["cause"] == cause]
            lines.append(f"| {cause} | {count} | {100.0 * count / n:.1f} % | {anywhere[cause]} | {where(spec, mine, rows)} |")
        lines.append("")
    lines += ["| KPI | median | worst | bound |", "| --- | --- | --- | --- |"]
    for key in ("transition_duration_s", "max_stance_slip_ratio", "climb_height_m", "yaw_error_final_rad", "min_normal_force_margin",
                "max_abs_thrust_n"):
        v = np.array([float(r["kpis"].get(key, math.nan)) for r in rows], dtype=float)
        v = v[np.isfinite(v)]
        if v.size:
            worst = v.max() if key in LOWER_IS_BETTER or key.startswith("max_") else v.min()
            bound = (spec.base_doc.get("expect") or {}).get(key)
            lines.append(f"| {key} | {np.median(v):.3g} | {worst:.3g} | {'' if bound is None else f'{bound:g}'} |")
    return "\n".join(lines) + "\n"


def _describe(f: Factor) -> str:
    if f.kind == "range":
        return f"{f.name} in [{f.lo:g}, {f.hi:g}]"
    return f"{f.name} {'from' if f.kind == 'choice' else 'in'} {{{', '.join(str(v) for v in f.values)}}}"


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _cause_colours(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    import matplotlib

    causes = [c for c, _ in Counter(r["cause"] for r in rows if not r["success"]).most_common()]
    palette = matplotlib.colormaps["tab10"]
    return {c: palette((k + 1) % 10) for k, c in enumerate(causes)}


def plot_success_map(spec: Spec, rows: Sequence[dict[str, Any]], path: Path) -> None:
    """Success over the two leading varying factors: a share per grid point, or each cell's outcome."""
    from huhr_eval.figures import DPI

    plt = _plt()
    axes = [n for n in varying(spec, rows) if _numeric(rows, n)][:2]
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    if len(axes) == 2:
        xs, ys = ([float(r["factors"][n]) for r in rows] for n in axes)
        gridded = len(set(xs)) <= 12 and len(set(ys)) <= 12
        if gridded:
            ux, uy = sorted(set(xs)), sorted(set(ys))
            share = np.full((len(uy), len(ux)), np.nan)
            for i, y in enumerate(uy):
                for j, x in enumerate(ux):
                    mine = [r for r, a, b in zip(rows, xs, ys) if a == x and b == y]
                    if mine:
                        share[i, j] = sum(bool(r["success"]) for r in mine) / len(mine)
                        ax.text(j, i, f"{sum(bool(r['success']) for r in mine)}/{len(mine)}", ha="center", va="center", fontsize=9)
            image = ax.imshow(share, origin="lower", cmap="RdYlGn", vmin=0.0, vmax=1.0, aspect="auto")
            ax.set_xticks(range(len(ux)), [f"{x:g}" for x in ux])
            ax.set_yticks(range(len(uy)), [f"{y:g}" for y in uy])
            fig.colorbar(image, ax=ax, label="share of cells that succeed")
        else:
            ok = [k for k, r in enumerate(rows) if r["success"]]
            ax.scatter([xs[k] for k in ok], [ys[k] for k in ok], s=14, c="tab:green", alpha=0.6, label=f"success ({len(ok)})")
            for cause, colour in _cause_colours(rows).items():
                ks = [k for k, r in enumerate(rows) if not r["success"] and r["cause"] == cause]
                ax.scatter([xs[k] for k in ks], [ys[k] for k in ks], s=30, marker="x", color=colour, label=f"{cause} ({len(ks)})")
            ax.legend(fontsize=8, loc="best")
        ax.set_xlabel(f"{axes[0]} ({FACTORS.get(axes[0], 'plant key')})")
        ax.set_ylabel(f"{axes[1]} ({FACTORS.get(axes[1], 'plant key')})")
    elif len(axes) == 1:
        xs = [float(r["factors"][axes[0]]) for r in rows]
        colours = ["tab:green" if r["success"] else "tab:red" for r in rows]
        ax.scatter(xs, [1.0 if r["success"] else 0.0 for r in rows], c=colours, s=20)
        ax.set_yticks([0.0, 1.0], ["failed", "succeeded"])
        ax.set_xlabel(f"{axes[0]} ({FACTORS.get(axes[0], 'plant key')})")
    else:
        ax.text(0.5, 0.5, "no numeric factor varies", ha="center", va="center", transform=ax.transAxes)
    ok = sum(bool(r["success"]) for r in rows)
    ax.set_title(f"{ok} of {len(rows)} cells succeed ({100.0 * ok / len(rows):.1f} %), plant {spec.plant}, base {spec.base}")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def plot_distributions(spec: Spec, rows: Sequence[dict[str, Any]], path: Path) -> None:
    """Histograms of the stance slip ratio and the transition time, with the median, the worst and the bound."""
    from huhr_eval.figures import DPI

    plt = _plt()
    expect = spec.base_doc.get("expect") or {}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, label in zip(axes, ("max_stance_slip_ratio", "transition_duration_s"), ("max stance slip ratio", "transition time (s)")):
        v = np.array([float(r["kpis"].get(key, math.nan)) for r in rows], dtype=float)
        finite = v[np.isfinite(v)]
        if finite.size:
            counts, edges = np.histogram(finite, bins=min(40, max(5, finite.size // 8)))
            ax.stairs(counts, edges, fill=True, color="tab:blue", alpha=0.8)
            ax.axvline(float(np.median(finite)), color="k", lw=1.2, label=f"median {np.median(finite):.3g}")
            ax.axvline(float(finite.max()), color="tab:orange", lw=1.2, ls=":", label=f"worst {finite.max():.3g}")
        if key in expect:
            ax.axvline(float(expect[key]), color="tab:red", lw=1.5, ls="--" if key in spec.not_gated else "-",
                       label=f"bound {expect[key]:g}" + (" (not gated)" if key in spec.not_gated else ""))
        missing = int(v.size - finite.size)
        ax.set_title(label + (f" ({missing} cells without one)" if missing else ""))
        ax.set_xlabel(label)
        ax.set_ylabel("cells")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def plot_failure_causes(rows: Sequence[dict[str, Any]], path: Path) -> None:
    """The failed cells by cause (the first failure of each), a bar each."""
    from huhr_eval.figures import DPI

    plt = _plt()
    counts = Counter(r["cause"] for r in rows if not r["success"]).most_common()
    colours = _cause_colours(rows)
    fig, ax = plt.subplots(figsize=(7.5, 0.6 * max(len(counts), 2) + 1.2))
    if counts:
        ax.barh([c for c, _ in counts][::-1], [k for _, k in counts][::-1], color=[colours[c] for c, _ in counts][::-1])
        for y, (_, k) in enumerate(counts[::-1]):
            ax.text(k, y, f" {k}", va="center", fontsize=9)
    else:
        ax.text(0.5, 0.5, "no cell failed", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("failed cells")
    ax.set_title(f"failure causes: {sum(k for _, k in counts)} of {len(rows)} cells failed")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


# --------------------------------------------------------------------------- the command
def add_parser(sub: Any) -> None:
    """Register ``huhr campaign`` on the CLI's subparsers."""
    s = sub.add_parser("campaign", help="robustness campaign from a YAML spec, on Ray, resumable")
    s.add_argument("spec", help="the campaign spec (YAML; huhr_eval.campaign)")
    s.add_argument("--out", required=True, help="output directory (its cells/ holds the finished cells: a rerun skips them)")
    s.add_argument("--address", default=None, help="a Ray cluster's address (default: a local cluster)")
    s.add_argument("--workers", type=int, default=2, help="CPUs of the local cluster (default 2; with --address the cluster's own)")
    s.add_argument("--no-run", action="store_true", help="run nothing: the tables and plots of the cells finished so far")
    s.set_defaults(func=_cmd_campaign)


def _cmd_campaign(args: argparse.Namespace) -> int:
    if args.workers < 1:
        raise HuhrError(f"--workers must be >= 1, got {args.workers}")
    spec = load_spec(args.spec)
    out = Path(args.out)
    outcome = run_campaign(spec, out, workers=args.workers, address=args.address, run=not args.no_run)
    print((out / "summary.md").read_text(encoding="utf-8"))
    if len(outcome.rows) + len(outcome.lost) < outcome.cells:
        print(f"huhr campaign: {outcome.cells - len(outcome.rows)} cells not run yet: run without --no-run to run them", file=sys.stderr)
        return 1
    if outcome.lost:
        print(f"huhr campaign: {len(outcome.lost)} cells lost (their workers died {MAX_RETRIES + 1} times): "
              f"rerun the same command to run them", file=sys.stderr)
    return 0 if not outcome.lost and outcome.succeeded >= spec.min_success * outcome.cells else 1
