"""``huhr replay BAG``: the controller nodes, fresh, on the sensor stream of a recorded run.

    huhr replay bags/golden/climb                       # portable: machine noise passes, a change does not
    huhr replay bags/runs/paper --exact --out /tmp/replay   # bit for bit: on the machine that recorded it
    huhr replay bags/golden/floor --set hip_motor.kp=11.0   # what a gain change does
    huhr replay bags/golden/climb --in-process           # the same nodes in one process, no DDS (fast CI)

1. Reads the bag (huhr_bag.reader): the sensor topics ``imu``, ``joint_states``,
   ``wall_distance`` and ``/clock`` by stamp, the operator's ``desired_yaw`` by log time, and the
   nodes' outputs ``gait_mode``, ``cpg_state``, ``hip_targets``, ``hip_efforts``, ``thrust``.
2. Starts the four controller nodes as processes (huhr_ros.processes.start_controllers), in a
   namespace of their own, and waits until every connection is up.
3. For each control step t_k in stamp order: publishes ``/clock`` = t_k and the recorded sensor
   messages stamped t_k (the CDR bytes as recorded), then waits until every output stamped t_k is
   in, so nothing is lost and the run goes as fast as the nodes compute. A ``desired_yaw`` the
   recorder logged at sim time t_k is sent after step k's outputs and before step k+1's inputs,
   where the run's supervisor (``huhr run``, with the bridge paused) sent it.
4. Compares what the nodes published with the bag, topic by topic and field by field
   (huhr_eval.compare), prints the table of max |difference| and max ULP distance per field,
   and exits 1 when a difference passes its bound or a message is missing or extra. The default
   comparison is *portable*: continuous fields within ``--atol`` + ``--rtol`` x the field's scale
   (1e-9 + 1e-9 x scale, sized from the drift between CPUs), discrete fields (flags, modes,
   indices, counts, stamps) exactly. ``--exact`` compares every field bit for bit, which holds
   only on the machine (and CPU features) that recorded the bag. The output says which it used.
   When the first difference is a discrete decision, its first line names the decision and how
   far its input was from the threshold (huhr_eval.edges): a flip within rounding noise is
   this CPU's last bits, not a change of behaviour.

A sensor that comes back after a dropout: before the next step's ``/clock`` tick the replay
waits until every node has acknowledged the returning sample (reliable QoS), so that each node
judges the input back at the next step whatever the order in which DDS delivers two topics.
The sim bridge does the same in lockstep, so a run and its replay agree by construction.

What the replay needs besides the bag:

- the **scenario** (plane pitches, default desired yaw): ``--scenario``, else ``scenario.yaml`` in
  the bag directory or in the run directory above it (``huhr run`` writes it there);
- the **parameters**: ``--params FILE`` (default: the installed parameter file, or
  ``$HUHR_PARAMS``) and ``--set KEY=VALUE`` overrides. The replay deliberately uses the current
  parameters, not those of the recording: a golden bag pins the behaviour of the code *and* the
  parameter file. When the run left a ``params.yaml`` copy that differs, the keys are listed.

The nodes run in the current ROS domain under a fresh namespace; ``/clock`` is global, so replay
in a domain of its own (``ROS_DOMAIN_ID=...``) while another sim-time stack runs.
Exit status: 0 equal within the tolerance, 1 beyond it (or a node died), 2 a user mistake (a
missing or damaged bag, a bad option), with one line naming the file.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import sys
import tempfile
import uuid
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import yaml
from rclpy.duration import Duration
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from huhr_bag.msgtools import message_class
from huhr_bag.reader import RunBag, decode, read_run
from huhr_core.angles import wrap_heading
from huhr_core.errors import HuhrError, ParameterError
from huhr_core.graph import CONTROLLER_OUTPUTS, CONTROLLERS, OPERATOR, controller_inputs, controller_outputs, topic_type
from huhr_core.params import flatten_ros_params, load_params, parameter_specs
from huhr_core.scenario import load_scenario
from huhr_core.silence import ends_silence
from huhr_eval.compare import EXACT, PORTABLE, Tolerance, TopicDiff, failures, first_difference, table
from huhr_eval.edges import Edges, explain
from huhr_eval.replay_inprocess import InProcessReplay
from huhr_eval.stepping import (
    ReplayError,
    ReplayResult,
    compare_outputs,
    compared_outputs,
    decode_outputs,
    due_outputs,
    fed_inputs,
    join_local_domain,
    node_parameters,
    operator_schedule,
    step_through,
)
from huhr_ros.msgs import cdr_stamp_ns, time_from_ns
from huhr_ros.processes import START_TIMEOUT, DiagnosticsWatch, Graph, connected, start_controllers

STEP_TIMEOUT_S = 10.0
"""Wall seconds to wait for the outputs of one step."""
DROPOUT_WAIT_S = 0.5
"""Wall seconds a tick of a sensor dropout waits for the outputs the bag has at its stamp."""
CONFIRM_TIMEOUT_S = 5.0
"""Wall seconds to wait for the cpg node to report an operator yaw on /diagnostics."""


# --- configuration -----------------------------------------------------------------------------

def scenario_file(run: RunBag, given: str | None) -> str:
    """``--scenario``, else scenario.yaml beside the bag; checked (ScenarioError names the file)."""
    if given is None:
        found = run.file_near("scenario.yaml")
        if found is None:
            raise ReplayError(f"{run.path}: no scenario.yaml beside the bag or in its run directory; "
                              "pass --scenario NAME|FILE (the scenario the run used)")
        given = str(found)
    return load_scenario(given).source


def parse_overrides(items: list[str], params_file: str | None) -> tuple[dict[str, Any], Any]:
    """``KEY=VALUE`` strings -> {key: value}, checked with the parameter file's rules; returns the
    overrides and the resulting Params."""
    specs = parameter_specs()
    overrides: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ReplayError(f"--set {item!r}: expected KEY=VALUE, e.g. hip_motor.kp=11.0")
        if key not in specs:
            raise ReplayError(f"--set {key}: not a parameter of the parameter file (see `huhr params`)")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError:
            raise ReplayError(f"--set {item!r}: the value is not a number or a list") from None
        if specs[key]["type"] == "float" and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if specs[key]["type"] == "float_array" and isinstance(value, list):
            value = [float(v) if isinstance(v, int) and not isinstance(v, bool) else v for v in value]
        overrides[key] = value
    try:
        params = load_params(params_file, overrides=overrides)
    except ParameterError as exc:
        if exc.key in overrides:
            raise ReplayError(f"--set {exc.key}={overrides[exc.key]!r}: {exc.rule}") from None
        raise
    return overrides, params


def parameter_notes(run: RunBag, params: Any) -> list[str]:
    """The keys where the parameters used differ from the run's params.yaml copy (if it left one)."""
    recorded = run.file_near("params.yaml")
    if recorded is None:
        return []
    try:
        old = flatten_ros_params(yaml.safe_load(recorded.read_text()), str(recorded))
    except (HuhrError, yaml.YAMLError, OSError):
        return [f"{recorded} does not parse as a parameter file; not compared"]
    changed = []
    for key in parameter_specs():
        section, name = key.split(".")
        now = getattr(getattr(params, section), name)
        before = old.get(key)
        if before is None or not _same(before, now):
            changed.append(f"{key} {before!r} -> {now!r}")
    return [f"the parameters differ from those of the recording ({recorded}): " + "; ".join(changed)] if changed else []


def _same(a: Any, b: Any) -> bool:
    try:
        return bool((a == b) if not isinstance(a, (list, tuple)) else list(a) == list(b))
    except (TypeError, ValueError):
        return False


# --- the replay ----------------------------------------------------------------------------------

def returning(run: RunBag, topic: str, period_ns: int, timeout_ns: int) -> set[int]:
    """The stamps of ``topic``'s samples that end a silence the nodes' watchdogs see
    (huhr_core.silence.ends_silence): the replay waits for their acknowledgement."""
    stamps = sorted(run.stepped.get(topic, {}))
    return {s for prev, s in zip([None, *stamps[:-1]], stamps) if ends_silence(prev, s, period_ns, timeout_ns)}


class ProcessReplay:
    """The four controller nodes as processes over DDS, fed the bag's inputs step by step by a
    graph node of this process that collects their outputs: ``setup`` starts and connects them,
    ``step`` runs one control step, ``collect`` compares their outputs with the bag."""

    def __init__(self, run: RunBag, params_file: str, scenario: str, overrides: dict[str, Any], logs: Path,
                 step_timeout: float = STEP_TIMEOUT_S, tolerance: Tolerance = PORTABLE) -> None:
        self.bag, self.logs, self.step_timeout, self.tolerance = run, logs, step_timeout, tolerance
        self.params_file, self.scenario, self.overrides = params_file, scenario, overrides
        self.ns = f"/huhr_replay_{uuid.uuid4().hex[:8]}"
        self.steps = run.steps
        self.inputs = fed_inputs(run)
        self.outputs = compared_outputs(run)
        self.operator = [t for t in OPERATOR if any(topic == t for _, topic, _ in run.operator)]
        self.node_inputs = {n: tuple(t for t in topics if t in self.inputs or t in CONTROLLER_OUTPUTS)
                            for n, topics in controller_inputs().items()}
        # topic -> the subscriptions it needs before the first step (the collector's included)
        consumers = {t: sum(t in topics for topics in self.node_inputs.values()) for t in (*self.inputs, *CONTROLLER_OUTPUTS)}
        self.expected = {**{t: consumers[t] for t in self.inputs},
                         **{t: consumers[t] + (t in self.outputs) for t in CONTROLLER_OUTPUTS}, **{t: 1 for t in self.operator}}
        self.result = ReplayResult(diffs=[], steps=len(self.steps), sim_s=0.0, wall_s=0.0)
        self.raw: dict[str, dict[int, bytes]] = {t: {} for t in CONTROLLER_OUTPUTS}
        self.extra_copies: dict[str, int] = {}
        self.schedule = operator_schedule(run, self.steps)
        self.back: dict[str, set[int]] = {}
        self.procs: dict[str, Any] = {}
        self.cleanup = ExitStack()

    def run(self, progress: bool = True) -> ReplayResult:
        """Set up, step through the bag, stop the nodes, and compare."""
        with self.cleanup:
            self.setup()
            step_through(self.steps, self.step, self.result, progress)
            self.graph.spin_for(0.3)  # late or extra messages
            for n in self.dead():
                self.result.problems.append(f"{n}: died with status {self.procs[n].proc.returncode} during the replay "
                                            f"(see {self.procs[n].log})")
        return self.collect()

    def setup(self) -> None:
        """The graph node with the bag's publishers, ``/clock`` and the output collectors; the four
        nodes started in the namespace and waited for until every connection is up."""
        self.logs.mkdir(parents=True, exist_ok=True)
        join_local_domain()
        self.graph = Graph("huhr_replay", executor="events")  # it only feeds and collects (huhr_ros.processes)
        self.cleanup.callback(self.graph.close)
        self.pubs = {t: self.graph.publisher(message_class(self.bag.types[t]), f"{self.ns}/{t}") for t in (*self.inputs, *self.operator)}
        self.clock_pub = self.graph.publisher(Clock, "/clock")
        for t in CONTROLLER_OUTPUTS:
            self.graph.collect(message_class(topic_type(t)), f"{self.ns}/{t}", fn=self._keeper(t), raw=True)
        self.diags = {n: DiagnosticsWatch(self.graph, f"{self.ns}/{n}") for n in controller_inputs()}
        self.cleanup.callback(self._stop_nodes)
        params = node_parameters(self.params_file, self.scenario, self.overrides, self.inputs)
        self.procs = start_controllers(self.logs, self.ns, params, dict(os.environ))
        if not self.graph.spin_until(lambda: self.ready() or bool(self.dead()), START_TIMEOUT):
            raise ReplayError(f"the controller nodes did not connect within {START_TIMEOUT:.0f} s (see {self.logs})")
        if self.dead():
            raise ReplayError("; ".join(f"{n}: exited with status {self.procs[n].proc.returncode} at start-up (see {self.procs[n].log})"
                                        for n in self.dead()))
        self.graph.spin_for(1.0)  # the nodes' side of the discovery
        timeout_ns = round(load_params(self.params_file, overrides=self.overrides).safety.watchdog_timeout * 1e9)
        period_ns = self.steps[1] - self.steps[0] if len(self.steps) > 1 else 0
        self.back = {t: returning(self.bag, t, period_ns, timeout_ns) for t in self.inputs}

    def step(self, i: int, stamp: int) -> bool:
        """Control step ``i``: ``/clock`` = its stamp, the recorded sensors stamped so, the wait for
        its outputs, then the operator's commands; False when the replay stops (a node died, too
        many timeouts)."""
        self.clock_pub.publish(self.bag.clock.get(stamp) or serialize_message(Clock(clock=time_from_ns(stamp))))
        for t in self.inputs:
            if stamp in self.bag.stepped[t]:
                self.pubs[t].publish(self.bag.stepped[t][stamp])
        for t in self.inputs:  # a sensor back from a dropout: in every node before the next tick
            if stamp in self.back[t] and not self.pubs[t].wait_for_all_acked(Duration(seconds=CONFIRM_TIMEOUT_S)):
                self.result.problems.append(f"{t} at t = {stamp / 1e9:.2f} s: not acknowledged by every node within "
                                            f"{CONFIRM_TIMEOUT_S:g} s")
        sensed, want = self.bag.sensed(stamp), due_outputs(self.bag, stamp, self.outputs)
        # A dropout tick waits at most DROPOUT_WAIT_S, so that the ticks go out no faster than the nodes act.
        done = self.graph.spin_until(lambda: all(stamp in self.raw[t] for t in want) or bool(self.dead()),
                                     self.step_timeout if sensed else min(self.step_timeout, DROPOUT_WAIT_S))
        if self.dead():
            return False
        if not done and sensed and self.result.timed_out(stamp, f" (see {self.logs})"):
            return False
        for topic, data in self.schedule.get(i, []):
            self.send_operator(stamp, topic, data)
        return True

    def send_operator(self, stamp: int, topic: str, data: bytes) -> None:
        """An operator command after step ``stamp``'s outputs, and the wait until the nodes have it."""
        self.pubs[topic].publish(data)
        if topic != "desired_yaw":  # no report to wait for: until every reader has it
            self.pubs[topic].wait_for_all_acked(Duration(seconds=CONFIRM_TIMEOUT_S))
            return
        # desired_yaw: the cpg's report proves it took it; no wait for the DDS acknowledgement as well
        # (Fast DDS acknowledges only on its next heartbeat, seconds later)
        value = wrap_heading(float(decode(self.bag, topic, data).data))
        if not self.graph.spin_until(lambda: _reported_yaw(self.diags["cpg"]) == value or bool(self.dead()), CONFIRM_TIMEOUT_S):
            self.result.problems.append(f"the cpg node did not report desired_yaw {value!r} after t = {stamp / 1e9:.2f} s")

    def collect(self) -> ReplayResult:
        """The outputs received, decoded and compared with the bag's, field by field; a stamp
        published twice is a problem."""
        self.result.diffs = compare_outputs(self.bag, decode_outputs(self.raw), self.tolerance)
        for t, n in self.extra_copies.items():
            self.result.problems.append(f"{t}: {n} messages published twice for the same stamp")
        return self.result

    def dead(self) -> list[str]:
        """The nodes whose process has exited."""
        return [n for n, p in self.procs.items() if not p.running()]

    def ready(self) -> bool:
        """Every connection up: the replay's publishers and collectors matched (``/clock`` in every
        node), each node's publishers with their subscribers, and each node's inputs with theirs."""
        mine = all(self.pubs[t].get_subscription_count() >= self.expected[t] for t in self.pubs) and self.graph.matched()
        mine = mine and self.clock_pub.get_subscription_count() >= len(CONTROLLERS)  # every node's clock, not only one
        outs = all(self.diags[n].count(f"subscribers_{t}") >= self.expected[t]
                   for n, topics in controller_outputs().items() for t in topics)
        return mine and outs and connected(self.graph, self.diags, self.ns, self.expected, self.node_inputs)

    def _keeper(self, topic: str) -> Any:
        def keep(data: bytes) -> None:  # decoded after the run: in the loop only the stamp is needed
            stamp = cdr_stamp_ns(data)
            if stamp in self.raw[topic]:
                self.extra_copies[topic] = self.extra_copies.get(topic, 0) + 1
            self.raw[topic][stamp] = data
        return keep

    def _stop_nodes(self) -> None:
        for p in self.procs.values():
            p.stop()


def replay(run: RunBag, params_file: str, scenario: str, overrides: dict[str, Any], logs: Path,
           step_timeout: float = STEP_TIMEOUT_S, progress: bool = True, in_process: bool = False,
           tolerance: Tolerance = PORTABLE) -> ReplayResult:
    """Run the four nodes on the bag's inputs and compare their outputs with the bag's: as
    processes over DDS, or (``in_process``) in this process without DDS (huhr_eval.replay_inprocess)."""
    if in_process:
        return InProcessReplay(run, params_file, scenario, overrides, tolerance).run(progress)
    return ProcessReplay(run, params_file, scenario, overrides, logs, step_timeout, tolerance).run(progress)


def first_line(run: RunBag, diffs: list[TopicDiff], params: Any, scenario: str, use_range: bool) -> str | None:
    """What to say first about a replay that differs: the earliest difference, and when it is a
    discrete field, the decision behind it with its margin (huhr_eval.edges)."""
    first = first_difference(diffs)
    if first is None:
        return None
    stamp, d, f = first
    topic, t = d.topic, f"t = {stamp / 1e9:.2f} s"
    if f is None:
        return f"first difference: {topic} has a message missing or extra at {t}"
    name = f"{topic}.{f.name}" + (f"[{f.first_index}]" if f.first_index is not None else "")
    if f.kind != "discrete":
        return f"first difference: {name} at {t}, beyond its bound {f.bound:.3g} (max |diff| {f.max_abs:.3g})"
    edges = Edges(run, params, load_scenario(scenario).pitches, use_range)
    return explain(edges.for_field(topic, f.name, f.first_index, stamp), name, stamp)


def _reported_yaw(watch: Any) -> float | None:
    try:
        return float(watch.latest["desired_yaw"])
    except (KeyError, ValueError):
        return None


# --- the command ---------------------------------------------------------------------------------

def _check_nonnegative(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value >= 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number >= 0")
    return value


def run_replay(bag: str, tolerance: Tolerance = PORTABLE, out: str | None = None, scenario: str | None = None,
               params: str | None = None, overrides: list[str] | None = None, namespace: str | None = None,
               step_timeout: float = STEP_TIMEOUT_S, in_process: bool = False) -> int:
    """``huhr replay``: prints the table and returns the exit code (0 or 1); raises HuhrError (exit 2)."""
    run = read_run(bag, namespace)
    scen = scenario_file(run, scenario)
    values, used = parse_overrides(overrides or [], params)
    params_file = used.source
    notes = parameter_notes(run, used)
    if not run.steps:
        raise ReplayError(f"{run.path}: no steps to replay")
    missing = [t for t in CONTROLLER_OUTPUTS if t not in run.stepped]
    out_dir = Path(out) if out else Path(tempfile.mkdtemp(prefix="huhr_replay_"))
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReplayError(f"--out {out_dir}: cannot create it ({exc.strerror})") from None
    print(f"huhr replay: {run.path} ({len(run.steps)} steps to t = {run.steps[-1] / 1e9:g} s, "
          f"{len(run.operator)} operator commands), scenario {scen}, params {params_file}"
          + (f", set {', '.join(f'{k}={v!r}' for k, v in values.items())}" if values else "")
          + (", nodes in this process (no DDS)" if in_process else ""), flush=True)
    print(f"  comparison: {tolerance.describe()}")
    for note in notes:
        print(f"  note: {note}")
    if missing:
        print(f"  note: the bag has no {', '.join(missing)}: not compared")
    result = replay(run, params_file, scen, values, out_dir / "logs", step_timeout, in_process=in_process, tolerance=tolerance)
    text = table(result.diffs)
    lead = first_line(run, result.diffs, used, scen, "wall_distance" in run.stepped and bool(run.stepped["wall_distance"]))
    if lead is not None:
        print(f"replay: {lead}", flush=True)
    print(text if lead is None else table(result.diffs, only_changed=True))
    print(f"  {result.steps} steps, {result.sim_s:.2f} s of sim in {result.wall_s:.1f} s wall ({result.speed:.2f}x real time)")
    (out_dir / "replay.txt").write_text(text + "\n")
    summary = {
        "bag": str(run.path), "scenario": scen, "params_file": params_file, "overrides": values,
        "comparison": "exact" if tolerance.exact else "portable", "tolerance": tolerance.as_dict(), "first_difference": lead,
        "in_process": in_process, "steps": result.steps, "sim_s": result.sim_s, "wall_s": result.wall_s, "speed": result.speed,
        "ok": result.ok(), "problems": result.problems, "timeouts_s": [s / 1e9 for s in result.timeouts],
        "topics": {d.topic: {"expected": d.expected, "actual": d.actual, "missing": len(d.missing), "extra": len(d.extra),
                             "max_abs": {f.name: f.max_abs for f in d.fields}, "max_ulp": {f.name: f.max_ulp for f in d.fields},
                             "bound": {f.name: f.bound for f in d.fields}, "kind": {f.name: f.kind for f in d.fields},
                             "beyond": [f.name for f in d.beyond()]}
                   for d in result.diffs},
    }
    (out_dir / "replay.json").write_text(json.dumps(summary, indent=2, default=str) + "\n")
    bad = failures(result.diffs) + result.problems
    if bad:
        print(f"replay: FAIL ({'exact' if tolerance.exact else 'portable'} comparison): "
              + "; ".join(([lead] if lead else []) + bad), file=sys.stderr)
        print(f"  logs and replay.json in {out_dir}", file=sys.stderr)
        return 1
    worst = max((f.max_abs / f.bound for d in result.diffs for f in d.fields if f.bound > 0), default=0.0)
    print(f"replay: OK: every output of {len(result.diffs)} topics "
          + ("bit for bit (on this machine)" if tolerance.exact else
             f"within the portable bounds (the largest difference is {worst:.2g} of its bound"
             + ("; bit for bit here" if all(f.max_abs == 0 for d in result.diffs for f in d.fields) else "") + ")"))
    if not out:
        shutil.rmtree(out_dir, ignore_errors=True)
    return 0


def tolerance_of(args: argparse.Namespace) -> Tolerance:
    """``--exact``, or the portable tolerance with ``--atol`` / ``--rtol``."""
    return EXACT if args.exact else Tolerance(args.atol, args.rtol)


def add_comparison_options(p: argparse.ArgumentParser) -> None:
    """``--exact``, ``--atol`` and ``--rtol``: shared by ``huhr replay`` and ``huhr golden check``."""
    p.add_argument("--exact", action="store_true",
                   help="compare every field bit for bit (holds only on the machine and CPU features that recorded the bag)")
    p.add_argument("--atol", type=_check_nonnegative, default=PORTABLE.atol,
                   help=f"portable comparison: absolute part of a continuous field's bound (default {PORTABLE.atol:g})")
    p.add_argument("--rtol", type=_check_nonnegative, default=PORTABLE.rtol,
                   help=f"portable comparison: part relative to the field's largest |value| (default {PORTABLE.rtol:g})")


def _cmd(args: argparse.Namespace) -> int:
    return run_replay(args.bag, tolerance_of(args), args.out, args.scenario, args.params, args.set, args.namespace,
                      args.step_timeout, args.in_process)


def add_parser(sub: Any) -> None:
    """Register ``huhr replay``."""
    r = sub.add_parser("replay", help="replay a bag's sensors to fresh controller nodes and compare their outputs with it",
                       description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    r.add_argument("bag", help="bag directory (metadata.yaml + .mcap), or a run directory with bag/")
    add_comparison_options(r)
    r.add_argument("--out", default=None, help="keep logs/, replay.txt and replay.json here (default: a temporary directory, "
                                               "kept only on failure)")
    r.add_argument("--scenario", default=None, help="scenario name or file (default: scenario.yaml beside the bag)")
    r.add_argument("--params", default=None, help="parameter file (default: the installed one, or $HUHR_PARAMS)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override one parameter, e.g. hip_motor.kp=11.0")
    r.add_argument("--namespace", default=None, help="the robot's namespace in the bag (default: found from the bag)")
    r.add_argument("--step-timeout", type=float, default=STEP_TIMEOUT_S, help="wall seconds to wait for one step's outputs")
    r.add_argument("--in-process", action="store_true",
                   help="run the four nodes in this process and hand their messages over without DDS (the node code "
                        "and huhr_core at computation speed; the default runs them as processes over DDS)")
    r.set_defaults(func=_cmd)
