"""The ``huhr`` command.

    huhr params [FILE]            check the parameter file and print every value with its unit
    huhr scenario NAME|FILE       check a scenario and print its planes
    huhr demo [--out DIR]         the controller core, open loop, on the paper scenario

A user mistake (a bad parameter, a missing file) prints one line naming the file, the key and
the rule, and exits with status 2. No traceback.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from huhr_core.errors import HuhrError
from huhr_core.params import load_params, parameter_specs


def _cmd_params(args: argparse.Namespace) -> int:
    p = load_params(args.file)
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
    from huhr_core.scenario import load_scenario

    s = load_scenario(args.scenario)
    print(f"{s.source}: OK  ({s.name}, {s.duration:g} s, psi_0 = {s.start_yaw:g}, psi_d = {s.desired_yaw:g} rad)")
    for k, plane in enumerate(s.planes):
        print(f"  plane {k}: pitch {math.degrees(plane.pitch):5.1f} deg from x = {plane.start:5.2f} m, mu = {plane.mu:g}")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from huhr_bringup import dryrun
    from huhr_core.scenario import load_scenario

    params = load_params(args.params)
    scenario = load_scenario(args.scenario)
    out = Path(args.out)
    print("huhr demo: controller core, open loop, prescribed attitude (NOT a simulation).")
    start = time.perf_counter()
    s = dryrun.run(params, scenario, out, duration=args.duration)
    wall = time.perf_counter() - start
    print(f"  {s.steps} control steps of {params.control.period * 1000:g} ms in {wall:.2f} s")
    print(f"  largest support angle (incl. (11) on the wall): {s.theta_s2:.3f} rad")
    print(f"  hip turns per leg: {s.hip_turns:.2f}  (expected ~ omega * T = {params.cpg.omega * s.steps * params.control.period:.2f})")
    print(f"  max |tau| = {s.max_effort:.2f} N m (limit {params.hip_motor.effort_limit:g}),"
          f" max |T| = {s.max_thrust:.2f} N (limit {params.thrusters.limit:g})")
    print(f"  wrote {s.csv_path}" + (f" and {s.figure_path}" if s.figure_path else ""))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="huhr", description="HUHR: hybrid underwater hexapod robot tools.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("params", help="check the parameter file and print it")
    p.add_argument("file", nargs="?", default=None, help="parameter file (default: the installed one)")
    p.set_defaults(func=_cmd_params)
    s = sub.add_parser("scenario", help="check a scenario and print its planes")
    s.add_argument("scenario", help="scenario name (paper, ramp_wall) or file")
    s.set_defaults(func=_cmd_scenario)
    d = sub.add_parser("demo", help="open-loop controller core on a scenario")
    d.add_argument("--scenario", default="paper")
    d.add_argument("--params", default=None, help="parameter file (default: the installed one)")
    d.add_argument("--out", default="bags/runs/demo", help="output directory")
    d.add_argument("--duration", type=float, default=None, help="seconds (default: the scenario's)")
    d.set_defaults(func=_cmd_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except HuhrError as exc:
        print(f"huhr: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
