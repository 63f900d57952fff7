"""The bare rclpy processes of ``huhr bench``: ping-pong (the DDS floor of a hop), the stack's
graph with null nodes (the DDS floor of the whole step) and a message blaster (the recorder's load).

    python -m huhr_bench.peer pong --topic /bench_x
    python -m huhr_bench.peer ping --topic /bench_x --count 2000 --out ping.json
    python -m huhr_bench.peer null --spec graph.json --node cpg        # one per node of the spec
    python -m huhr_bench.peer drive --spec graph.json --watched gait_mode,thrust --out drive.json
    python -m huhr_bench.peer blast --prefix /bench_rec --rates 2000,10000 --seconds 2 --out blast.json

``pong`` echoes every ``sensor_msgs/Imu`` it gets on ``TOPIC/ping`` back on ``TOPIC/pong``
unchanged. ``ping`` sends one message, waits for its echo, and repeats ``count`` times (after
``warmup`` unmeasured rounds); the one-way latency of a round is half its round trip, measured
with ``time.perf_counter_ns`` in the pinging process only (no clock is shared). The message is
an Imu, like the bridge's sensor topics, on the QoS of every HUHR topic (reliable, volatile,
keep last 10), spun by the executor the HUHR nodes use (huhr_ros.executors). Nothing of HUHR
runs here: this is what DDS and rclpy cost per hop on the machine.

``blast`` publishes, for each rate in turn (aggregate messages per second), the eleven messages
of one lockstep step of the stack (``STEP_TOPICS``: /clock, the sensors, the evaluation topics,
the controller topics, with their types and sizes) on topics ``PREFIX/pN/<name>``, paced on the
wall clock, for ``seconds``; it first waits until each of its publishers has a subscriber (the
recorder). It writes what it sent, per phase, to ``--out``.

``null`` and ``drive`` are the stack's graph with nothing computed (the floor of items 4 and 5).
``graph_spec`` reads the graph off the four controller nodes themselves, built in one process
(huhr_eval.replay_inprocess.start_nodes): each node's subscriptions (topic, type, raw or
not, QoS: /clock twice, the time source's and the watchdog's), the inputs its step joins and the
outputs it publishes. A ``null`` process per node makes the same subscriptions and, once every
joined input of a stamp is in, publishes its outputs stamped so (the ``step_messages`` of those
topics, in the node's order); it has no /diagnostics, timers or parameters, and computes nothing.
``drive`` stands in for the bridge and for ``huhr run``'s supervisor (one process): each step it
publishes /clock and the bridge's six topics (``BRIDGE_TOPICS``, ``step_messages``), takes the
supervisor's topics raw (huhr_bringup.run.WATCHED), and waits for hip_efforts and thrust of the
stamp. First ``--paced`` steps one control period apart on the wall clock (realtime: sensor to
command latency, from the publish of imu as the bridge's ``latency_log``), then ``--steps``
back to back (lockstep: the real-time factor with no physics and no compute).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import rclpy
from nav_msgs.msg import Odometry
from rclpy.executors import ExternalShutdownException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState, Range

from huhr_bag.msgtools import message_class
from huhr_core.depth import DEPTH_FRAME
from huhr_core.graph import BRIDGE, CONTROLLER_OUTPUTS, TOPIC_TYPES, controller_outputs
from huhr_core.params import load_params
from huhr_msgs.msg import CpgState, GaitMode, HipEfforts, HipTargets, LegContacts, ThrusterCommand
from huhr_ros import qos
from huhr_ros.executors import EXECUTORS, make_executor, spin
from huhr_ros.msgs import NS_PER_S, cdr_stamp_ns, set_stamp, stamp_ns

PHASE_GAP_S = 1.0
"""Wall seconds between two blast phases (the recorder drains)."""
SETTLE_S = 0.3
"""Wall seconds spun after a handshake, for the stray answers to its probes."""
PENDING_MAX = 100
"""Stamps a null node keeps waiting on at once (older ones never complete)."""
BRIDGE_TOPICS = BRIDGE.outputs
"""What the bridge publishes each step, in its order (huhr_sim_bridge.bridge_node._publish_sensors)."""
COMMANDS = BRIDGE.inputs
"""What the bridge waits for in lockstep."""
STEP_TOPICS = (*BRIDGE.outputs, *CONTROLLER_OUTPUTS)
"""What goes out in one lockstep step of the stack: the bridge's topics, then the controllers'."""


class PeerError(Exception):
    """A peer that does not answer in time (one line on stderr, exit 1)."""


def _fail(exc: PeerError) -> int:
    print(f"bench_peer: {exc}", file=sys.stderr)
    return 1


def _ignore(data: Any) -> None:
    """The callback of a subscription that is there for the graph's sake only."""


def _close(executor: Any, node: Any) -> None:
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()


def _spin_for(executor: Any, seconds: float) -> None:
    settle = time.monotonic() + seconds
    while time.monotonic() < settle:
        executor.spin_once(timeout_sec=0.05)


def _spin_until_shutdown(node: Any, executor_kind: str | None) -> int:
    """Spin ``node`` on the HUHR executor until SIGINT or shutdown, then tear it down; exit code 0."""
    executor = make_executor(executor_kind)
    executor.add_node(node)
    try:
        spin(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        _close(executor, node)
    return 0


# --- ping-pong ---------------------------------------------------------------------------------

def pong(topic: str, executor_kind: str | None) -> int:
    """Echo TOPIC/ping on TOPIC/pong until shut down."""
    rclpy.init()
    node = rclpy.create_node("bench_pong")
    pub = node.create_publisher(Imu, f"{topic}/pong", qos.CONTROL)
    node.create_subscription(Imu, f"{topic}/ping", pub.publish, qos.CONTROL)
    return _spin_until_shutdown(node, executor_kind)


def _first_echo(executor: Any, pub: Any, sub: Any, msg: Any, got: list[int], deadline: float) -> None:
    """Wait until both sides are matched, then send until the first echo comes back (the peer's
    side of the matching can lag ours), and let the stray echoes of the probes in."""
    while (pub.get_subscription_count() == 0 or sub.get_publisher_count() == 0) and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    while not got and time.monotonic() < deadline:
        pub.publish(msg)
        executor.spin_once(timeout_sec=0.1)
    _spin_for(executor, SETTLE_S)


def _round_trips(executor: Any, pub: Any, msg: Any, got: list[int], warmup: int, count: int, deadline: float, late: str) -> list[float]:
    """``warmup + count`` rounds of one message and its echo; the one-way latencies (µs) of the
    last ``count``. PeerError ``late`` when an echo does not come before ``deadline``."""
    one_way: list[float] = []
    for i in range(warmup + count):
        got.clear()
        msg.header.stamp.nanosec = i
        t0 = time.perf_counter_ns()
        pub.publish(msg)
        while not got:
            if time.monotonic() > deadline:
                raise PeerError(late)
            executor.spin_once(timeout_sec=1.0)
        if i >= warmup:
            one_way.append((got[0] - t0) / 2e3)
    return one_way


def ping(topic: str, count: int, warmup: int, out: Path, executor_kind: str | None, timeout_s: float = 60.0) -> int:
    """Ping ``count`` times after ``warmup`` rounds; write the one-way latencies (µs) to ``out``.
    Exit 1 when the peer does not answer within ``timeout_s``."""
    rclpy.init()
    node = rclpy.create_node("bench_ping")
    got: list[int] = []
    pub = node.create_publisher(Imu, f"{topic}/ping", qos.CONTROL)
    sub = node.create_subscription(Imu, f"{topic}/pong", lambda m: got.append(time.perf_counter_ns()), qos.CONTROL)
    executor = make_executor(executor_kind)
    executor.add_node(node)
    msg = Imu()
    msg.header.frame_id = "base_link"
    deadline = time.monotonic() + timeout_s
    try:
        _first_echo(executor, pub, sub, msg, got, deadline)
        one_way = _round_trips(executor, pub, msg, got, warmup, count, deadline, f"no echo on {topic}/pong within {timeout_s:g} s")
    except PeerError as exc:
        return _fail(exc)
    finally:
        _close(executor, node)
    out.write_text(json.dumps({"one_way_us": one_way, "executor": type(executor).__name__, "topic": topic}) + "\n")
    return 0


# --- the step's messages -----------------------------------------------------------------------

def _type_name(cls: type) -> str:
    return f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"


def _placeholders() -> list[Any]:
    """One message of each type that goes out in a step, with the array sizes and frame names the
    bridge and the nodes give it (values are placeholders; the sizes are what count)."""
    joints = JointState(name=[f"hip_{i}" for i in range(1, 7)], position=[0.5] * 6, velocity=[0.1] * 6, effort=[0.2] * 6)
    joints.header.frame_id = ""
    imu = Imu()
    imu.header.frame_id = "base_link"
    rng = Range(radiation_type=Range.ULTRASOUND, min_range=0.0, max_range=5.0, range=2.0)
    rng.header.frame_id = "range_sensor"
    depth = FluidPressure(fluid_pressure=1.2e5, variance=400.0)
    depth.header.frame_id = DEPTH_FRAME
    odom = Odometry(child_frame_id="base_link")
    odom.header.frame_id = "world"
    contacts = LegContacts(in_contact=[True] * 6, normal_force=[1.0] * 6, tangential_force=[0.1] * 6, slip_speed=[0.0] * 6)
    contacts.header.frame_id = "base_link"
    mode = GaitMode(leg_wall_pitch=[0.0] * 6)
    cpg = CpgState(u=[0.1] * 6, v=[0.2] * 6, phase=[0.3] * 6, stance=[True] * 6, cycle=[1] * 6)
    targets = HipTargets(position=[1.0] * 6, velocity=[0.5] * 6, support_angle=[0.3] * 6, swing_angle=[0.3] * 6,
                         wall_pitch=[0.0] * 6, delta_theta=[0.0] * 6)
    efforts = HipEfforts(effort=[0.5] * 6)
    thrust = ThrusterCommand(thrust=[1.0] * 8, saturated=[False] * 8)
    thrust.header.frame_id = "base_link"
    return [Clock(), imu, joints, rng, depth, odom, contacts, mode, cpg, targets, efforts, thrust]


def step_messages() -> list[tuple[str, Any]]:
    """(name, message) of one lockstep step of the stack, in the order of STEP_TOPICS: each
    topic's last name (``clock``, ``ground_truth``) and a fresh placeholder of its type."""
    by_type = {_type_name(type(msg)): msg for msg in _placeholders()}
    return [(topic.rsplit("/", 1)[-1], by_type[TOPIC_TYPES[topic]]) for topic in STEP_TOPICS]


def _step_message(topic: str) -> Any:
    """The ``step_messages`` message of a topic (by its last name: /clock, /huhr/sim/ground_truth, imu)."""
    return dict(step_messages())[topic.rsplit("/", 1)[-1]]


# --- the recorder's load -----------------------------------------------------------------------

def blast_topics(prefix: str, phases: int) -> list[list[str]]:
    """The topic names of each phase of ``blast``."""
    return [[f"{prefix}/p{i}/{name}" for name, _ in step_messages()] for i in range(phases)]


def _await_subscribers(phases: list[list[Any]], prefix: str, timeout_s: float) -> None:
    """Wait until every publisher has a subscriber (PeerError after ``timeout_s``), then for the
    subscriber's side of the matching."""
    deadline = time.monotonic() + timeout_s
    while not all(p.get_subscription_count() > 0 for pubs in phases for p in pubs):
        if time.monotonic() > deadline:
            raise PeerError(f"no subscriber on every {prefix}/... topic within {timeout_s:g} s")
        time.sleep(0.05)
    time.sleep(0.5)


def _blast_phase(pubs: list[Any], mix: list[tuple[str, Any]], rate: float, seconds: float, step_bytes: int) -> dict[str, Any]:
    """Publish the step mix on ``pubs`` at ``rate`` msg/s for ``seconds``, paced on the wall clock; what it sent."""
    pairs = [(p, m) for p, (_, m) in zip(pubs, mix)]
    steps = max(1, round(rate * seconds / len(mix)))
    period = len(mix) / rate
    t0 = time.perf_counter()
    for k in range(steps):
        for p, m in pairs:
            p.publish(m)
        wait = t0 + (k + 1) * period - time.perf_counter()
        if wait > 0:
            time.sleep(wait)
    wall = time.perf_counter() - t0
    return {"target_msg_per_s": rate, "sent": steps * len(mix), "sent_per_topic": steps, "seconds": wall,
            "msg_per_s": steps * len(mix) / wall, "bytes": steps * step_bytes}


def blast(prefix: str, rates: list[float], seconds: float, out: Path, timeout_s: float = 60.0) -> int:
    """Publish the step mix at each aggregate rate (msg/s) for ``seconds``; write a report of each phase.
    Exit 1 when a publisher finds no subscriber within ``timeout_s``."""
    rclpy.init()
    node = rclpy.create_node("bench_blast")
    mix = step_messages()
    step_bytes = sum(len(serialize_message(m)) for _, m in mix)
    phases = [[node.create_publisher(type(m), t, qos.CONTROL) for t, (_, m) in zip(topics, mix)]
              for topics in blast_topics(prefix, len(rates))]
    report: list[dict[str, Any]] = []
    try:
        _await_subscribers(phases, prefix, timeout_s)
        for rate, pubs in zip(rates, phases):
            report.append(_blast_phase(pubs, mix, rate, seconds, step_bytes))
            time.sleep(PHASE_GAP_S)
    except PeerError as exc:
        return _fail(exc)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    out.write_text(json.dumps({"step_bytes": step_bytes, "messages_per_step": len(mix), "phases": report}) + "\n")
    return 0


# --- the null graph ----------------------------------------------------------------------------

def _qos_of(doc: dict[str, Any]) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy[doc["history"]], depth=int(doc["depth"]),
                      reliability=ReliabilityPolicy[doc["reliability"]], durability=DurabilityPolicy[doc["durability"]])


def graph_spec(nodes: dict[str, Any], namespace: str) -> dict[str, Any]:
    """The graph of the started controller ``nodes`` (name -> ControllerNode), as ``null`` takes it."""
    spec: dict[str, Any] = {"namespace": namespace, "nodes": {}}
    for name, node in nodes.items():
        subs = [{"topic": sub.topic_name, "type": _type_name(sub.msg_type), "raw": bool(sub.raw),
                 "qos": {k: getattr(sub.qos_profile, k).name for k in ("history", "reliability", "durability")}
                 | {"depth": sub.qos_profile.depth}} for sub in node.subscriptions]
        pubs = {pub.topic_name: pub for pub in node.publishers}
        outputs = [{"topic": f"{namespace}/{t}", "type": _type_name(pubs[f"{namespace}/{t}"].msg_type)} for t in controller_outputs()[name]]
        join = [f"{namespace}/{t}" for t in (node.join.primary, *node.join.others)]
        spec["nodes"][name] = {"subs": subs, "join": join, "outputs": outputs}
    return spec


def null(spec_file: Path, name: str, executor_kind: str | None) -> int:
    """Node ``name`` of the spec with nothing computed, until shut down."""
    me = json.loads(spec_file.read_text())["nodes"][name]
    rclpy.init()
    node = rclpy.create_node(f"null_{name}")
    pubs = []
    for out in me["outputs"]:
        msg = _step_message(out["topic"])
        pubs.append((node.create_publisher(type(msg), out["topic"], qos.CONTROL), msg))
    join = frozenset(me["join"])
    pending: dict[int, set[str]] = {}

    def joined(topic: str) -> Callable[[Any], None]:
        def on(msg: Any) -> None:
            t = stamp_ns(msg.header.stamp)
            got = pending.setdefault(t, set())
            got.add(topic)
            if got >= join:
                del pending[t]
                for pub, out in pubs:
                    pub.publish(set_stamp(out, t))
            while len(pending) > PENDING_MAX:  # a stamp that never completes
                del pending[min(pending)]
        return on

    for sub in me["subs"]:
        topic, cls, profile = sub["topic"], message_class(sub["type"]), _qos_of(sub["qos"])
        callback = joined(topic) if topic in join and not sub["raw"] else _ignore
        node.create_subscription(cls, topic, callback, profile, raw=sub["raw"])
    return _spin_until_shutdown(node, executor_kind)


class _Driver:
    """The node of ``drive``: it publishes each step's /clock and bridge topics, takes the
    commands and the supervisor's topics raw, and notes when each command of a stamp arrives."""

    def __init__(self, spec: dict[str, Any], watched: list[str], executor_kind: str | None, timeout_s: float) -> None:
        ns = spec["namespace"]
        self.timeout_s = timeout_s
        self.node = rclpy.create_node("null_bridge")
        full = {t: t if t.startswith("/") else f"{ns}/{t}" for t in (*BRIDGE_TOPICS, *COMMANDS, *watched)}
        self.consumers = [sum(s["topic"] == full[t] for n in spec["nodes"].values() for s in n["subs"]) for t in BRIDGE_TOPICS]
        """The subscriptions of the spec on each of BRIDGE_TOPICS."""
        self.pubs: list[tuple[Any, Any, bool]] = []
        for t in BRIDGE_TOPICS:
            msg = _step_message(t)
            self.pubs.append((self.node.create_publisher(type(msg), full[t], qos.CONTROL), msg, t == "/clock"))
        self.arrived: dict[str, dict[int, int]] = {t: {} for t in COMMANDS}
        """Command -> stamp -> perf counter (ns) at its receipt."""
        self.subs = [self.node.create_subscription(type(_step_message(t)), full[t], self._keep(t) if t in COMMANDS else _ignore,
                                                   qos.CONTROL, raw=True) for t in dict.fromkeys((*COMMANDS, *watched))]
        self.executor = make_executor(executor_kind)
        self.executor.add_node(self.node)

    def _keep(self, topic: str) -> Callable[[bytes], None]:
        arrived = self.arrived[topic]

        def on(data: bytes) -> None:
            stamp = cdr_stamp_ns(data)
            if stamp is not None:
                arrived[stamp] = time.perf_counter_ns()
        return on

    def _matched(self) -> bool:
        return (all(p.get_subscription_count() >= n for (p, _, _), n in zip(self.pubs, self.consumers))
                and all(s.get_publisher_count() > 0 for s in self.subs))

    def connect(self, period_ns: int) -> int:
        """Wait until the graph is matched and its commands come (PeerError after ``timeout_s``);
        returns the step after the last probe."""
        deadline = time.monotonic() + self.timeout_s
        while not self._matched():
            if time.monotonic() > deadline:
                raise PeerError(f"the null graph did not connect within {self.timeout_s:g} s")
            self.executor.spin_once(timeout_sec=0.05)
        k = 1
        while not all(self.arrived[c] for c in COMMANDS):  # the nodes' side of the matching can lag ours
            self.send(k * period_ns)
            k += 1
            self.executor.spin_once(timeout_sec=0.1)
            if time.monotonic() > deadline:
                raise PeerError(f"no commands from the null graph within {self.timeout_s:g} s")
        _spin_for(self.executor, SETTLE_S)
        return k

    def send(self, t: int) -> int:
        """Step t's messages; returns the perf counter at the publish of imu (the bridge's latency start)."""
        t0 = 0
        for pub, msg, is_clock in self.pubs:
            if is_clock:
                msg.clock.sec, msg.clock.nanosec = divmod(t, NS_PER_S)
            else:
                set_stamp(msg, t)
                t0 = t0 or time.perf_counter_ns()
            pub.publish(msg)
        return t0

    def step(self, t: int) -> int:
        """Send step t and wait for both of its commands (PeerError after ``timeout_s``); returns
        the perf counter at the publish of imu."""
        t0 = self.send(t)
        give_up = time.monotonic() + self.timeout_s
        while not all(t in self.arrived[c] for c in COMMANDS):
            if time.monotonic() > give_up:
                raise PeerError(f"no commands for t = {t / 1e9:.3f} s within {self.timeout_s:g} s")
            self.executor.spin_once(timeout_sec=1.0)
        return t0

    def paced(self, start: int, count: int, period_s: float) -> list[float]:
        """``count`` steps from step ``start``, one period apart on the wall clock; the latency of
        each (µs), from the publish of imu to the receipt of the later command."""
        period_ns = round(period_s * NS_PER_S)
        latency: list[float] = []
        next_at = time.perf_counter()
        for i in range(count):
            t = (start + i) * period_ns
            t0 = self.step(t)
            latency.append((max(self.arrived[c][t] for c in COMMANDS) - t0) / 1e3)
            next_at += period_s
            pause = next_at - time.perf_counter()
            if pause > 0:
                time.sleep(pause)
        return latency

    def back_to_back(self, start: int, count: int, period_s: float) -> float:
        """``count`` steps from step ``start``, each sent once the last one's commands are in; their wall seconds."""
        period_ns = round(period_s * NS_PER_S)
        w0 = time.perf_counter()
        for i in range(count):
            self.step((start + i) * period_ns)
        return time.perf_counter() - w0

    def close(self) -> None:
        _close(self.executor, self.node)


def drive(spec_file: Path, watched: list[str], period_s: float, paced: int, steps: int, out: Path, executor_kind: str | None,
          timeout_s: float = 60.0) -> int:
    """The bridge and supervisor of the null graph (module docstring); writes the latencies (µs) of
    the paced steps and the wall seconds of the back-to-back ones to ``out``. Exit 1 when the
    graph does not connect, or a step's commands do not come, within ``timeout_s``."""
    spec = json.loads(spec_file.read_text())
    rclpy.init()
    driver = _Driver(spec, watched, executor_kind, timeout_s)
    try:
        start = driver.connect(round(period_s * NS_PER_S)) + 10
        latency = driver.paced(start, paced, period_s)
        wall = driver.back_to_back(start + paced + 10, steps, period_s)
    except PeerError as exc:
        return _fail(exc)
    finally:
        driver.close()
    out.write_text(json.dumps({"latency_us": latency, "steps": steps, "wall_s": wall, "period_s": period_s,
                               "executor": type(driver.executor).__name__}) + "\n")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m huhr_bench.peer", description=__doc__.splitlines()[0])
    parser.add_argument("role", choices=("ping", "pong", "blast", "null", "drive"))
    parser.add_argument("--topic", default="/huhr_bench")
    parser.add_argument("--count", type=int, default=2000)
    parser.add_argument("--warmup", type=int, default=100)
    parser.add_argument("--out", type=Path, default=Path("bench_peer.json"))
    parser.add_argument("--executor", choices=EXECUTORS, default=None, help="default: $HUHR_EXECUTOR, else events")
    parser.add_argument("--prefix", default="/huhr_bench_rec")
    parser.add_argument("--rates", default="2000,10000", help="blast: aggregate msg/s of each phase, comma-separated")
    parser.add_argument("--seconds", type=float, default=2.0, help="blast: wall seconds per phase")
    parser.add_argument("--spec", type=Path, default=None, help="null, drive: the graph (graph_spec, JSON)")
    parser.add_argument("--node", default="", help="null: which node of the spec")
    parser.add_argument("--watched", default="", help="drive: the supervisor's topics, comma-separated (relative names)")
    parser.add_argument("--period", type=float, default=None,
                        help="drive: the control period, s (default: control.period of the parameter file)")
    parser.add_argument("--paced", type=int, default=500, help="drive: steps one period apart (latency)")
    parser.add_argument("--steps", type=int, default=2000, help="drive: steps back to back (real-time factor)")
    args = parser.parse_args(argv)
    if args.role in ("null", "drive") and args.spec is None:
        parser.error(f"{args.role} needs --spec")
    if args.role == "null":
        return null(args.spec, args.node, args.executor)
    if args.role == "drive":
        period = load_params().control.period if args.period is None else args.period
        return drive(args.spec, [t for t in args.watched.split(",") if t], period, args.paced, args.steps, args.out, args.executor)
    if args.role == "pong":
        return pong(args.topic, args.executor)
    if args.role == "ping":
        return ping(args.topic, args.count, args.warmup, args.out, args.executor)
    return blast(args.prefix, [float(r) for r in args.rates.split(",")], args.seconds, args.out)


if __name__ == "__main__":
    sys.exit(main())
