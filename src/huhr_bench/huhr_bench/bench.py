"""``huhr bench``: how close the node set gets to the floors that DDS and MuJoCo set, in one run.

    huhr bench                      # the full bench: bags/runs/bench/bench.md and bench.json (a few minutes)
    huhr bench --quick --out /tmp/b # tiny sizes: every figure once, for the smoke test

Measured on this machine, one after the other (never two at once), each by a function of
MEASUREMENTS:

1. **raw rclpy** (floor): ping-pong between two bare rclpy processes (huhr_bench.peer):
   one-way latency p50/p99, an Imu on the HUHR QoS, spun by the executor the nodes use; and
   **the stack's graph** with nothing computed (bench_peer ``null`` and ``drive``): the same
   processes, subscriptions, QoS and message sizes as ``huhr run`` without the recorder (read
   off the nodes), no physics: its lockstep real-time factor and, one step per control period,
   its sensor-to-command latency p50/p99. That is what rclpy and DDS alone cost the stack here
   (the driver is the bridge and the supervisor in one process, one fewer than ``huhr run``
   has, so this floor errs high);
2. **physics** (floor): HuhrSim stepping with fixed commands, no ROS: real-time factor;
3. **in-process reference**: huhr_eval.inprocess (huhr_core and the same model in one
   process, no DDS) on ``paper``: real-time factor, the best the architecture could do;
4. **full stack, lockstep**: huhr_bringup.run.run_stack on ``paper``, without and with the
   recorder: real-time factor. The CPU of every process is sampled from /proc meanwhile;
5. **full stack, realtime**: the bridge in realtime mode (1x) with the four nodes: from the
   bridge's publish of imu/joint_states for step k to its receipt of hip_efforts (4 hops:
   bridge, mode_switcher, cpg, hip_pd) and thrust (5 hops: ... allocator) stamped t_k, p50/p99
   (the bridge's ``latency_log``; the first WARMUP_STEPS steps are left out);
6. **per-node compute**: from that run, each node's step callback less its publish calls
   (``compute_only_*`` on /diagnostics), p50/p99 in µs, the p99 of its thread CPU time
   (``cpu_p99_us``: without the time the other processes had the core), and that thread CPU
   time less publish (``cpu_only_*``: the node's own compute, without the middleware and the
   waits for a core);
7. **recorder**: the highest aggregate rate of the stack's message mix (bench_peer blast) the
   recorder took with zero loss, msg/s and MB/s, and its CPU share (of one core) in item 4's
   recorded run;
8. **replay**: huhr_eval.replay on the golden bags (``bags/golden/``, or $HUHR_GOLDEN_DIR):
   sim seconds per wall second, with the nodes as processes over DDS and ``--in-process``
   (``--quick``: the first 50 steps of one bag).

Ratios to the floors: full-stack latency per hop against the raw ping-pong and against the null
graph's, and the full-stack real-time factor against the in-process one and the null graph's;
these are the stable figures on a noisy machine.
The bench runs in a ROS domain of its own (``--domain``, default a random one in 101..230).
Nothing here asserts a target: the table shows each beside its target.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import random
import shutil
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from std_srvs.srv import Trigger

from huhr_bag.reader import read_run
from huhr_core.errors import HuhrError
from huhr_core.graph import BRIDGE, CONTROLLERS, RECORDER_MODULE, controller_inputs
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_eval.compare import EXACT
from huhr_eval.golden import golden_names
from huhr_ros.executors import events_available, executor_kind


def _hops(topic: str) -> int:
    """DDS hops from the bridge's sensors to ``topic`` back at the bridge: one into each controller
    up to the one that publishes it (CONTROLLERS is in the order a step flows through them), one back."""
    return 1 + next(i for i, node in enumerate(CONTROLLERS, start=1) if topic in node.outputs)


HOPS = {**{t: _hops(t) for t in BRIDGE.inputs}, "command": max(_hops(t) for t in BRIDGE.inputs)}
"""DDS hops from the bridge's sensors to each command: bridge -> mode_switcher -> cpg -> hip_pd
(-> allocator) -> bridge. ``command``: both commands in, i.e. the thrust's chain."""
WARMUP_STEPS = 25
"""Realtime steps after the reset that the latency figures leave out (first compute, caches)."""
PEER_TIMEOUT_S = 120.0
BENCH_NAMESPACE = "/huhr"


class BenchError(HuhrError):
    """A measurement of the bench could not be taken (its process failed, an output is missing)."""


@dataclass(frozen=True)
class Sizes:
    """How much of each measurement: the full bench, or tiny ones (``--quick``)."""

    pings: int
    physics_steps: int
    sim_s: float | None
    """Sim seconds of the in-process and lockstep runs (None: the scenario's 70 s)."""
    realtime_s: float
    recorder_rates: tuple[float, ...]
    recorder_seconds: float
    replay_steps: int | None
    """Steps of each golden bag replayed (None: all); ``replay_bags`` bags."""
    replay_bags: int | None
    floor_paced: int
    """Steps of the null graph one control period apart (latency), then ``floor_steps`` back to back."""
    floor_steps: int


FULL = Sizes(pings=5000, physics_steps=3500, sim_s=None, realtime_s=30.0, recorder_rates=(2000, 5000, 10000, 12500, 15000, 20000, 40000),
             recorder_seconds=3.0, replay_steps=None, replay_bags=None, floor_paced=1000, floor_steps=3500)
QUICK = Sizes(pings=300, physics_steps=100, sim_s=2.0, realtime_s=2.0, recorder_rates=(1000, 3000), recorder_seconds=0.5,
              replay_steps=50, replay_bags=1, floor_paced=60, floor_steps=100)


@dataclass(frozen=True)
class Figure:
    """One measured figure of the table."""

    value: float
    unit: str
    label: str
    item: int
    target: str = ""


@dataclass(frozen=True)
class Ratio:
    """``value = figures[of] / (per * figures[to])``."""

    value: float
    of: str
    to: str
    per: int
    label: str


@dataclass
class Bench:
    """What the measurements share and fill in."""

    out: Path
    sizes: Sizes
    quick: bool
    params: Any
    scenario: Any
    env: dict[str, str]
    figures: dict[str, Figure] = field(default_factory=dict)
    details: dict[str, Any] = field(default_factory=dict)

    def add(self, key: str, value: float, unit: str, label: str, item: int, target: str = "") -> None:
        self.figures[key] = Figure(float(value), unit, label, item, target)

    def fresh(self, name: str) -> Path:
        """``out/name``, emptied (a measurement's own output directory)."""
        path = self.out / name
        if path.exists():
            shutil.rmtree(path)
        path.mkdir(parents=True)
        return path


def _percentiles(samples: Any) -> tuple[float, float]:
    a = np.asarray(samples, dtype=float)
    if a.size == 0:
        raise BenchError("no samples")
    return float(np.percentile(a, 50)), float(np.percentile(a, 99))


def _peer(*args: str) -> list[str]:
    return [sys.executable, "-m", "huhr_bench.peer", *args]


def _stop(proc: subprocess.Popen, timeout: float = 10.0) -> int:
    if proc.poll() is None:
        proc.send_signal(2)  # SIGINT
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


# --- per-process CPU ---------------------------------------------------------------------------

class ChildCpu:
    """Samples, every ``period`` s, the CPU time (user + system) of this process's children from
    /proc, named by the module they run (``python -m MODULE``)."""

    def __init__(self, period: float = 0.1) -> None:
        self.period = period
        self.series: dict[tuple[int, str], list[tuple[float, float]]] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._tick = os.sysconf("SC_CLK_TCK")

    def __enter__(self) -> ChildCpu:
        self._thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._stop.set()
        self._thread.join()

    def _run(self) -> None:
        me = str(os.getpid())
        while not self._stop.is_set():
            now = time.monotonic()
            for pid in os.listdir("/proc"):
                if not pid.isdigit():
                    continue
                try:
                    with open(f"/proc/{pid}/stat") as f:
                        stat = f.read()
                    fields = stat[stat.rindex(")") + 2:].split()
                    if fields[1] != me:
                        continue
                    with open(f"/proc/{pid}/cmdline") as f:
                        cmd = f.read().split("\0")
                except (OSError, ValueError):
                    continue
                name = cmd[cmd.index("-m") + 1] if "-m" in cmd[:-1] else Path(cmd[0]).name
                self.series.setdefault((int(pid), name), []).append((now, (int(fields[11]) + int(fields[12])) / self._tick))
            self._stop.wait(self.period)

    def last_seen(self, name: str) -> float | None:
        times = [s[-1][0] for (_, n), s in self.series.items() if n == name and s]
        return max(times) if times else None

    def shares(self, t0: float, t1: float) -> dict[str, float]:
        """CPU seconds per wall second (1.0 = one core) of each child over [t0, t1]."""
        out: dict[str, float] = {}
        for (_, name), series in self.series.items():
            inside = [(t, c) for t, c in series if t0 <= t <= t1]
            if len(inside) >= 2 and inside[-1][0] > inside[0][0]:
                share = (inside[-1][1] - inside[0][1]) / (inside[-1][0] - inside[0][0])
                out[name] = out.get(name, 0.0) + share
        return out


# --- the measurements --------------------------------------------------------------------------

def _failure(done: subprocess.CompletedProcess) -> list[str]:
    """The last line a failed peer wrote (stderr, else stdout)."""
    return (done.stderr or done.stdout).strip().splitlines()[-1:]


def measure_pingpong(b: Bench) -> None:
    """Item 1: one-way latency between two bare rclpy processes."""
    work = b.fresh("pingpong")
    results = {}
    kinds = ("events", "single") if not b.quick else ("events",)
    for kind in kinds:
        topic = f"/huhr_bench_ping_{os.getpid()}_{kind}"
        pong = subprocess.Popen(_peer("pong", "--topic", topic, "--executor", kind), env=b.env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)
        try:
            out = work / f"ping_{kind}.json"
            done = subprocess.run(_peer("ping", "--topic", topic, "--executor", kind, "--count", str(b.sizes.pings), "--out", str(out)),
                                  env=b.env, capture_output=True, text=True, timeout=PEER_TIMEOUT_S)
        finally:
            _stop(pong)
        if done.returncode != 0 or not out.is_file():
            raise BenchError(f"ping-pong ({kind}) failed: {_failure(done)}")
        results[kind] = _percentiles(json.loads(out.read_text())["one_way_us"])
    p50, p99 = results["events"]
    b.add("pingpong_one_way_p50_us", p50, "µs", "raw rclpy ping-pong, one way, p50", 1)
    b.add("pingpong_one_way_p99_us", p99, "µs", "raw rclpy ping-pong, one way, p99", 1)
    b.details["pingpong_us"] = {k: {"p50": v[0], "p99": v[1]} for k, v in results.items()}


def _null_graph_spec(b: Bench, ns: str) -> dict[str, Any]:
    """The graph of the four nodes built in this process in namespace ``ns``, as bench_peer ``null`` takes it."""
    # rclpy and the nodes: imported only when the bench runs (the huhr CLI imports this module)
    import rclpy

    from huhr_bench.peer import graph_spec
    from huhr_eval.replay_inprocess import start_nodes
    from huhr_ros.processes import controller_params

    context = rclpy.Context()
    rclpy.init(args=[], context=context)
    nodes: dict[str, Any] = {}
    try:
        start_nodes(nodes, context, ns, controller_params({"params_file": b.params.source, "scenario": b.scenario.source}))
        return graph_spec(nodes, ns)
    finally:
        for node in nodes.values():
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def _drive_null_graph(b: Bench, work: Path, spec_file: Path, out: Path) -> subprocess.CompletedProcess:
    """A bench_peer ``null`` process per node of ``spec_file`` and the driver (``drive``, its
    results in ``out``), until the driver is done."""
    from huhr_bringup.run import WATCHED  # the supervisor's topics; huhr_bringup.run imports rclpy

    period = b.params.control.period
    timeout = PEER_TIMEOUT_S + 2 * (b.sizes.floor_paced + b.sizes.floor_steps) * period
    peers: dict[str, subprocess.Popen] = {}
    try:
        for name in controller_inputs():
            with open(work / f"null_{name}.log", "w") as log:
                peers[name] = subprocess.Popen(_peer("null", "--spec", str(spec_file), "--node", name), env=b.env,
                                               stdout=log, stderr=subprocess.STDOUT, text=True)
        return subprocess.run(_peer("drive", "--spec", str(spec_file), "--watched", ",".join(WATCHED), "--period", f"{period!r}",
                                    "--paced", str(b.sizes.floor_paced), "--steps", str(b.sizes.floor_steps), "--out", str(out)),
                              env=b.env, capture_output=True, text=True, timeout=timeout)
    finally:
        for p in peers.values():
            _stop(p)


def measure_graph_floor(b: Bench) -> None:
    """Item 1, the floor of items 4 and 5: the stack's graph in bare rclpy processes that compute
    nothing (bench_peer ``null`` and ``drive``), read off the four nodes built in this process."""
    work = b.fresh("graph_floor")
    spec = _null_graph_spec(b, f"/huhr_bench_floor_{os.getpid()}")
    spec_file, out = work / "graph.json", work / "drive.json"
    spec_file.write_text(json.dumps(spec, indent=1) + "\n")
    done = _drive_null_graph(b, work, spec_file, out)
    if done.returncode != 0 or not out.is_file():
        raise BenchError(f"graph floor: the driver failed: {_failure(done)} (see {work})")
    res = json.loads(out.read_text())
    p50, p99 = _percentiles(res["latency_us"][WARMUP_STEPS:])
    what = "raw rclpy, the stack's graph with null nodes (no physics, nothing computed)"
    b.add("graph_floor_lockstep_rtf", res["steps"] * res["period_s"] / res["wall_s"], "x", f"{what}, lockstep, real-time factor", 1)
    b.add("graph_floor_sensor_to_command_p50_us", p50, "µs", f"{what}, one step per period, sensors to both commands, p50", 1)
    b.add("graph_floor_sensor_to_command_p99_us", p99, "µs", f"{what}, one step per period, sensors to both commands, p99", 1)
    b.details["graph_floor"] = {"paced_steps": len(res["latency_us"]), "lockstep_steps": res["steps"], "lockstep_wall_s": res["wall_s"],
                                "subscriptions": {n: len(v["subs"]) for n, v in spec["nodes"].items()}}


def measure_physics(b: Bench) -> None:
    """Item 2: MuJoCo alone, fixed commands."""
    from huhr_sim_bridge.sim import HuhrSim  # mujoco: imported only when the bench runs (the huhr CLI imports this module)

    sim = HuhrSim.from_scenario(b.params, b.scenario)
    sim.apply_efforts(np.zeros(6))
    sim.apply_thrust(np.zeros(8))
    n = b.sizes.physics_steps
    t0 = time.perf_counter()
    for _ in range(n):
        sim.step()
    wall = time.perf_counter() - t0
    b.add("physics_rtf", n * sim.control_period / wall, "x", "MuJoCo alone (fixed commands, no ROS), real-time factor", 2)
    b.details["physics_ms_per_step"] = wall / n * 1e3


def measure_inprocess(b: Bench) -> None:
    """Item 3: huhr_core + MuJoCo in one process."""
    from huhr_eval import inprocess  # mujoco: imported only when the bench runs (the huhr CLI imports this module)

    t0 = time.perf_counter()
    trace = inprocess.run(b.params, b.scenario, duration=b.sizes.sim_s)
    wall = time.perf_counter() - t0
    sim_s = len(trace.t) * b.params.control.period
    b.add("inprocess_rtf", sim_s / wall, "x", f"in-process reference on {b.scenario.name}, real-time factor", 3)
    b.details["inprocess_ms_per_step"] = wall / len(trace.t) * 1e3


def measure_lockstep(b: Bench) -> None:
    """Item 4 (and the recorder's CPU share of item 7): run_stack without and with the recorder."""
    from huhr_bringup.run import run_stack  # rclpy: imported only when the bench runs (the huhr CLI imports this module)

    for record in (False, True):
        name = "lockstep_recorded" if record else "lockstep"
        out = b.fresh(name)
        with ChildCpu() as cpu:
            table = run_stack(b.params, b.scenario, out, namespace=BENCH_NAMESPACE, record=record)
        end = cpu.last_seen(BRIDGE.module)
        wall = float(table["wall_time_s"])
        shares = cpu.shares(end - wall, end) if end is not None else {}
        steps = max(int(table.get("steps_evaluated", 0)), 1)
        b.details[name] = {
            "wall_s": wall, "sim_s": float(b.scenario.duration), "steps": steps,
            "cpu_share_of_core": shares,
            "cpu_ms_per_step": {k: v * wall / steps * 1e3 for k, v in shares.items()},
        }
        what = "with the recorder" if record else "no recorder"
        b.add(f"{name}_rtf", table["real_time_factor"], "x", f"full stack, lockstep, on {b.scenario.name} ({what}), real-time factor",
              4, ">= 10x" if not record else "")
        if record:
            share = shares.get(RECORDER_MODULE)
            if share is None:
                raise BenchError("the recorder's CPU was not sampled (did it start? see lockstep_recorded/logs/recorder.log)")
            b.add("recorder_cpu_share", share, "cores", f"recorder CPU during {b.scenario.name} (1 = one core)", 7)
            b.add("recorder_cpu_fraction_of_stack", share / sum(shares.values()), "", "recorder share of the stack's CPU", 7)


def _call(graph: Any, client: Any) -> bool:
    """Call a Trigger service; whether it answered success within 10 s."""
    future = client.call_async(Trigger.Request())
    return graph.spin_until(future.done, 10.0) and bool(future.result().success)


def _realtime_ready(graph: Any, diags: dict[str, Any], ns: str) -> bool:
    """Each node reports a publisher on each of its inputs, and the bridge's commands have publishers."""
    inputs = all(diags[n].count(f"publishers_{t}") >= 1 for n, topics in controller_inputs().items() for t in topics)
    return inputs and all(graph.node.count_publishers(f"{ns}/{t}") >= 1 for t in BRIDGE.inputs)


def _start_realtime(b: Bench, graph: Any, clients: dict[str, Any], diags: dict[str, Any], procs: dict[str, Any], logs: Path,
                    latency_log: Path) -> None:
    """Start the bridge in realtime mode, holding step 0 by itself (``pause_at`` 0: no service
    call races its start-up), then the four nodes; return once every node is connected and the
    bridge's ``clients`` see its services."""
    from huhr_ros.processes import DIAGNOSTICS_PERIOD_S, START_TIMEOUT, NodeProcess  # rclpy: only when the bench runs

    common = {"params_file": b.params.source, "scenario": b.scenario.source}
    bridge = procs["sim_bridge"] = NodeProcess(BRIDGE.module, logs / "sim_bridge.log", BENCH_NAMESPACE, {
        **common, "mode": "realtime", "real_time_factor": 1.0, "duration": float(b.sizes.realtime_s), "seed": b.scenario.seed,
        "current": [float(c) for c in b.scenario.current], "latency_log": str(latency_log), "diagnostics_period": 0.5,
        "pause_at": 0.0}, b.env)
    served = lambda: all(c.service_is_ready() for c in clients.values())  # noqa: E731
    if not (graph.spin_until(lambda: served() or not bridge.running(), START_TIMEOUT) and served()):
        raise BenchError(f"realtime: the bridge did not come up (see {logs / 'sim_bridge.log'})")
    for spec in CONTROLLERS:
        procs[spec.name] = NodeProcess(spec.module, logs / f"{spec.name}.log", BENCH_NAMESPACE,
                                       {**common, "use_sim_time": True, "diagnostics_period": DIAGNOSTICS_PERIOD_S}, b.env)
    dead = lambda: [n for n, p in procs.items() if not p.running()]  # noqa: E731
    if not graph.spin_until(lambda: _realtime_ready(graph, diags, BENCH_NAMESPACE) or bool(dead()), START_TIMEOUT):
        raise BenchError(f"realtime: the stack did not connect within {START_TIMEOUT:.0f} s (see {logs})")
    if dead():
        raise BenchError(f"realtime: {', '.join(dead())} died at start-up (see {logs})")


def _run_realtime(b: Bench, logs: Path, latency_log: Path) -> dict[str, dict[str, str]]:
    """The bridge in realtime mode (1x) with the four nodes for ``realtime_s``, from a reset once
    all are connected; returns each node's last /diagnostics values."""
    from huhr_ros.processes import DiagnosticsWatch, Graph  # rclpy: only when the bench runs

    graph = Graph("huhr_bench")
    diags = {name: DiagnosticsWatch(graph, f"{BENCH_NAMESPACE}/{name}") for name in controller_inputs()}
    # before the bridge starts, so that it knows them (and their reply readers) before it serves
    clients = {name: graph.node.create_client(Trigger, f"{BENCH_NAMESPACE}/{name}") for name in ("reset", "resume")}
    procs: dict[str, Any] = {}
    try:
        _start_realtime(b, graph, clients, diags, procs, logs, latency_log)
        graph.spin_for(1.0)
        if not (_call(graph, clients["reset"]) and _call(graph, clients["resume"])):
            raise BenchError("realtime: the bridge did not reset and resume")
        if not graph.spin_until(lambda: not procs["sim_bridge"].running(), 3 * b.sizes.realtime_s + 30.0):
            raise BenchError("realtime: the bridge did not finish its duration")
        graph.spin_for(1.0)  # the nodes' last /diagnostics
    finally:
        codes = {name: p.stop() for name, p in procs.items()}
        graph.close()
    if codes.get("sim_bridge") != 0 or not latency_log.is_file():
        raise BenchError(f"realtime: the bridge exited with {codes.get('sim_bridge')} (see {logs / 'sim_bridge.log'})")
    return {name: watch.latest for name, watch in diags.items()}


def _add_latency(b: Bench, latency_log: Path) -> None:
    """Item 5, from the bridge's latency_log: the steps after the reset (its last epoch) less the
    first WARMUP_STEPS, from the publish of the sensors to the receipt of each command."""
    lines = latency_log.read_text().splitlines()
    col = {name: i for i, name in enumerate(lines[0].split(","))}
    rows = [line.split(",") for line in lines[1:]]
    last = max(int(r[col["epoch"]]) for r in rows)
    rows = [r for r in rows if int(r[col["epoch"]]) == last][WARMUP_STEPS:]
    lat: dict[str, list[float]] = {key: [] for key in HOPS}
    missed = 0
    for r in rows:
        received = [r[col[f"{t}_ns"]] for t in BRIDGE.inputs]
        if not all(received):
            missed += 1
            continue
        us = [(int(ns) - int(r[col["published_ns"]])) / 1e3 for ns in received]
        for t, value in zip(BRIDGE.inputs, us):
            lat[t].append(value)
        lat["command"].append(max(us))
    for key, label in (("command", " and ".join(BRIDGE.inputs)), *((t, t) for t in BRIDGE.inputs)):
        p50, p99 = _percentiles(lat[key])
        what = f"realtime, sensors to {label} of the same step ({HOPS[key]} hops)"
        b.add(f"realtime_sensor_to_{key}_p50_us", p50, "µs", f"{what}, p50", 5)
        b.add(f"realtime_sensor_to_{key}_p99_us", p99, "µs", f"{what}, p99", 5, "<= 5000 µs" if key == "command" else "")
    b.details["realtime"] = {"steps": len(rows), "steps_without_both_commands": missed, "sim_s": b.sizes.realtime_s}


def _add_node_compute(b: Bench, diagnostics: dict[str, dict[str, str]], logs: Path) -> None:
    """Item 6, from each node's last /diagnostics: its compute and thread CPU time per step."""
    node_details = {}
    for name in controller_inputs():
        d = diagnostics[name]
        try:
            p50, p99 = float(d["compute_only_p50_us"]), float(d["compute_only_p99_us"])
        except (KeyError, ValueError):
            raise BenchError(f"realtime: {name} reported no compute_only_* on /diagnostics (see {logs / (name + '.log')})") from None
        b.add(f"node_{name}_compute_p50_us", p50, "µs", f"{name}: step callback less publish, p50", 6)
        b.add(f"node_{name}_compute_p99_us", p99, "µs", f"{name}: step callback less publish, p99", 6, "<= 200 µs")
        try:  # thread CPU time: the same callback without the time the OS gave other processes (2 cores, 6 processes)
            b.add(f"node_{name}_cpu_p99_us", float(d["cpu_p99_us"]), "µs", f"{name}: step callback thread CPU time (with publish), p99", 6)
            b.add(f"node_{name}_cpu_only_p50_us", float(d["cpu_only_p50_us"]), "µs",
                  f"{name}: step callback thread CPU time less publish, p50", 6)
            b.add(f"node_{name}_cpu_only_p99_us", float(d["cpu_only_p99_us"]), "µs",
                  f"{name}: step callback thread CPU time less publish, p99", 6)
        except (KeyError, ValueError):
            raise BenchError(f"realtime: {name} reported no cpu_p99_us or cpu_only_* on /diagnostics "
                             f"(see {logs / (name + '.log')})") from None
        node_details[name] = {k: float(d[k]) for k in ("steps", "compute_p50_us", "compute_p99_us", "cpu_p50_us", "cpu_p99_us",
                                                       "cpu_only_p50_us", "cpu_only_p99_us") if k in d}
    b.details["nodes"] = node_details


def measure_realtime(b: Bench) -> None:
    """Items 5 and 6: the bridge in realtime mode with the four nodes."""
    work = b.fresh("realtime")
    logs = work / "logs"
    logs.mkdir()
    latency_log = work / "latency.csv"
    diagnostics = _run_realtime(b, logs, latency_log)
    _add_latency(b, latency_log)
    _add_node_compute(b, diagnostics, logs)


def _record_blast(b: Bench, work: Path, prefix: str, rates: list[float], phases: list[list[str]]) -> dict[str, int]:
    """The recorder on every topic of ``phases`` while bench_peer ``blast`` sends them (what it
    sent: ``work/blast.json``); the messages recorded per topic."""
    from huhr_ros.processes import NodeProcess  # rclpy: only when the bench runs

    bag = work / "bag"
    topics = [t for phase in phases for t in phase]
    rec = NodeProcess(RECORDER_MODULE, work / "recorder.log", None, {"output": str(bag), "topics": topics}, b.env)
    try:
        done = subprocess.run(_peer("blast", "--prefix", prefix, "--rates", ",".join(f"{r:g}" for r in rates),
                                    "--seconds", f"{b.sizes.recorder_seconds:g}", "--out", str(work / "blast.json")),
                              env=b.env, capture_output=True, text=True,
                              timeout=PEER_TIMEOUT_S + len(rates) * 10 * b.sizes.recorder_seconds)
        time.sleep(1.0)  # the recorder drains what DDS delivered
    finally:
        code = rec.stop(timeout=30.0)
    if done.returncode != 0 or not (work / "blast.json").is_file():
        raise BenchError(f"recorder: the blaster failed: {_failure(done)}")
    if code != 0 or not (bag / "metadata.yaml").is_file():
        raise BenchError(f"recorder: exited with {code} and no metadata.yaml (see {work / 'recorder.log'})")
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return {t["topic_metadata"]["name"]: int(t["message_count"]) for t in info["topics_with_message_count"]}


def measure_recorder(b: Bench) -> None:
    """Item 7: the recorder's highest lossless aggregate rate on the stack's message mix."""
    from huhr_bench.peer import blast_topics  # rclpy: only when the bench runs

    work = b.fresh("recorder_rate")
    rates = list(b.sizes.recorder_rates)
    prefix = f"/huhr_bench_rec_{os.getpid()}"
    phases = blast_topics(prefix, len(rates))
    counts = _record_blast(b, work, prefix, rates, phases)
    sent = json.loads((work / "blast.json").read_text())
    report = []
    best: dict[str, Any] | None = None
    for phase, topics in zip(sent["phases"], phases):
        recorded = sum(counts.get(t, 0) for t in topics)
        entry = {**phase, "recorded": recorded, "lost": phase["sent"] - recorded}
        report.append(entry)
        if entry["lost"] == 0 and (best is None or phase["msg_per_s"] > best["msg_per_s"]):
            best = entry
    b.details["recorder_phases"] = report
    if best is None:
        raise BenchError(f"recorder: lost messages at every rate tried ({', '.join(f'{r:g}' for r in rates)} msg/s); see {work}")
    b.details["recorder_rate_is_lower_bound"] = best is report[-1]
    b.add("recorder_lossless_msg_per_s", best["msg_per_s"], "msg/s",
          "recorder, highest aggregate rate recorded with zero loss (the stack's message mix)", 7, ">= 10000 msg/s")
    b.add("recorder_lossless_mb_per_s", best["bytes"] / best["seconds"] / 1e6, "MB/s", "the same in MB/s (CDR bytes)", 7)


def measure_replay(b: Bench) -> None:
    """Item 8: ``huhr replay`` on the golden bags (quick: the first steps of one)."""
    from huhr_eval.replay import replay, scenario_file  # rclpy: only when the bench runs

    root = Path(os.environ.get("HUHR_GOLDEN_DIR", "bags/golden"))
    if not root.is_dir():
        raise BenchError(f"replay: no golden bags in {root} (run from the workspace root, or set HUHR_GOLDEN_DIR)")
    names = golden_names(root)[: b.sizes.replay_bags]
    work = b.fresh("replay")
    for in_process, key, what in ((False, "replay_speed", "the nodes as processes over DDS"),
                                  (True, "replay_in_process_speed", "--in-process: the nodes in one process, no DDS")):
        sim_s = wall_s = 0.0
        per_bag = {}
        for name in names:
            run = read_run(root / name)
            scenario = scenario_file(run, None)
            if b.sizes.replay_steps is not None:  # the first steps only: every topic, and the operator, cut there
                keep = set(run.steps[: b.sizes.replay_steps])
                run = replace(run, stepped={t: {s: d for s, d in v.items() if s in keep} for t, v in run.stepped.items()},
                              operator=[o for o in run.operator if o[0] <= max(keep)])
            result = replay(run, b.params.source, scenario, {}, work / name / "logs", progress=False, in_process=in_process,
                            tolerance=EXACT)
            if result.problems or result.wall_s <= 0:
                raise BenchError(f"replay of {name}: {'; '.join(result.problems) or 'no steps'}")
            per_bag[name] = {"steps": result.steps, "sim_s": result.sim_s, "wall_s": result.wall_s, "speed": result.speed,
                             "exact": result.ok()}
            sim_s += result.sim_s
            wall_s += result.wall_s
        b.details[key.removesuffix("_speed")] = per_bag
        b.add(key, sim_s / wall_s, "x", f"huhr replay on {len(names)} golden bag(s) ({what}), sim s per wall s", 8, ">= 20x")


MEASUREMENTS: list[tuple[str, Callable[[Bench], None]]] = [
    ("raw rclpy ping-pong", measure_pingpong),
    ("raw rclpy, the stack's graph with null nodes", measure_graph_floor),
    ("physics", measure_physics),
    ("in-process reference", measure_inprocess),
    ("full stack, lockstep", measure_lockstep),
    ("full stack, realtime: latency and per-node compute", measure_realtime),
    ("recorder", measure_recorder),
    ("replay", measure_replay),
]
"""The measurements, in the order they run; each adds its figures to the Bench."""

RATIOS = [
    ("lockstep_rtf_vs_inprocess", "lockstep_rtf", "inprocess_rtf", 1, "full-stack lockstep RTF / in-process RTF"),
    ("lockstep_rtf_vs_graph_floor", "lockstep_rtf", "graph_floor_lockstep_rtf", 1, "full-stack lockstep RTF / the null graph's"),
    *[(f"realtime_sensor_to_command_{p}_vs_graph_floor", f"realtime_sensor_to_command_{p}_us", f"graph_floor_sensor_to_command_{p}_us", 1,
       f"sensors to both commands, {p} / the null graph's") for p in ("p50", "p99")],
    ("lockstep_recorded_rtf_vs_inprocess", "lockstep_recorded_rtf", "inprocess_rtf", 1,
     "full-stack lockstep RTF with the recorder / in-process RTF"),
    ("inprocess_rtf_vs_physics", "inprocess_rtf", "physics_rtf", 1, "in-process RTF / physics RTF"),
    *[(f"realtime_sensor_to_{key}_{p}_per_hop_vs_pingpong", f"realtime_sensor_to_{key}_{p}_us", f"pingpong_one_way_{p}_us", hops,
       f"sensors to {key}, {p}, per hop / raw ping-pong one way {p}")
      for key, hops in HOPS.items() for p in ("p50", "p99")],
]
"""(key, numerator figure, denominator figure, hops, label): value = numerator / (hops * denominator)."""


def ratios(figures: dict[str, Figure]) -> dict[str, Ratio]:
    out = {}
    for key, of, to, per, label in RATIOS:
        if of in figures and to in figures:
            out[key] = Ratio(figures[of].value / (per * figures[to].value), of, to, per, label)
    return out


# --- output ------------------------------------------------------------------------------------

def _fmt(value: float) -> str:
    if not math.isfinite(value):
        return str(value)
    if abs(value) >= 1000:
        return f"{value:,.0f}"
    if abs(value) >= 100:
        return f"{value:.0f}"
    if abs(value) >= 10:
        return f"{value:.1f}"
    return f"{value:.3g}" if abs(value) >= 0.01 else f"{value:.2g}"


def markdown(figures: dict[str, Figure], rat: dict[str, Ratio], meta: dict[str, Any]) -> str:
    """The table of bench.md."""
    by_num: dict[str, list[Ratio]] = {}
    for r in rat.values():
        by_num.setdefault(r.of, []).append(r)
    lines = [
        "| # | figure | value | ratio to its floor | target |",
        "| --- | --- | --- | --- | --- |",
    ]
    for key, f in sorted(figures.items(), key=lambda kv: kv[1].item):
        ratio = "; ".join(f"{_fmt(r.value)} ({'per hop, ' if r.per > 1 else ''}vs `{r.to}`)" for r in by_num.get(key, []))
        unit = f" {f.unit}" if f.unit and f.unit != "x" else ("x" if f.unit == "x" else "")
        lines.append(f"| {f.item} | {f.label} (`{key}`) | {_fmt(f.value)}{unit} | {ratio} | {f.target} |")
    extra = [k for k, r in rat.items() if r.of not in figures]
    for key in extra:
        r = rat[key]
        lines.append(f"| | {r.label} (`{key}`) | | {_fmt(r.value)} | |")
    head = (f"# huhr bench\n\n`{meta['command']}` on {meta['cpus']} CPUs ({meta['machine']}), {meta['date']}, "
            f"executor {meta['executor']}, {meta['rmw']}; load average {meta['load_before']} before, {meta['load_after']} after.\n\n")
    return head + "\n".join(lines) + "\n"


def _meta(command: str) -> dict[str, Any]:
    try:
        rclpy_version = metadata.version("rclpy")
    except metadata.PackageNotFoundError:
        rclpy_version = "?"
    kind = executor_kind()
    return {
        "command": command,
        "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "cpus": os.cpu_count(),
        "machine": f"{platform.machine()}, {platform.system()} {platform.release()}, Python {platform.python_version()}",
        "rclpy": rclpy_version,
        "rmw": os.environ.get("RMW_IMPLEMENTATION", "default rmw"),
        "executor": "EventsExecutor" if kind == "events" and events_available() else "SingleThreadedExecutor",
        "ros_domain_id": os.environ.get("ROS_DOMAIN_ID"),
        "load_before": " ".join(f"{x:.2f}" for x in os.getloadavg()),
    }


def _scenario(sizes: Sizes, out: Path) -> Any:
    """``paper``, or with ``sizes.sim_s`` a short one (``out/paper_short.yaml``): the same planes
    and start, fewer seconds."""
    scenario = load_scenario("paper")
    if sizes.sim_s is None:
        return scenario
    doc = yaml.safe_load(Path(scenario.source).read_text())
    doc["name"], doc["duration"] = f"{scenario.name}_{sizes.sim_s:g}s", float(sizes.sim_s)
    doc.pop("expect", None)
    short = out / "paper_short.yaml"
    short.write_text(yaml.safe_dump(doc, sort_keys=False))
    return load_scenario(str(short))


def _measure(bench: Bench, only: list[str] | None) -> dict[str, float]:
    """Run the MEASUREMENTS (``only``: those whose function name contains one of these words) in
    order; the wall seconds of each."""
    timings = {}
    for title, fn in MEASUREMENTS:
        if only and not any(word in fn.__name__ for word in only):
            continue
        print(f"huhr bench: {title} ...", flush=True)
        t0 = time.monotonic()
        fn(bench)
        timings[fn.__name__] = time.monotonic() - t0
    return timings


def run_bench(out: Path, quick: bool = False, domain: int | None = None, only: list[str] | None = None) -> dict[str, Any]:
    """Run the measurements (``only``: those whose function name contains one of these words),
    write ``out/bench.md`` and ``out/bench.json``, and return the JSON document."""
    if out.exists() and not out.is_dir():
        raise BenchError(f"--out {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    os.environ["ROS_DOMAIN_ID"] = str(domain if domain is not None else random.randint(101, 230))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    sizes = QUICK if quick else FULL
    params = load_params()
    scenario = _scenario(sizes, out)
    meta = _meta("huhr bench" + (" --quick" if quick else "") + f" --out {out}")
    bench = Bench(out=out, sizes=sizes, quick=quick, params=params, scenario=scenario, env=dict(os.environ))
    timings = _measure(bench, only)
    meta["load_after"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
    meta["seconds_per_measurement"] = timings
    meta["sizes"] = asdict(sizes)
    rat = ratios(bench.figures)
    doc = {
        "meta": meta,
        "figures": {k: asdict(f) for k, f in bench.figures.items()},
        "ratios": {k: asdict(r) for k, r in rat.items()},
        "details": bench.details,
    }
    (out / "bench.json").write_text(json.dumps(doc, indent=2, default=str) + "\n")
    (out / "bench.md").write_text(markdown(bench.figures, rat, meta))
    return doc


def _cmd(args: argparse.Namespace) -> int:
    out = Path(args.out)
    doc = run_bench(out, quick=args.quick, domain=args.domain, only=args.only)
    print((out / "bench.md").read_text())
    print(f"huhr bench: wrote {out / 'bench.md'} and {out / 'bench.json'} ({sum(doc['meta']['seconds_per_measurement'].values()):.0f} s)")
    return 0


def _domain(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if not 0 <= value <= 232:
        raise argparse.ArgumentTypeError(f"{value} is not a ROS domain id in 0..232")
    return value


def add_parser(sub: Any) -> None:
    """Register ``huhr bench``."""
    p = sub.add_parser("bench", help="benchmarks side by side: DDS and MuJoCo floors, in-process, the full stack, the recorder",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="bags/runs/bench", help="output directory (bench.md, bench.json and each measurement's files)")
    p.add_argument("--quick", action="store_true", help="tiny sizes: every figure once, in about a minute (the smoke test)")
    p.add_argument("--domain", type=_domain, default=None, help="ROS domain id (default: a random one in 101..230)")
    p.add_argument("--only", nargs="+", default=None, metavar="WORD",
                   help="run only the measurements whose function name contains a WORD (pingpong, graph, physics, "
                        "inprocess, lockstep, realtime, recorder, replay)")
    p.set_defaults(func=_cmd)
