"""``huhr run``: the bridge, the four controller nodes and the recorder as separate processes.

ROS 2 launch is not on PyPI, so this is a small supervisor (huhr_ros.processes). It:

1. starts the bridge (lockstep) and waits for its services;
2. starts mode_switcher, cpg, hip_pd, allocator (and the recorder, when installed) in the same
   namespace, each with its log file in ``OUT/logs``;
3. waits until every node reports, on /diagnostics, a publisher for each of its inputs, and the
   graph shows every expected subscription; then ``reset``s the bridge, so that step 0 goes out
   again, to everybody (the first step 0 went out before the nodes existed);
4. runs the scenario to its end, sending the operator yaw commands on ``desired_yaw``, with a
   tqdm progress bar. For each command the bridge pauses by itself (its ``pause_at``) at the
   last step before the command's time; the command goes out between that step and the next,
   so it is in force from the first step at or after its time, in every run alike;
5. supervises: a controller node or the recorder that dies is started again
   (huhr_bringup.restarts: at most 3 times, after 0.5, 1, 2 s), with its log in
   ``OUT/logs/<name>.<n>.log``. While it is down the bridge steps every FAULT_STEP_WALL wall
   seconds (its ``lockstep_timeout`` and ``min_step_wall``), so that sim time goes on at a
   steady pace, 0.1x real time, under the command-silence rule and the other nodes' watchdogs; a restarted cpg node resumes from the last
   ``cpg_state``/``hip_targets`` (huhr_core.resume); a restarted recorder writes ``OUT/bag.<n>``.
   A scenario's ``faults: - {kill: NAME, at: S}`` sends that process SIGKILL at sim time S;
   ``OUT/faults.json`` lists the kills and restarts. A restarted mode_switcher resumes from the
   last ``gait_mode`` (the plane it is on);
6. stops everything with SIGINT and exits non-zero, naming the process, if the bridge died or a
   process used up its restarts.

For evaluation it listens to ground truth, gait_mode, cpg_state, joint_states, leg contacts and
thrust, checks each message as the node that consumes the topic does (``_Decoded``: a bad one is
counted and skipped, the first valid one of a step kept), joins them by stamp (``OUT/run.npz``), and
writes ``OUT/kpis.json`` (huhr_eval.kpis.evaluate, as ``huhr sim`` does; identical for two runs of one
scenario), ``OUT/timing.json`` (wall time, real-time factor), ``OUT/rejections.json`` (what it
skipped, and what the nodes and the bridge rejected) and the figures.
``OUT/scenario.yaml`` and ``OUT/params.yaml`` are copies of the files the run used (``huhr replay``
reads the scenario from there); with ``--params-overlay`` ``OUT/params.yaml`` is the merged
parameter file (huhr_core.params.write_params), the ``params_file`` every node gets.

``_Stack`` is one run: ``start`` (1-3), ``loop`` (4-5, with ``_Supervisor``), ``stop`` (6) and
``evaluate`` (the files above).
"""

from __future__ import annotations

import importlib.util
import json
import os
import random
import re
import shutil
import signal
import sys
import time
from collections.abc import Callable, Iterator, Mapping, MutableMapping
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Int64
from std_srvs.srv import Trigger
from tqdm import tqdm

from huhr_bringup.restarts import Event, RestartPolicy
from huhr_core import resume, stack
from huhr_core.attitude import body_attitude
from huhr_core.errors import HuhrError
from huhr_core.graph import BRIDGE, RECORDER_MODULE, TOPIC_TYPES, consumers, controller_inputs
from huhr_core.params import Params
from huhr_core.scenario import KILLABLE, Scenario
from huhr_eval import kpis
from huhr_msgs.msg import CpgState, GaitMode, HipTargets, LegContacts, ThrusterCommand
from huhr_ros import msgs
from huhr_ros.processes import (
    START_TIMEOUT,
    DiagnosticsWatch,
    Graph,
    NodeProcess,
    connected,
    controller_params,
    controller_process,
    start_controllers,
)
from huhr_sim_bridge import convert
from huhr_sim_bridge.plant import NOMINAL, Plant

CONSUMERS = {t: consumers(t) for t in TOPIC_TYPES if consumers(t)}
"""Subscriptions of the graph's nodes on each topic (the supervisor and the recorder add theirs)."""
WATCHED = ("sim/ground_truth", "sim/leg_contacts", "gait_mode", "cpg_state", "joint_states", "hip_targets", "thrust")
"""Topics the supervisor itself listens to (for the KPIs)."""
NORMAL_LOCKSTEP_TIMEOUT = 5.0
"""The bridge's lockstep_timeout in a run, from the reset on: the most wall time a step whose
commands do not come costs (the bridge cannot tell a late command from one that never comes; it
then steps on the held command). At 60 s, a step that one node drops stalls a run for a minute.
The bound lies well above the slowest step that completes: on 2 cores, under a stray publisher's
1,000 garbage messages a second for 60 s beside other stacks (load average 13), the
sensors-to-both-commands latency is p99.9 0.39 s and at most 0.98 s (15 s with rclpy's own
warning throttle: huhr_ros.diagnostics). 5 s is five times that."""
STARTUP_LOCKSTEP_TIMEOUT = 2 * START_TIMEOUT
"""... and until the reset: the bridge holds its first step 0 while the stack starts (a node that
came up in the middle of a timeline the reset then abandons would keep samples of it)."""
FAULT_STEP_WALL = 0.2
"""... and while a node is down: the bridge steps every 0.2 wall seconds, with what commands came
(the command-silence rule for the others) and the other nodes' safe outputs: sim time runs at a
steady 0.1x real time, whether the safe outputs come at once or not at all."""
RESTART_MARKS = {"mode_switcher": "mode", "cpg": "targets", "allocator": "thrust"}
"""The nodes whose output is in every step of the run's record: one of them is back at the first step
after it was found dead that the supervisor has whole (STEP_TOPICS); hip_pd and the recorder are
back by their diagnostics."""
STEP_TOPICS = ("truth", "mode", "cpg", "joints", "contacts", "thrust", "targets")
"""The collected topics a step of the run's record (run.npz, ``_arrays``) has."""
RESTARTABLE = KILLABLE
"""What the supervisor restarts (the bridge is the robot): the processes a scenario may kill."""
class RunError(HuhrError):
    """A process of the stack failed."""


class _Candidates(list):
    """The messages (serialised) that came for one stamp, not yet checked."""


class _Decoded(MutableMapping):
    """stamp -> fn(message, value) of one tapped topic, for the first message of each stamp that
    passes ``check`` (message -> (value, reason)), kept as the serialised bytes until first read.

    The supervisor takes seven topics a step for the KPIs and the restarts, and reads most of
    them once, after the run: deserialised in the callback they cost it about 1 ms of CPU a step,
    on the two cores the stack steps on.

    Any process may publish on these topics, so what is kept passes the check of the node that
    consumes the topic (huhr_ros.msgs, huhr_sim_bridge.convert: the same functions, not a copy of
    their rules). A message that fails it is skipped and counted (``rejected``, ``reasons``), and
    of two valid messages for a stamp the first stays and the second is counted (``duplicates``),
    as in the nodes' join (huhr_ros.sync): whatever a stray publisher sends, the real message of
    each step is the one kept, and a stamp with no valid message is simply absent. Reading a
    stamp, or iterating, checks what it needs to (each message is decoded at most once);
    ``newest`` checks from the newest stamp down."""

    MAX_REASONS = 20
    """Distinct rejection reasons counted one by one (the rest as 'other')."""

    def __init__(self, msg_type: type, fn: Callable[[Any, Any], Any],
                 check: Callable[[Any], tuple[Any, str]] | None = None, counted: bool = True) -> None:
        self._type, self._fn = msg_type, fn
        self._check = check or (lambda m: (m, ""))
        self._deserialize, self._stamp = deserialize_message, msgs.cdr_stamp_ns
        self._items: dict[int, Any] = {}
        self._late: list[bytes] = []  # messages for stamps already decoded: checked only for the counts
        self.counted = counted
        """Whether this store's counts are the topic's (several stores may keep one topic)."""
        self.rejected = self.duplicates = 0
        self.reasons: dict[str, int] = {}

    def put(self, data: bytes) -> None:
        stamp = self._stamp(data)
        if stamp is None:
            self._reject("too short to hold a header")
            return
        held = self._items.get(stamp)
        if held is None:
            self._items[stamp] = _Candidates((data,))
        elif type(held) is _Candidates:
            held.append(data)
        else:
            self._late.append(data)

    def _reject(self, reason: str) -> None:
        self.rejected += 1
        key = reason if reason in self.reasons or len(self.reasons) < self.MAX_REASONS else "other"
        self.reasons[key] = self.reasons.get(key, 0) + 1

    def _decode(self, data: bytes) -> tuple[bool, Any]:
        """(True, fn(message, value)) for a message that passes the check; (False, None), counted, else."""
        try:
            msg = self._deserialize(data, self._type)
        except Exception as exc:  # bytes that are not this type's CDR: the middleware's error, whatever its class
            self._reject(f"does not deserialise: {exc}")
            return False, None
        value, reason = self._check(msg)
        if value is None:
            self._reject(reason)
            return False, None
        return True, self._fn(msg, value)

    def _valid(self, stamp: int) -> bool:
        """Whether ``stamp`` has a message that passes the check (checking its messages now, in
        arrival order, if need be); a stamp without one is forgotten."""
        held = self._items.get(stamp, _Candidates())
        if type(held) is not _Candidates:
            return True
        for i, data in enumerate(held):
            ok, value = self._decode(data)
            if ok:
                self._items[stamp] = value
                self._late.extend(held[i + 1:])
                return True
        self._items.pop(stamp, None)
        return False

    def newest(self, default: int) -> int:
        """The newest stamp with a valid message, or ``default``."""
        if not self._items:
            return default
        top = max(self._items)
        if self._valid(top):
            return top
        return next((s for s in sorted(self._items, reverse=True) if self._valid(s)), default)

    def valid_after(self, stamp: int) -> list[int]:
        """The stamps after ``stamp`` with a valid message, in arrival order (checks only those)."""
        return [s for s in list(self._items) if s > stamp and self._valid(s)]

    def raw_stamps(self) -> list[int]:
        """Every stamp some message came for, checked or not."""
        return list(self._items)

    def counts(self) -> dict[str, Any]:
        """Messages skipped: ``rejected`` (with their ``reasons``) and ``duplicates``; checks every message."""
        for s in list(self._items):
            self._valid(s)
        late, self._late = self._late, []
        for data in late:
            ok, _ = self._decode(data)
            self.duplicates += int(ok)
        return {"rejected": self.rejected, "duplicates": self.duplicates, "reasons": dict(self.reasons)}

    def clear(self) -> None:
        self._items.clear()
        self._late.clear()
        self.rejected = self.duplicates = 0
        self.reasons.clear()

    def __getitem__(self, stamp: int) -> Any:
        if not self._valid(stamp):
            raise KeyError(stamp)
        return self._items[stamp]

    def __setitem__(self, stamp: int, value: Any) -> None:
        self._items[stamp] = value

    def __delitem__(self, stamp: int) -> None:
        del self._items[stamp]

    def __iter__(self) -> Iterator[int]:
        return iter([s for s in list(self._items) if self._valid(s)])

    def __len__(self) -> int:
        return sum(1 for _ in self)


def _collectors(graph: Any, ns: str, params: Params, scenario: Scenario) -> dict[str, Any]:
    """What the supervisor keeps of each topic it listens to (WATCHED), by stamp (``_Decoded``),
    each checked as the node that consumes it checks it (the evaluation-only topics, which no node
    consumes, for finite values)."""
    data: dict[str, Any] = {}

    def keep(name: str, msg_type: type, check: Callable[[Any], tuple[Any, str]], fn: Callable[[Any, Any], Any],
             counted: bool = True) -> Callable[[bytes], None]:
        """Every valid message of the topic as data[name]."""
        store = data[name] = _Decoded(msg_type, fn, check, counted)
        return store.put

    def both(a, b):
        def on(m: Any) -> None:
            a(m)
            b(m)
        return on

    def fields(*names: str):
        return lambda m, _v: {k: np.array(getattr(m, k)) for k in names}

    def collect(msg_type: type, topic: str, fn: Callable[[bytes], None]) -> None:
        graph.collect(msg_type, f"{ns}/{topic}", fn=fn, raw=True)

    def finite(what: str, *values: Any) -> tuple[Any, str]:
        return (True, "") if msgs.all_finite(*values) else (None, f"{what}: a value is not finite")

    def truth(m: Any) -> tuple[Any, str]:
        p, o = m.pose.pose.position, m.pose.pose.orientation
        return finite("sim/ground_truth.pose", p.x, p.y, p.z, o.x, o.y, o.z, o.w)

    def contacts(m: Any) -> tuple[Any, str]:
        return finite("sim/leg_contacts", m.normal_force, m.tangential_force, m.slip_speed)

    def mode(m: Any) -> tuple[Any, str]:  # the cpg and allocator nodes' check
        return msgs.mode_output(m, msgs.seconds(msgs.stamp_ns(m.header.stamp)), scenario.pitches)

    velocity_bound = msgs.ABSURD_VELOCITY_FACTOR * params.hip_motor.velocity_limit  # as the hip_pd and allocator nodes

    def joints(m: Any) -> tuple[Any, str]:
        return msgs.joint_reading(m, max_velocity=velocity_bound)

    def thrust(m: Any) -> tuple[Any, str]:  # the bridge's check: what it would apply
        checked = convert.thrust_from_msg(m)
        return (checked.value if checked.ok else None), checked.reason

    collect(Odometry, "sim/ground_truth", keep("truth", Odometry, truth, lambda m, _v: (
        (m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z),
        (m.pose.pose.orientation.x, m.pose.pose.orientation.y, m.pose.pose.orientation.z, m.pose.pose.orientation.w))))
    collect(GaitMode, "gait_mode", both(keep("mode", GaitMode, mode, lambda m, _v: (m.mode, m.wall_index)),
                                        keep("mode_full", GaitMode, mode, fields("mode", "wall_index", "leg_wall_pitch"),
                                             counted=False)))
    # cpg_state and hip_targets: also the whole message, for a restarted cpg node (huhr_core.resume).
    # One subscription per topic: huhr run counts them to know when the recorder has subscribed too.
    cpg_fields = fields("u", "v", "stance", "cycle", "heading_error", "desired_heading")
    collect(CpgState, "cpg_state", both(keep("cpg", CpgState, msgs.stance_and_heading_error, lambda m, _v: tuple(m.stance)),
                                        keep("cpg_full", CpgState, msgs.stance_and_heading_error, cpg_fields, counted=False)))
    collect(JointState, "joint_states", keep("joints", JointState, joints, lambda _m, v: tuple(v[0])))  # q in leg order
    collect(LegContacts, "sim/leg_contacts", keep("contacts", LegContacts, contacts, lambda m, _v: (
        tuple(m.in_contact), tuple(m.normal_force), tuple(m.tangential_force), tuple(m.slip_speed))))
    targets_fields = fields("position", "velocity", "support_angle", "swing_angle", "wall_pitch", "delta_theta")
    collect(HipTargets, "hip_targets", both(keep("targets", HipTargets, msgs.hip_targets, lambda m, _v: tuple(m.position)),
                                            keep("targets_full", HipTargets, msgs.hip_targets, targets_fields, counted=False)))
    collect(ThrusterCommand, "thrust", keep("thrust", ThrusterCommand, thrust, lambda m, _v: (tuple(m.thrust), tuple(m.saturated))))
    return data


TOPICS = {"truth": "sim/ground_truth", "mode": "gait_mode", "cpg": "cpg_state", "joints": "joint_states",
          "contacts": "sim/leg_contacts", "targets": "hip_targets", "thrust": "thrust"}
"""The topic of each collected store that counts for it."""


NODE_COUNTS = ("steps", "steps_dropped", "duplicate_stamps", "out_of_order", "time_resets", "join_timeouts")
"""The /diagnostics values of a node that ``rejections.json`` gives besides its ``rejected_*``."""
BRIDGE_COUNTS = ("steps", "lockstep_timeouts", "stale_hip_efforts", "stale_thrust", "duplicate_hip_efforts", "duplicate_thrust")
"""... and of the bridge."""


def write_rejections(out: Path, data: Mapping[str, Any], diags: Mapping[str, Any], bridge: Any) -> dict[str, Any]:
    """``OUT/rejections.json``: the messages the supervisor skipped per tapped topic (``_Decoded``),
    the rejections and join counts each node and the bridge last reported on /diagnostics; one
    warning line per topic with skipped messages, and one for lockstep timeouts. Returns the document."""
    def numbers(values: Mapping[str, str], keys: Any) -> dict[str, int]:
        picked = {k: v for k, v in values.items() if k.startswith("rejected_") or k in keys}
        return {k: int(v) for k, v in picked.items() if v.lstrip("-").isdigit()}

    taps = {TOPICS[k]: store.counts() for k, store in data.items() if store.counted}
    doc = {"supervisor": taps, "nodes": {n: numbers(d.latest, NODE_COUNTS) for n, d in diags.items()},
           "sim_bridge": numbers(bridge.latest, BRIDGE_COUNTS)}
    (out / "rejections.json").write_text(json.dumps(doc, indent=2) + "\n")
    for topic, c in taps.items():
        if c["rejected"] or c["duplicates"]:
            first = next(iter(c["reasons"]), "")
            print(f"  huhr run: skipped {c['rejected']} {topic} messages that fail its consumers' check"
                  + (f" (e.g. {first})" if first else "") + f" and {c['duplicates']} second ones for a stamp", flush=True)
    timeouts = doc["sim_bridge"].get("lockstep_timeouts", 0)
    if timeouts:
        print(f"  huhr run: the bridge stepped {timeouts} time(s) without a step's commands, after lockstep_timeout "
              "(see logs/sim_bridge.log)", flush=True)
    return doc


def _arrays(data: Mapping[str, Any], scenario: Scenario) -> SimpleNamespace:
    """Per-step arrays for huhr_eval.kpis, over the stamps every topic has a valid message for."""
    stamps = sorted(set.intersection(*(set(data[k]) for k in ("truth", "mode", "cpg", "joints", "contacts", "thrust", "targets"))))
    if not stamps:
        raise RunError("no step has a valid message on every topic the KPIs need (see rejections.json and logs/)")
    t = np.array(stamps, dtype=float) / 1e9
    contacts = [data["contacts"][s] for s in stamps]
    return SimpleNamespace(
        t=t,
        position=np.array([data["truth"][s][0] for s in stamps]),
        orientation=np.array([data["truth"][s][1] for s in stamps]),
        mode=np.array([data["mode"][s][0] for s in stamps]),
        wall_index=np.array([data["mode"][s][1] for s in stamps]),
        desired_yaw=np.array([scenario.desired_yaw_at(x) for x in t]),
        q=np.array([data["joints"][s] for s in stamps]),
        stance=np.array([data["cpg"][s] for s in stamps], dtype=bool),
        in_contact=np.array([c[0] for c in contacts], dtype=bool),
        normal_force=np.array([c[1] for c in contacts]),
        tangential_force=np.array([c[2] for c in contacts]),
        slip=np.array([c[3] for c in contacts]),
        thrust=np.array([data["thrust"][s][0] for s in stamps]),
        saturated=np.array([data["thrust"][s][1] for s in stamps], dtype=bool),
        q_desired=np.array([data["targets"][s] for s in stamps]),
    )


class _Stack:
    """One ``huhr run``: ``start`` brings the stack up, ``loop`` runs the scenario to its end, ``stop``
    ends every process, ``evaluate`` writes what the run's record gives. Making one prepares ``out``,
    the environment of the processes and the supervisor's graph, with its taps (``_collectors``) and
    diagnostics watches."""

    def __init__(self, params: Params, scenario: Scenario, out: Path, namespace: str, plant: Plant | None) -> None:
        self.params, self.scenario, self.out, self.namespace, self.plant = params, scenario, out, namespace, plant
        out.mkdir(parents=True, exist_ok=True)
        for source, name in ((scenario.source, "scenario.yaml"), (params.source, "params.yaml")):  # what `huhr replay` reads
            target = out / name  # a merged parameter file (--params-overlay) is written there already and is the source
            if Path(source).is_file() and not (target.is_file() and Path(source).samefile(target)):
                shutil.copyfile(source, target)
        self.logs = out / "logs"
        self.logs.mkdir(exist_ok=True)
        os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(1, 100)))
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        self.env = dict(os.environ)
        self.common = {"params_file": params.source, "scenario": scenario.source}
        self.args = launch_args(params, scenario, out, namespace)
        self.graph = Graph("huhr_run", executor="events")  # it only collects: a fraction of the CPU (huhr_ros.processes)
        self.data = _collectors(self.graph, namespace, params, scenario)
        self.diags = {name: DiagnosticsWatch(self.graph, f"{namespace}/{name}") for name in controller_inputs()}
        self.recorder_diag = DiagnosticsWatch(self.graph, f"{namespace}/recorder")
        self.bridge_diag = DiagnosticsWatch(self.graph, f"{namespace}/sim_bridge")
        self.yaw_pub = self.graph.publisher(Float64, f"{namespace}/desired_yaw")
        self.procs: dict[str, Any] = {}
        self.supervisor: _Supervisor | None = None
        self.recording = False
        self.commands: list[tuple[float, float]] = []
        """The operator yaw commands (time, yaw) not sent yet."""
        self.codes: dict[str, int | None] = {}
        """The exit status of each process, once stopped."""
        self.wall = 0.0
        """Wall seconds from the reset to the bridge's exit."""

    def start(self, record: bool) -> None:
        """The bridge, the controllers and (with ``record``, when installed) the recorder; once they are
        connected, the supervisor and the bridge's reset."""
        self.procs["sim_bridge"] = NodeProcess(BRIDGE.module, self.logs / "sim_bridge.log", self.namespace,
                                               bridge_params(self.args, self.scenario, self.plant), self.env)
        self.reset, self.pause, self.resume = (self.graph.node.create_client(Trigger, f"{self.namespace}/{service}")
                                               for service in ("reset", "pause", "resume"))
        if not self.graph.spin_until(lambda: self.reset.service_is_ready() or not self.procs["sim_bridge"].running(), START_TIMEOUT):
            raise RunError("sim_bridge: did not come up (see logs/sim_bridge.log)")
        self.procs.update(start_controllers(self.logs, self.namespace, self.common, self.env))
        self.recording = record and importlib.util.find_spec(RECORDER_MODULE) is not None
        if self.recording:
            self.procs["recorder"] = _start_recorder(self.args, self.logs, self.env)
        self._connect()
        self.supervisor = _Supervisor(self.graph, self.procs, self.data, self.diags, self.recorder_diag, self.out, self.logs,
                                      self.namespace, self.common, self.env, self.scenario, self.args)
        self._reset()

    def _connect(self) -> None:
        """Wait until every node has its inputs and the graph shows every expected subscription."""
        expected = expected_subscriptions(set(CONSUMERS) | set(WATCHED), self.recording)

        def ready() -> bool:
            return connected(self.graph, self.diags, self.namespace, expected)

        if not self.graph.spin_until(lambda: ready() or _dead(self.procs), START_TIMEOUT):
            raise RunError("the stack did not connect within %.0f s (see logs/)" % START_TIMEOUT)
        _raise_if_dead(self.procs)
        self.graph.spin_for(1.0)

    def _reset(self) -> None:
        """Reset the bridge, so that step 0 goes out again, to every node, and run at the normal lockstep timeout."""
        self.commands = list(self.scenario.yaw_commands)
        if self.commands:  # before the reset, so that even a command in the first steps lands exactly
            self.supervisor.set_bridge(pause_at=float(self.commands[0][0]))
        for d in self.data.values():
            d.clear()  # (the step 0 before the reset)
        if not _call(self.graph, self.reset):
            raise RunError("sim_bridge: reset failed")
        self.supervisor.set_bridge(lockstep_timeout=NORMAL_LOCKSTEP_TIMEOUT)

    def loop(self) -> None:
        """The scenario to the bridge's exit: the operator commands at their steps, the supervisor's
        kills and restarts in between, a progress bar."""
        period_ns = round(self.params.control.period * 1e9)
        started = time.monotonic()
        bar = _progress_bar(float(self.scenario.duration))
        while self.procs["sim_bridge"].running():
            self.graph.spin_for(0.05)
            now = self.data["truth"].newest(0) / 1e9
            self.supervisor.check(now)
            if self.commands and self.data["truth"].newest(0) + period_ns >= round(self.commands[0][0] * 1e9):  # paused there (pause_at)
                self._send_command()
            bar.update(round(min(now, bar.total) - bar.n, 2))
        self.wall = time.monotonic() - started
        bar.close()
        self.graph.spin_for(1.0)
        rc = self.procs["sim_bridge"].proc.returncode
        if rc != 0:
            raise RunError(f"sim_bridge: exited with status {rc} (see logs/sim_bridge.log)")

    def _send_command(self) -> None:
        """With the bridge paused before the next command's time: the command, between two steps; then
        the pause for the one after it, and the bridge resumed."""
        at, yaw = self.commands[0]
        _quiesce(self.graph, _pause(self.graph, self.pause), self.data, self.recorder_diag if self.recording else None,
                 self.namespace, self.supervisor.recorder_missed)
        self.yaw_pub.publish(Float64(data=float(yaw)))
        self.supervisor.last_yaw = float(yaw)
        self.graph.spin_until(lambda: abs(float(self.diags["cpg"].latest.get("desired_yaw", "nan")) - yaw) < 1e-9, 5.0)
        self.commands.pop(0)
        if self.commands:
            self.supervisor.set_bridge(pause_at=float(self.commands[0][0]))
        _call(self.graph, self.resume)

    def stop(self) -> None:
        """OUT/faults.json (also after a failure: what was killed and restarted), then every process
        stopped (SIGINT) and the graph closed."""
        if self.supervisor is not None:
            self.supervisor.write()
        self.codes = {name: p.stop() for name, p in self.procs.items()}
        self.graph.close()

    def raise_if_failed(self) -> None:
        """RunError naming each process that exited with an error (not a kill of the scenario's that the
        run ended before its restart)."""
        killed_last = self.supervisor.pending_kills() if self.supervisor is not None else set()
        failed = {n: c for n, c in self.codes.items() if c not in (0, -2, 130) and not (c == -9 and n in killed_last)}
        if failed:
            raise RunError("; ".join(f"{n}: exited with status {c} (see logs/{n}.log)" for n, c in failed.items()))

    def evaluate(self) -> dict[str, Any]:
        """``OUT/rejections.json``, ``OUT/run.npz`` (the joined per-step arrays) and the evaluation
        (huhr_eval.kpis.evaluate: kpis.json, timing.json, the figures); returns the KPI table."""
        write_rejections(self.out, self.data, self.diags, self.bridge_diag)
        run = _arrays(self.data, self.scenario)
        np.savez_compressed(self.out / "run.npz", **vars(run))
        # Fig. 14: the stack's record holds no estimate, so the figure plots the ground truth's heading and pitch
        run.heading = kpis.ground_truth_heading(run, self.scenario)
        run.pitch = np.array([body_attitude(q, 0.0).pitch for q in run.orientation])
        plant = self.plant.name if self.plant is not None else NOMINAL
        return kpis.evaluate(run, self.params, self.scenario, self.out, plant=plant, wall_s=self.wall, sim_s=self.scenario.duration,
                             extra={"steps_evaluated": len(run.t)}).table


def _progress_bar(duration: float) -> tqdm:
    """A bar on a terminal; in a log (CI) a line every 10 s."""
    return tqdm(total=round(duration, 2), unit="sim s", desc="  huhr run", file=sys.stdout,
                mininterval=1.0 if sys.stdout.isatty() else 10.0, bar_format="{l_bar}{bar}| {n:.1f}/{total:g} s [{elapsed}, {rate_fmt}]")


def run_stack(params: Params, scenario: Scenario, out: Path, namespace: str = "/huhr", record: bool = True,
              plant: Plant | None = None) -> dict[str, Any]:
    """Run the scenario on the multi-process stack, the bridge simulating ``plant`` (default: the
    nominal one); returns the KPI table (raises RunError)."""
    stack = _Stack(params, scenario, out, namespace, plant)
    try:
        stack.start(record)
        stack.loop()
    finally:
        stack.stop()
    stack.raise_if_failed()
    return stack.evaluate()


def expected_subscriptions(topics: Any, recording: bool) -> dict[str, int]:
    """The subscriptions ``huhr run``'s stack has on each topic: its nodes' (CONSUMERS), the
    supervisor's own (WATCHED) and the recorder's when it records."""
    return {t: CONSUMERS.get(t, 0) + (t in WATCHED) + int(recording) for t in topics}


def _pause(graph: Any, client: Any) -> int | None:
    """Pause the bridge; returns the sim time (ns) of the step it holds, from its reply ("paused at t = 7.48 s")."""
    future = client.call_async(Trigger.Request())
    if not (graph.spin_until(future.done, 10.0) and future.result().success):
        return None
    found = re.search(r"at t = (\S+) s", future.result().message)
    return round(float(found.group(1)) * 1e9) if found else None


def _quiesce(graph: Any, paused_at: int | None, data: dict[str, dict[int, Any]], recorder: Any, namespace: str,
             recorder_missed: int = 0) -> None:
    """With the bridge paused at step ``paused_at`` (ns): wait until the controllers have answered it (its
    thrust is in) and the recorder has taken every thrust message so far, so that an operator
    command sent now lands between two steps, in the run and in the bag (its log time is that step's
    sim time), and ``huhr replay`` can send it at the same point. ``recorder_missed``: thrust
    messages a restarted recorder cannot have (sent before it subscribed)."""
    last = paused_at if paused_at is not None else data["truth"].newest(0)
    graph.spin_until(lambda: data["thrust"].newest(-1) >= last, 5.0)
    if recorder is not None:
        graph.spin_until(lambda: recorder.count(f"{namespace}/thrust") >= len(data["thrust"]) - recorder_missed, 5.0)


def launch_args(params: Params, scenario: Scenario, out: Path, namespace: str) -> dict[str, Any]:
    """huhr run's values of the launch arguments (huhr_core.stack.ARGUMENTS): the simulated driver,
    sim time, and the bag ``OUT/bag``."""
    return {"namespace": namespace, "driver": "sim", "params_file": params.source, "driver_params": params.source,
            "scenario": scenario.source,
            "use_sim_time": True, "record": True, "bag": str(out / "bag")}


RUN_ONLY_BRIDGE_PARAMETERS = ("duration", "seed", "plant", "current", "wait_for_controller", "lockstep_timeout")
"""The bridge's parameters that huhr run sets beyond the launch file's (huhr_core.stack): its
supervisor starts the bridge at once (wait_for_controller 0), holds step 0 until every node is up
(lockstep_timeout) and resets it; it gives the scenario's duration, seed and current, and the plant."""


def bridge_params(args: Mapping[str, Any], scenario: Scenario, plant: Plant | None) -> dict[str, Any]:
    """The bridge's parameters in huhr run: the stack's (huhr_core.stack), then RUN_ONLY_BRIDGE_PARAMETERS."""
    return {
        **stack.parameters(stack.launched(BRIDGE.module), "sim", args),
        "duration": float(scenario.duration), "seed": scenario.seed,
        "plant": plant.source if plant is not None and not plant.nominal else "nominal",
        "current": [float(c) for c in scenario.current], "wait_for_controller": 0.0,
        "lockstep_timeout": STARTUP_LOCKSTEP_TIMEOUT,
    }


def recorder_params(args: Mapping[str, Any], attempt: int = 0) -> dict[str, Any]:
    """The recorder's parameters (huhr_core.stack): into the bag of ``args``, or ``<bag>.<attempt>`` when restarted."""
    suffix = f".{attempt}" if attempt else ""
    return stack.parameters(stack.launched(RECORDER_MODULE), "sim", {**args, "bag": f"{args['bag']}{suffix}"})


def _start_recorder(args: Mapping[str, Any], logs: Path, env: Mapping[str, str], attempt: int = 0) -> Any:
    suffix = f".{attempt}" if attempt else ""
    return NodeProcess(RECORDER_MODULE, logs / f"recorder{suffix}.log", args["namespace"], recorder_params(args, attempt), env)


class _Supervisor:
    """Kills what the scenario says to kill, restarts what died (huhr_bringup.restarts)."""

    def __init__(self, graph: Any, procs: dict[str, Any], data: dict[str, dict[int, Any]], diags: Mapping[str, Any],
                 recorder_diag: Any, out: Path, logs: Path, namespace: str, common: Mapping[str, Any],
                 env: Mapping[str, str], scenario: Scenario, args: Mapping[str, Any]) -> None:
        self.graph, self.procs, self.data, self.diags = graph, procs, data, diags
        self.args = args
        self.recorder_diag = recorder_diag
        self.out, self.logs, self.namespace, self.common, self.env = out, logs, namespace, common, env
        self.policy = RestartPolicy()
        self.scenario = scenario
        self.kills = [f for f in scenario.kills() if f.target in procs]
        self.killed: list[dict[str, Any]] = []
        self.down: dict[str, Event] = {}  # process -> its Event, until it is back
        self.old: list[Any] = []
        self._by_scenario: set[str] = set()
        self._set_params = None
        self._clock_clients: tuple[Any, Any] | None = None
        self._go_pub: Any = None
        self.last_yaw = scenario.desired_yaw
        """The operator's yaw in force: what a restarted cpg node resumes with."""
        self.recorder_missed = 0

    def check(self, now: float) -> None:
        """At the supervisor's newest step ``now`` (s): the scenario's kills due, a restart for each
        process found dead, and what is back."""
        self._kill_due(now)
        for name, p in list(self.procs.items()):
            if name == "sim_bridge" or p.running():
                continue
            if name not in RESTARTABLE:
                raise RunError(f"{name}: died with status {p.proc.returncode} at t = {now:.2f} s (see logs/{name}.log)")
            self._restart(name, p, now)  # also when it died again before it was back: that counts as another try
        for name, event in list(self.down.items()):
            back = self._back_at(name, event) if event.back_at is None else event.back_at
            if back is not None and event.back_at is None:
                self._mark_back(name, event, back)
            if back is not None and self._going_on(name, back):
                del self.down[name]
                if not self.down:
                    self.set_bridge(lockstep_timeout=NORMAL_LOCKSTEP_TIMEOUT, min_step_wall=0.0)

    def _kill_due(self, now: float) -> None:
        """SIGKILL to each process the scenario kills at or before ``now``, if it runs."""
        while self.kills and now >= self.kills[0].at:
            f = self.kills.pop(0)
            p = self.procs[f.target]
            if p.running():
                os.kill(p.proc.pid, signal.SIGKILL)
                p.proc.wait()
                self._by_scenario.add(f.target)
                self.killed.append({"process": f.target, "at": f.at, "sim_time": now})
                print(f"  huhr run: t = {now:.2f} s: killed {f.target} (SIGKILL), as the scenario says", flush=True)

    def _mark_back(self, name: str, event: Event, back: float) -> None:
        """A restart is back at step ``back`` (s): noted in its event; a resumed cpg node told it may go
        on, a restarted recorder's missed thrust messages counted."""
        event.back_at, event.wall_to_back_s = back, time.monotonic() - event.wall_died
        print(f"  huhr run: {name} is back at t = {back:.2f} s ({back - event.died_at:.2f} s of sim time, "
              f"{event.wall_to_back_s:.1f} s wall after it died)", flush=True)
        if name == "cpg":
            self._resume_go(back)
        if name == "recorder":  # what it counts it has; the rest it cannot have
            self.recorder_missed = len(self.data["thrust"]) - self.recorder_diag.count(f"{self.namespace}/thrust")

    def pending_kills(self) -> set[str]:
        """Processes the scenario killed that have not been restarted yet (the run ended first)."""
        return set(self._by_scenario)

    def _restart(self, name: str, p: Any, now: float) -> None:
        status = p.proc.returncode
        by_scenario = name in self._by_scenario
        self._by_scenario.discard(name)
        died_at = self._bridge_step(now)
        event = self.policy.crashed(name, status, died_at, killed_by_scenario=by_scenario)
        if event is None:
            raise RunError(f"{name}: died with status {status} at t = {died_at:.2f} s, after {self.policy.max_restarts} restarts "
                           f"(see logs/{name}*.log)")
        event.wall_died = time.monotonic()
        print(f"  huhr run: t = {died_at:.2f} s: {name} died with status {status}; restart {event.attempt} of "
              f"{self.policy.max_restarts} in {event.delay_s:g} s", flush=True)
        # Paced for the recorder too, though it is not in the loop: at full speed, a slow restart on a
        # loaded machine misses seconds of sim time, up to the whole rest of the run.
        self.set_bridge(lockstep_timeout=FAULT_STEP_WALL, min_step_wall=FAULT_STEP_WALL)
        p.stop()
        self.old.append(p)
        self.graph.spin_for(event.delay_s)
        self.procs[name] = self._start_again(name, event.attempt)
        self.down[name] = event

    def _start_again(self, name: str, attempt: int) -> Any:
        """The ``attempt``-th restart of a process: the recorder into ``OUT/bag.<attempt>``; a controller
        node with its log ``logs/<name>.<attempt>.log``, the cpg node and the mode switcher resuming
        from their last outputs."""
        if name == "recorder":
            recorder = _start_recorder(self.args, self.logs, self.env, attempt)
            self.recorder_diag.latest = {}
            return recorder
        params = controller_params(self.common)
        resume_file = {"cpg": self._resume_file, "mode_switcher": self._mode_file}.get(name, lambda _a: None)(attempt)
        if resume_file is not None:
            params["resume_from"] = resume_file
        if name == "cpg" and resume_file is not None:  # hold the resumed targets until every consumer is back on
            params.update(self._resume_wait(), resume_go=True)
            self._resume_go(None)
        self.diags[name].latest = {}
        return controller_process(name, self.logs / f"{name}.{attempt}.log", self.namespace, params, self.env)

    def _going_on(self, name: str, back: float) -> bool:
        """Whether a node that is back has left its restart behaviour, so that the bridge may run at full
        speed again: a resumed cpg holds its targets (velocity 0) until its consumers have subscribed
        (``resume_wait_*``), and the bridge stays paced meanwhile, so that the hold lasts few steps."""
        if name != "cpg":
            return True
        back_ns = round(back * 1e9)
        targets = self.data["targets_full"]
        return any(np.any(targets[s]["velocity"] != 0.0) for s in targets.valid_after(back_ns))

    def _resume_go(self, back: float | None) -> None:
        """``cpg/resume_go`` (std_msgs/Int64, latched): the stamp of the resumed cpg node's held step
        that the supervisor has received whole, ``back``, after which the node's hold may end
        (huhr_cpg.cpg_node: it holds until then, so that the first step of the run's record after
        the restart is a held one). None: only make the publisher, so that the node matches it
        while it starts."""
        if self._go_pub is None:  # the cpg node's RESUME_GO_QOS
            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self._go_pub = self.graph.node.create_publisher(Int64, f"{self.namespace}/cpg/resume_go", qos)
        if back is not None:
            self._go_pub.publish(Int64(data=round(back * 1e9)))

    def _resume_wait(self) -> dict[str, int]:
        """The subscriptions a restarted cpg node waits for: the stack's consumers of its outputs, the
        supervisor's own, and the recorder's while it runs. (Not the graph's count: a node killed
        earlier stays in it until its DDS lease runs out.)"""
        recording = "recorder" in self.procs and self.procs["recorder"].running()
        return {f"resume_wait_{t}": n for t, n in expected_subscriptions(("hip_targets", "cpg_state"), recording).items()}

    def _resume_file(self, attempt: int) -> str | None:
        """The last cpg_state and hip_targets of one stamp, and the operator's yaw in force, for the
        cpg node (huhr_core.resume); None when it died before its first output (it starts afresh)."""
        full, targets = self.data["cpg_full"], self.data["targets_full"]
        both = sorted(set(full.raw_stamps()) & set(targets.raw_stamps()), reverse=True)
        stamp = next((s for s in both if s in full and s in targets), None)  # the newest valid in both
        if stamp is None:
            print("  huhr run: the cpg node died before its first output: it starts afresh", flush=True)
            return None
        path = self.logs / f"cpg_resume.{attempt}.yaml"
        resume.write(path, stamp, self.last_yaw, {**full[stamp], **targets[stamp]})
        return str(path)

    def _mode_file(self, attempt: int) -> str | None:
        """The last gait_mode, for the mode switcher (huhr_core.resume.write_mode); None before its first."""
        full = self.data["mode_full"]
        stamp = full.newest(-1)
        if stamp < 0:
            return None
        m = full[stamp]
        path = self.logs / f"mode_resume.{attempt}.yaml"
        resume.write_mode(path, stamp, int(m["mode"]), int(m["wall_index"]), m["leg_wall_pitch"])
        return str(path)

    def _bridge_step(self, seen: float) -> float:
        """The sim time (s) of the step the bridge is on, asked once a process is found dead: every
        output the dead process published is stamped at or before it (it can only have answered
        the steps up to there), and every output of its restart after it (that subscribes later,
        to volatile topics). ``seen``, the newest ground truth the supervisor has taken, may lag
        behind it, and what the dead process published in between would pass for its restart's.
        From the bridge's answer to ``pause``; it is resumed at once, unless it was paused already
        (for an operator command: the main loop sends that and resumes)."""
        if self._clock_clients is None:
            self._clock_clients = tuple(self.graph.node.create_client(Trigger, f"{self.namespace}/{s}") for s in ("pause", "resume"))
        pause_client, resume_client = self._clock_clients
        future = pause_client.call_async(Trigger.Request())
        if not (self.graph.spin_until(future.done, 10.0) and future.result().success):
            raise RunError(f"sim_bridge: no answer to pause within 10 s (the supervisor's last step: t = {seen:.2f} s)")
        reply = future.result().message
        if not reply.startswith("already") and not _call(self.graph, resume_client):
            raise RunError(f"sim_bridge: no answer to resume within 10 s ({reply})")
        found = re.search(r"at t = (\S+) s", reply)
        if found is None:
            raise RunError(f"sim_bridge: its answer to pause, {reply!r}, does not say the step it holds")
        return float(found.group(1))

    def _back_at(self, name: str, event: Any) -> float | None:
        died_ns = round(event.died_at * 1e9)
        if name in RESTART_MARKS:
            later = self.data[RESTART_MARKS[name]].valid_after(died_ns)
            # whole: every topic of the step as well, so that the restarted node's first step in the
            # run's record is the one it is back at
            whole = [s for s in later if all(s in self.data[k] for k in STEP_TOPICS)]
            return min(whole) / 1e9 if whole else None
        if name == "recorder":
            # Back once it says (1 Hz diagnostics) it has recorded thrust. Not when its subscription shows in
            # the graph: the allocator matches it later, and at full speed on a loaded machine the bridge
            # runs seconds of sim time in between, none of it recorded.
            back = self.recorder_diag.count(f"{self.namespace}/thrust") > 0
        else:
            back = bool(self.diags[name].latest) and self.diags[name].count("steps") > 0
        return self.data["truth"].newest(0) / 1e9 if back else None

    def set_bridge(self, **values: float) -> None:
        """Set parameters of the bridge (lockstep_timeout, min_step_wall, pause_at)."""
        if self._set_params is None:
            self._set_params = self.graph.node.create_client(SetParameters, f"{self.namespace}/sim_bridge/set_parameters")
        request = SetParameters.Request(parameters=[
            Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=float(value)))
            for name, value in values.items()])
        if not self._set_params.wait_for_service(timeout_sec=10.0):
            raise RunError("sim_bridge: its set_parameters service is not there")
        future = self._set_params.call_async(request)
        if not (self.graph.spin_until(future.done, 10.0) and all(r.successful for r in future.result().results)):
            raise RunError(f"sim_bridge: could not set {values}")

    def write(self) -> None:
        """OUT/faults.json, when something was killed or restarted."""
        if self.killed or self.policy.events:
            doc = {"killed": self.killed, "restarts": self.policy.as_json(),
                   "still_down": sorted(self.down)}
            (self.out / "faults.json").write_text(json.dumps(doc, indent=2) + "\n")
        for p in self.old:
            p.stop()


def _dead(procs: dict[str, Any]) -> bool:
    return any(not p.running() for p in procs.values())


def _raise_if_dead(procs: dict[str, Any]) -> None:
    for name, p in procs.items():
        if not p.running():
            raise RunError(f"{name}: died with status {p.proc.returncode} (see logs/{name}.log)")


def _call(graph: Any, client: Any) -> bool:
    """Call a Trigger service; whether it answered with success within 10 s."""
    future = client.call_async(Trigger.Request())
    return graph.spin_until(future.done, 10.0) and bool(future.result().success)


if __name__ == "__main__":
    sys.exit("use: huhr run --scenario NAME --out DIR")
