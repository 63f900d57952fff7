"""The golden bags that ``huhr replay`` checks the controller against (``huhr golden``, whose
command is huhr_bringup.golden_cmd: regenerating records on the stack).

    huhr golden list                      # names, sim durations, sizes, the closest decision edge
    huhr golden check [NAME ...]          # replay each one (portable; --exact); exit 1 if any differs
    huhr golden regenerate [NAME ...]     # re-record them after an intended behaviour change

The golden set is every directory of ``bags/golden/`` (``--dir``) holding a ``scenario.yaml``:

    bags/golden/<name>/scenario.yaml      the run's scenario (the source of truth; edit it by hand)
    bags/golden/<name>/params.yaml        a copy of the parameter file it was recorded with
    bags/golden/<name>/bag/               the rosbag2 directory (metadata.yaml + bag_0.mcap)

Each golden bag is a *complete* short run from t = 0, not a window cut out of a long run: the
CPG oscillators, the pitch-rise detector and the mode switcher carry state from step to step,
and fresh nodes start from their initial state, so a replay must start where the recorded run
started. The excerpts of the paper's scenario are therefore short scenarios of their own (the
wall moved closer, the duration cut), each commented in its scenario.yaml.

``regenerate`` runs each scenario on the whole recorded stack (``huhr run``: bridge, the four
nodes, the recorder), compares the new bag with the old one topic by topic and field by field
(sensors and outputs: a change of the controller changes the trajectory, so the sensors differ
too), prints what changed, by how much and from when, and then replaces the bag and
params.yaml. Commit the result together with the change that caused it.

``list`` also prints how close each bag comes to the edge of a discrete decision
(huhr_eval.edges): the smallest margin of a computed input (a stance flag's v_i, c2, the
pitch rise, a leg's plane, a thruster's limit) over the run. A margin near rounding noise
(below 1e-9) means that another CPU may take the other branch there; such a bag is fragile and
is better re-cut (another duration or start). The recorded range against D is shown too, but
its bits are the same on any CPU.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from huhr_core.errors import HuhrError

DEFAULT_DIR = Path("bags/golden")
BUDGET_BYTES = 5_000_000
"""The golden bags together stay under this: the repository stays small to clone."""
Recorder = Callable[[Any, Any, Path], dict[str, Any]]
"""Records a scenario on the stack: (params, scenario, out directory) -> KPI table."""


class GoldenError(HuhrError):
    """A missing golden directory or bag."""


def golden_names(root: Path, names: list[str] | None = None) -> list[str]:
    """The golden bags under ``root`` (directories with a scenario.yaml), or the ``names`` given, checked."""
    if not root.is_dir():
        raise GoldenError(f"{root}: no such directory (run from the repository root, or pass --dir)")
    known = sorted(d.name for d in root.iterdir() if (d / "scenario.yaml").is_file())
    if not names:
        if not known:
            raise GoldenError(f"{root}: no golden bag (a directory with a scenario.yaml)")
        return known
    unknown = [n for n in names if n not in known]
    if unknown:
        raise GoldenError(f"{root / unknown[0]}: not a golden bag (known: {', '.join(known) or 'none'})")
    return list(names)


def bag_bytes(path: Path) -> int:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file()) if path.is_dir() else 0


def _mb(n: int) -> str:
    return f"{n / 1e6:.2f} MB"


def changes(old_bag: Path, new_bag: Path, tolerance: Any = None) -> tuple[list[Any], str]:
    """(topic diffs, text) of two recordings of one scenario: every stepped topic both have,
    compared exactly unless a ``tolerance`` (huhr_eval.compare.Tolerance) is given."""
    from huhr_bag.reader import read_run
    from huhr_eval.compare import EXACT, compare_topic, table

    old, new = read_run(old_bag), read_run(new_bag)
    topics = [t for t in old.stepped if t in new.stepped]
    diffs = []
    for t in topics:
        diffs.append(compare_topic(t, {s: _decode(old, t, d) for s, d in old.stepped[t].items()},
                                   {s: _decode(new, t, d) for s, d in new.stepped[t].items()}, tolerance or EXACT))
    changed = [d for d in diffs if not d.ok()]
    if not changed:
        return diffs, f"unchanged: every field of {len(diffs)} topics is equal"
    fields = [(f.first_ns, f"{d.topic}.{f.name}") for d in diffs for f in d.beyond()]
    total = sum(len(d.fields) for d in diffs)
    first = min((x for x in fields if x[0] is not None), default=None)
    head = f"{len(fields)} of {total} fields changed" + (f", first at t = {first[0] / 1e9:.2f} s ({first[1]})" if first else "")
    counts = [f"{d.topic}: {d.expected} -> {d.actual} messages" for d in changed if d.expected != d.actual]
    return diffs, "\n".join([head + (f"; {', '.join(counts)}" if counts else ""), table(changed, only_changed=True)])


def _decode(run: Any, topic: str, data: bytes) -> Any:
    from huhr_bag.reader import decode

    return decode(run, topic, data)


def _check_complete(bag: Path) -> None:
    """Every stepped topic has one message per step: else the run dropped a step, and is no golden bag."""
    from huhr_bag.reader import read_run

    run = read_run(bag)
    short = {t: len(m) for t, m in run.stepped.items() if len(m) != len(run.steps)}
    if short or run.duplicates:
        raise GoldenError(f"{bag}: the recorded run is not one message per step ({len(run.steps)} steps; {short or run.duplicates}); "
                          "the old golden bag is kept (see the nodes' logs: a lockstep timeout?)")


def regenerate(root: Path, names: list[str], record: Recorder, params_file: str | None = None) -> int:
    """Re-record each golden bag with ``record`` (``huhr run``'s stack: huhr_bringup.run.run_stack);
    prints the changes; returns 0 (raises HuhrError on failure)."""
    from huhr_core.params import load_params
    from huhr_core.scenario import load_scenario

    params = load_params(params_file)
    with tempfile.TemporaryDirectory(prefix="huhr_golden_") as tmp:
        for name in names:
            target = root / name
            scenario = load_scenario(str(target / "scenario.yaml"))
            print(f"golden {name}: recording {scenario.name} ({scenario.duration:g} s) on the stack", flush=True)
            out = Path(tmp) / name
            table = record(params, scenario, out)
            print(f"  transition at {table.get('transition_start_s', float('nan')):.2f} s, climbed "
                  f"{table.get('climb_height_m', float('nan')):.2f} m, {table.get('real_time_factor', float('nan')):.2f}x real time")
            _check_complete(out / "bag")
            old = target / "bag"
            if old.is_dir():
                try:
                    _, text = changes(old, out / "bag")
                except HuhrError as exc:
                    text = f"the old bag does not read ({exc}); replaced"
                print(f"  changes against the old bag ({_mb(bag_bytes(old))}):")
                print("\n".join(f"    {line}" for line in text.splitlines()))
                shutil.rmtree(old)
            else:
                print("  new golden bag")
            shutil.copytree(out / "bag", old)
            if (out / "params.yaml").is_file():
                shutil.copyfile(out / "params.yaml", target / "params.yaml")
            print(f"  wrote {old} ({_mb(bag_bytes(old))})", flush=True)
    total = sum(bag_bytes(root / n / "bag") for n in golden_names(root))
    print(f"golden: {len(names)} regenerated; all golden bags together {_mb(total)}"
          + (f" (over the {_mb(BUDGET_BYTES)} budget: shorten a scenario)" if total > BUDGET_BYTES else ""))
    return 0


def check(root: Path, names: list[str], tolerance: Any = None) -> int:
    """Replay each golden bag; 0 if every one is equal within the tolerance (default: the portable
    one of huhr_eval.compare), else 1."""
    from huhr_eval.compare import PORTABLE
    from huhr_eval.replay import run_replay

    tolerance = PORTABLE if tolerance is None else tolerance
    failed = []
    for name in names:
        if run_replay(str(root / name), tolerance) != 0:
            failed.append(name)
    print(f"golden: {len(names) - len(failed)} of {len(names)} replay equal" + (f"; differ: {', '.join(failed)}" if failed else ""))
    return 1 if failed else 0


def closest_edges(bag: Path, scenario: Any, params: Any) -> list[Any]:
    """The closest edge of each discrete decision in a recorded run (huhr_eval.edges)."""
    from huhr_bag.reader import read_run
    from huhr_eval.edges import Edges

    return Edges(read_run(bag), params, scenario.pitches).closest()


def list_bags(root: Path, params_file: str | None = None) -> int:
    from huhr_core.params import load_params
    from huhr_core.scenario import load_scenario
    from huhr_eval.edges import NOISE

    params = load_params(params_file)
    total = 0
    for name in golden_names(root):
        s = load_scenario(str(root / name / "scenario.yaml"))
        size = bag_bytes(root / name / "bag")
        total += size
        if not size:
            print(f"  {name:12s} {s.duration:6.1f} s  no bag yet: run `huhr golden regenerate`")
            continue
        edges = closest_edges(root / name / "bag", s, params)
        computed = [e for e in edges if e.computed]
        print(f"  {name:12s} {s.duration:6.1f} s  {_mb(size)}  closest edge: "
              + (f"{computed[0].margin:.2g}" + (" (WITHIN ROUNDING NOISE: fragile on another CPU)" if computed[0].margin < NOISE else "")
                 if computed else "none"))
        for e in edges:
            print(f"      {e.text()}")
    print(f"  {'total':12s} {'':8s} {_mb(total)} (budget {_mb(BUDGET_BYTES)})")
    return 0
