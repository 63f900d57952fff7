"""The ``huhr`` command.

    huhr params [FILE]            check the parameter file and print every value with its unit
    huhr scenario NAME|FILE       check a scenario and print its planes
    huhr sim [--scenario S]       closed loop in one process: huhr_core + MuJoCo, no DDS
                                  (sim, run, seeds: --params-overlay FILE|PROFILE puts some keys over the file)
    huhr demo [--out DIR]         the same on the paper's experiment
    huhr run --scenario S --out D the bridge, the four nodes and the recorder as processes (lockstep)
    huhr replay BAG               fresh controller nodes on a bag's sensors; compare their outputs with it
    huhr golden list|check|regenerate  the golden bags of bags/golden/: list, replay or re-record them
    huhr yaw RAD                  send a desired yaw to a running robot
    huhr echo TOPIC [--count N]   print a topic's messages
    huhr topics                   list the topics with their types and rates
    huhr driver-check [--actuate] a live driver against the contract: one PASS/FAIL/SKIP row per rule
    huhr bag doctor|recover|info  check (exit 0/1/2), repair or describe a recorded bag
    huhr report RUN_DIR           paper-style figures, KPIs beside the paper's, MuJoCo snapshots
    huhr campaign SPEC --out DIR  robustness campaign on Ray (docs/campaign.md), resumable
    huhr sweep [--mu ..]          its small preset: a grid of friction, wall pitch and current
    huhr seeds [--plant ..]       each scenario over noise seeds, judged on the worst
    huhr bench [--out D] [--quick] benchmarks against the DDS and MuJoCo floors: bench.md, bench.json

A user mistake (a bad parameter, a missing file) prints one line naming the file, the key and
the rule, and exits with status 2. No traceback.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from importlib.metadata import EntryPoint, entry_points
from pathlib import Path

import numpy as np

from huhr_core.command import dispatch
from huhr_core.params import load_params, parameter_specs, write_params
from huhr_core.scenario import check_for_robot, load_scenario
from huhr_eval import kpis
from huhr_eval.report import write_report
from huhr_sim_bridge.plant import load_plant


def _cmd_params(args: argparse.Namespace) -> int:
    p = load_params(args.file, overlay=args.params_overlay)
    print(f"{p.source}: OK")
    specs = parameter_specs()
    for key, spec in specs.items():
        section, name = key.split(".")
        value = getattr(getattr(p, section), name)
        print(f"  {key:36s} {value!s:24s} {spec['unit']:10s} {spec['doc']}")
    print(f"  {'(derived) total mass':36s} {p.total_mass:<24.4g} {'kg':10s}")
    print(f"  {'(derived) G, B':36s} {f'{p.weight:.2f}, {p.buoyancy:.2f}':24s} {'N':10s}")
    print(f"  {'(derived) L = 2 d1':36s} {p.hip_span:<24.4g} {'m':10s}")
    return 0


def _cmd_scenario(args: argparse.Namespace) -> int:
    s = load_scenario(args.scenario)
    print(f"{s.source}: OK  ({s.name}, {s.duration:g} s, psi_0 = {s.start_yaw:g}, psi_d = {s.desired_yaw:g} rad)")
    check_for_robot(s, load_params())
    for k, plane in enumerate(s.planes):
        length = f"{plane.length:5.2f} m long" if math.isfinite(plane.length) else "open-ended"
        print(f"  plane {k}: pitch {math.degrees(plane.pitch):6.1f} deg from (s, z) = ({plane.start:5.2f}, {plane.height:5.2f}) m, "
              f"{length}, mu = {plane.mu:g}")
    if s.turn:
        print(f"  turned {math.degrees(s.turn):g} deg about world z")
    if s.swim is not None:
        print(f"  swims at t = {s.swim[0]:g} s to plane {s.swim[1]}")
    for f in s.faults:
        what = f"{f.target} silent for {f.duration:g} s" if f.kind == "drop" else f"SIGKILL to {f.target}"
        print(f"  fault at t = {f.at:g} s: {what}")
    return 0


def _cmd_sim(args: argparse.Namespace) -> int:
    from huhr_eval import inprocess  # MuJoCo: about 1 s to import, which `huhr --help` and `huhr params` do not need

    params = load_params(args.params, overlay=args.params_overlay)
    scenario = load_scenario(args.scenario)
    check_for_robot(scenario, params)
    plant = load_plant(args.plant)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"huhr: closed loop in one process (huhr_core + MuJoCo, no DDS), scenario {scenario.name}, plant {plant.name}")
    start = time.perf_counter()
    trace = inprocess.run(params, scenario, duration=args.duration, seed=args.seed, use_range=not args.no_range, plant=plant)
    wall = time.perf_counter() - start
    np.savez_compressed(out / "trace.npz", **{k: getattr(trace, k) for k in trace.__dataclass_fields__})
    table, paths = kpis.evaluate(trace, params, scenario, out, plant=plant.name, wall_s=wall,
                                 sim_s=trace.t[-1] + params.control.period)
    _print_table(table)
    print(f"  wrote {out / 'trace.npz'}, {out / 'kpis.json'} and {len(paths)} figures")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from huhr_bringup.run import run_stack  # rclpy and the stack's message types: not for the other commands

    params = load_params(args.params, overlay=args.params_overlay)
    scenario = load_scenario(args.scenario)
    check_for_robot(scenario, params)
    plant = load_plant(args.plant)  # checked here, so that a mistake is named before any process starts
    out = Path(args.out)
    if args.params_overlay is not None:  # the merged file is the params_file of every node, and what `huhr replay` reads
        params = write_params(params, out / "params.yaml")
    print(f"huhr run: {scenario.name} on the multi-process stack (bridge + 4 nodes over DDS, lockstep), plant {plant.name} -> {out}")
    table = run_stack(params, scenario, out, namespace=args.namespace, record=not args.no_record, plant=plant)
    _print_table(table)
    print(f"  wrote {out / 'kpis.json'}, figures and logs/ in {out}" + (f", the bag in {out / 'bag'}" if (out / "bag").is_dir() else ""))
    if not args.no_report:
        print(f"  report: {write_report(out, params, scenario)}")
    return 1 if args.strict and not table["success"] else 0


def _print_table(table: dict) -> None:
    """The KPIs, one line each; the Sec. IV rows (``sec4_*``) are in kpis.json and the report, not here."""
    for key, value in table.items():
        if key.startswith("sec4_"):
            continue
        if isinstance(value, bool):
            print(f"  {key:26s} {value!s:>9s}")
        elif isinstance(value, float):
            print(f"  {key:26s} {value:9.3f}")
    for failure in table.get("failures", []):
        print(f"  not met: {failure}")
    for failure in table.get("sec4_failures", []):
        print(f"  Sec. IV not met: {failure}")


OVERLAY_HELP = ("a params file with only some keys, put over the parameter file, or a shipped profile by name "
                "(config/profiles of huhr_bringup: paper_strict, the paper's own controller)")

PLANT_HELP = ("the simulated robot: nominal (the parameter file as it is), realistic (a robot as built: "
              "huhr_sim_bridge/plants/realistic.yaml) or a plant file; the controllers always use the parameter file")


COMMAND_HOOKS = "huhr.commands"
"""The entry-point group through which each package adds its subcommands: an entry
``NAME = module:add_parser`` whose ``add_parser(subparsers)`` registers them (as ros2cli's
``ros2cli.command`` group does). huhr_bringup itself adds ``yaw``, ``echo``, ``topics``,
``golden`` and ``driver-check`` so; huhr_bag ``bag``; huhr_eval ``replay``, ``report``, ``sweep``, ``seeds``; huhr_bench
``bench``."""


def command_hooks() -> list[EntryPoint]:
    """The installed ``huhr.commands`` entry points, by name (a package found twice on the path counts once)."""
    found = {(ep.name, ep.value): ep for ep in entry_points(group=COMMAND_HOOKS)}
    return sorted(found.values(), key=lambda ep: ep.name)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="huhr", description="HUHR: hybrid underwater hexapod robot tools.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("params", help="check the parameter file and print it")
    p.add_argument("file", nargs="?", default=None, help="parameter file (default: the installed one)")
    p.add_argument("--params-overlay", default=None, metavar="FILE", help=OVERLAY_HELP)
    p.set_defaults(func=_cmd_params)
    s = sub.add_parser("scenario", help="check a scenario and print its planes")
    s.add_argument("scenario", help="scenario name (paper, slope45, ramp_then_wall, ...) or file")
    s.set_defaults(func=_cmd_scenario)
    for name, helptext in (("sim", "closed loop in one process on a scenario"), ("demo", "the paper's experiment (sim on 'paper')")):
        d = sub.add_parser(name, help=helptext)
        d.add_argument("--scenario", default="paper", help="scenario name or file")
        d.add_argument("--params", default=None, help="parameter file (default: the installed one)")
        d.add_argument("--params-overlay", default=None, metavar="FILE", help=OVERLAY_HELP)
        d.add_argument("--out", default=f"bags/runs/{name}", help="output directory")
        d.add_argument("--duration", type=float, default=None, help="sim seconds (default: the scenario's)")
        d.add_argument("--seed", type=int, default=None, help="sensor-noise seed (default: the scenario's)")
        d.add_argument("--no-range", action="store_true", help="no range sensor: detect the wall by pitch change")
        d.add_argument("--plant", default="nominal", help=PLANT_HELP)
        d.set_defaults(func=_cmd_sim)
    r = sub.add_parser("run", help="the bridge, the four nodes and the recorder as processes, in lockstep")
    r.add_argument("--scenario", default="paper", help="scenario name or file")
    r.add_argument("--params", default=None, help="parameter file (default: the installed one)")
    r.add_argument("--params-overlay", default=None, metavar="FILE", help=OVERLAY_HELP + "; written merged to OUT/params.yaml")
    r.add_argument("--out", default="bags/runs/run", help="output directory")
    r.add_argument("--namespace", default="/huhr")
    r.add_argument("--plant", default="nominal", help=PLANT_HELP)
    r.add_argument("--no-record", action="store_true", help="do not start the recorder")
    r.add_argument("--no-report", action="store_true", help="do not write the report (figures, report.md, snapshots)")
    r.add_argument("--strict", action="store_true", help="exit 1 when a KPI bound of the scenario is not met")
    r.set_defaults(func=_cmd_run)
    for hook in command_hooks():
        hook.load()(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """``huhr ARGV``: one line and exit 2 on a user mistake (huhr_core.command.dispatch)."""
    return dispatch(build_parser().parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
