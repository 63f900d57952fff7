"""Operator tools for a running robot, where there is no ``ros2`` command (PyPI ROS 2 wheels).

    huhr yaw 0.4                      # desired heading in the plane the robot stands on, rad
    huhr echo imu --count 1           # a topic's messages (relative names are under --namespace)
    huhr topics                       # every topic: type, publishers, subscribers, rates

``huhr yaw RAD`` publishes one std_msgs/Float64 on ``<namespace>/desired_yaw`` (reliable,
volatile: the cpg node's QoS) once a subscriber is matched, waits until every matched subscriber
has acknowledged it, prints who got it, and exits 0. A non-finite value is refused (exit 2);
with no subscriber within ``--timeout`` it exits 2 too. On a real Jazzy install the same is
``ros2 topic pub --once /huhr/desired_yaw std_msgs/msg/Float64 "{data: 0.4}"``.

``huhr echo TOPIC`` finds the topic's type in the graph, subscribes with its publishers' QoS and
prints each message as YAML (as ``ros2 topic echo``), ``---`` between messages; ``--count N``
exits after N.

``huhr topics`` lists the visible topics with type, publisher and subscriber counts (its own
endpoints not counted) and two rates (``rates``): ``rate``, messages per wall second, and
``stamped``, messages per second of the messages' own stamps (sim time under the sim: the control
rate however fast a lockstep run goes). It subscribes to every topic (serialized, so decoding
costs nothing; volatile, so a latched history does not count), also to one that shows up while it
listens, and measures each over ``--window`` wall seconds from its first message, counted from
that message to the last in the window: neither depends on when the tool matched the publishers.
A topic with no message for a whole window after the tool subscribed shows ``-``.

They use the environment's ROS domain (``ROS_DOMAIN_ID``) and discovery settings as they are.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from typing import Any, NamedTuple

from huhr_core.errors import HuhrError

DEFAULT_NAMESPACE = "/huhr"
DISCOVERY_S = (2.0, 10.0)
"""``huhr topics``: at least, at most this long (s) to let the graph fill before measuring."""
SETTLED_S = 1.0
"""``huhr topics``: the graph is taken as complete once unchanged for this long (after the minimum)."""
DRAIN_S = 0.5
"""``huhr topics``: at most this long after a topic's window to take the messages received in it
(one that falls silent at its end has no later message to show that all are in)."""
NAMES_S = 2.0
"""``huhr yaw``: at most this long to learn the names of the nodes that got the command."""


class OperatorError(HuhrError):
    """A refused value, or a topic or subscriber that is not there."""


def resolve_topic(name: str, namespace: str) -> str:
    """An absolute topic name: ``name`` if it starts with '/', else under ``namespace``."""
    if not name or any(c.isspace() for c in name):
        raise OperatorError(f"{name!r} is not a topic name")
    if name.startswith("/"):
        return name.rstrip("/") or "/"
    return f"{namespace.rstrip('/')}/{name}"


def _qos_for(node: Any, topic: str, depth: int = 10) -> Any:
    """Reliable and volatile unless some publisher of ``topic`` offers less (best effort) or more
    (transient local, all of them): what ``ros2 topic echo`` picks."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    infos = node.get_publishers_info_by_topic(topic)
    reliable = all(i.qos_profile.reliability != ReliabilityPolicy.BEST_EFFORT for i in infos)
    latched = bool(infos) and all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def _endpoint_names(infos: Any) -> list[str]:
    return sorted({f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in infos})


def _graph(name: str) -> Any:
    from huhr_ros.processes import Graph

    return Graph(f"{name}_{int(time.time() * 1000) % 100000}")


# --- huhr yaw ------------------------------------------------------------------------------------

def send_yaw(value: float, namespace: str = DEFAULT_NAMESPACE, timeout: float = 10.0) -> int:
    """Publish one desired yaw once a subscriber is matched; returns 0 (raises OperatorError).

    ``timeout`` is one deadline for the match and the acknowledgement together, so the command
    ends within it (plus at most NAMES_S to name the subscribers), however the time is split."""
    from rclpy.duration import Duration
    from std_msgs.msg import Float64

    from huhr_core.angles import wrap_to_pi
    from huhr_ros import qos

    if not math.isfinite(value):
        raise OperatorError(f"desired yaw {value!r} is not finite: refused (the cpg node would reject it too)")
    topic = resolve_topic("desired_yaw", namespace)
    deadline = time.monotonic() + timeout
    graph = _graph("huhr_yaw")
    try:
        pub = graph.node.create_publisher(Float64, topic, qos.OPERATOR)
        if not graph.spin_until(lambda: pub.get_subscription_count() > 0, max(deadline - time.monotonic(), 0.0)):
            raise OperatorError(f"no subscriber on {topic} within {timeout:g} s: is the robot running, in this ROS domain "
                                "(ROS_DOMAIN_ID) and namespace (--namespace)?")
        pub.publish(Float64(data=float(value)))
        acked = pub.wait_for_all_acked(Duration(seconds=max(deadline - time.monotonic(), 0.1)))
        who: list[str] = []

        def named() -> bool:  # a node's name reaches the graph a little after its endpoints
            who[:] = _endpoint_names(graph.node.get_subscriptions_info_by_topic(topic))
            return bool(who) and not any("_UNKNOWN_" in n for n in who)

        graph.spin_until(named, NAMES_S)
        wrapped = float(wrap_to_pi(value))
        note = "" if -math.pi < value <= math.pi else f" (the cpg node wraps it to {wrapped:.6g} rad)"
        state = "acknowledged by" if acked else "NOT acknowledged within the timeout by"
        # Said before the graph closes, so that the operator (or a test) has the answer even if
        # tearing down the DDS participant is slow.
        print(f"huhr yaw: sent desired_yaw {value:.6g} rad{note} on {topic}; {state} {len(who)} subscriber(s): {', '.join(who)}",
              flush=True)
    finally:
        graph.close()
    if not acked:
        raise OperatorError(f"{topic}: the desired yaw was not acknowledged within {timeout:g} s")
    return 0


# --- huhr echo -----------------------------------------------------------------------------------

def _find_type(graph: Any, topic: str, timeout: float) -> str:
    found: list[str] = []

    def look() -> bool:
        for name, types in graph.node.get_topic_names_and_types():
            if name == topic and types:
                found[:] = types
                return True
        return False

    if not graph.spin_until(look, timeout):
        raise OperatorError(f"no topic {topic} in the graph within {timeout:g} s (`huhr topics` lists them)")
    return found[0]


def echo(name: str, count: int | None = None, namespace: str = DEFAULT_NAMESPACE, timeout: float = 10.0) -> int:
    """Print the messages of a topic as YAML; returns 0 (1 when --count messages do not come)."""
    from rclpy.executors import ExternalShutdownException

    from huhr_bag.msgtools import message_class, to_yaml

    if count is not None and count < 1:
        raise OperatorError(f"--count {count}: must be >= 1")
    topic = resolve_topic(name, namespace)
    graph = _graph("huhr_echo")
    try:
        typename = _find_type(graph, topic, timeout)
        cls = message_class(typename)
        got: list[int] = [0]

        def on(msg: Any) -> None:
            got[0] += 1
            if count is None or got[0] <= count:
                print(to_yaml(msg) + "\n---", flush=True)

        graph.node.create_subscription(cls, topic, on, _qos_for(graph.node, topic))
        print(f"# {topic} [{typename}]", file=sys.stderr, flush=True)
        try:
            if count is None:
                while True:
                    graph.executor.spin_once(timeout_sec=0.1)
            last, seen = time.monotonic(), 0
            while got[0] < count:
                graph.executor.spin_once(timeout_sec=0.05)
                if got[0] != seen:
                    last, seen = time.monotonic(), got[0]
                elif time.monotonic() - last > timeout:
                    print(f"huhr echo: {got[0]} of {count} messages on {topic}; none for {timeout:g} s", file=sys.stderr)
                    return 1
        except (KeyboardInterrupt, ExternalShutdownException):
            return 0
    finally:
        graph.close()
    return 0


# --- huhr topics ---------------------------------------------------------------------------------

class Sample(NamedTuple):
    """One message as ``huhr topics`` counts it."""

    source_ns: int
    """Publication time, on the writer's clock (the DDS source timestamp)."""
    received_ns: int
    """Reception time, on this machine's clock."""
    seq: int | None
    """The writer's publication sequence number; None where the middleware has none."""
    stamp_ns: int | None
    """The stamp that leads the message (its std_msgs/Header, a Clock's time); None without one."""


def _rising(values: Sequence[int | None], strictly: bool) -> list[int] | None:
    """``values`` when none is None and each is above (``strictly``) or at least the one before, else None."""
    out = [v for v in values if v is not None]
    if len(out) != len(values) or any(b < a or (strictly and b == a) for a, b in zip(out, out[1:])):
        return None
    return out


def rates(samples: Sequence[Sample], writers: int) -> tuple[float | None, float | None]:
    """(messages per wall second, messages per second of their own stamps) of one topic, from the
    first to the last of ``samples`` (in the order they came); None where they cannot say.

    Only what lies between the first and the last sample counts, so that neither rate depends on
    when the writers matched the reader or on what came before the first and after the last.
    With one writer, its publication times time the messages, so that the reader's delays do not
    enter, and its sequence numbers, where they rise, count its publications between the two
    (those lost on the way too; else the messages received count); the stamp rate is the same
    count over the span of the stamps (None when a stamp goes back: a clock reset). With several
    writers (each with its own sequence numbers and clock) the messages received are counted on
    this machine's reception times, and there is no stamp rate."""
    if len(samples) < 2:
        return None, None
    if writers == 1:
        seqs = _rising([s.seq for s in samples], strictly=True)
        count = seqs[-1] - seqs[0] if seqs is not None else len(samples) - 1
        span = samples[-1].source_ns - samples[0].source_ns
        stamps = _rising([s.stamp_ns for s in samples], strictly=False)
        stamp_span = stamps[-1] - stamps[0] if stamps is not None else 0
        return (count * 1e9 / span if span > 0 else None), (count * 1e9 / stamp_span if stamp_span > 0 else None)
    received = [s.received_ns for s in samples]
    span = max(received) - min(received)
    return ((len(samples) - 1) * 1e9 / span if span > 0 else None), None


def _leads_with_stamp(cls: type) -> bool:
    """Whether a message type's first field is a std_msgs/Header or a builtin_interfaces/Time."""
    fields = list(cls.get_fields_and_field_types().values())
    return bool(fields) and fields[0] in ("std_msgs/Header", "builtin_interfaces/Time")


def _rate_text(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f}"


class _Listened:
    """What ``huhr topics`` hears of one topic: its messages, and when it subscribed (ns, this machine's clock)."""

    def __init__(self, since_ns: int) -> None:
        self.since_ns = since_ns
        self.samples: list[Sample] = []

    def opened_ns(self) -> int | None:
        """The start of this topic's window: the reception of its first message (None before one)."""
        return self.samples[0].received_ns if self.samples else None

    def done(self, now_ns: int, window_ns: int, drain_ns: int) -> bool:
        """Past the window, with a message received after it (those received in it are then all in,
        in order) or ``drain_ns`` later; without a message, silent for a whole window since subscribed."""
        opened = self.opened_ns()
        if opened is None:
            return now_ns >= self.since_ns + window_ns
        closed = opened + window_ns
        return now_ns >= closed and (self.samples[-1].received_ns >= closed or now_ns >= closed + drain_ns)

    def in_window(self, window_ns: int) -> list[Sample]:
        opened = self.opened_ns()
        return [] if opened is None else [m for m in self.samples if opened <= m.received_ns < opened + window_ns]


def topics(window: float = 2.0) -> int:
    """List the topics with type, publishers, subscribers and rates over ``window`` s; returns 0."""
    from rclpy.qos import DurabilityPolicy

    from huhr_bag.msgtools import MessageTypeError, message_class
    from huhr_ros.msgs import cdr_stamp_ns

    if not (window > 0 and math.isfinite(window)):
        raise OperatorError(f"--window {window!r}: must be a number of seconds > 0")
    window_ns, drain_ns = round(window * 1e9), round(DRAIN_S * 1e9)
    graph = _graph("huhr_topics")
    try:
        seen: dict[str, list[str]] = {}
        stable = [time.monotonic()]

        ends: dict[str, tuple[int, int]] = {}

        def visible() -> dict[str, list[str]]:
            return {n: t for n, t in graph.node.get_topic_names_and_types() if not any(p.startswith("_") for p in n.split("/"))}

        def settled() -> bool:
            now = visible()
            counts = {n: (graph.node.count_publishers(n), graph.node.count_subscribers(n)) for n in now}
            if now != seen or counts != ends:
                seen.clear()
                seen.update(now)
                ends.clear()
                ends.update(counts)
                stable[0] = time.monotonic()
            return bool(seen) and time.monotonic() - stable[0] > SETTLED_S and time.monotonic() - begin > DISCOVERY_S[0]

        begin = time.monotonic()
        graph.spin_until(settled, DISCOVERY_S[1])
        heard: dict[str, _Listened] = {}

        def counter(into: list[Sample], stamped: bool):
            def on(data: bytes, info: Any) -> None:
                into.append(Sample(info["source_timestamp"], info["received_timestamp"], info.get("publication_sequence_number"),
                                   cdr_stamp_ns(data) if stamped else None))
            return on

        def subscribe(found: dict[str, list[str]]) -> None:
            for name, types in sorted(found.items()):
                if name in heard:
                    continue
                seen.setdefault(name, types)
                try:
                    cls = message_class(types[0])
                except MessageTypeError:
                    continue
                heard[name] = _Listened(time.time_ns())
                qos = _qos_for(graph.node, name, depth=100)
                qos.durability = DurabilityPolicy.VOLATILE  # what is published from now on, not a latched history
                graph.node.create_subscription(cls, name, counter(heard[name].samples, _leads_with_stamp(cls)), qos, raw=True)

        def all_done() -> bool:  # a topic that shows up meanwhile is listened to as well
            subscribe({n: t for n, t in visible().items() if n not in seen})
            now = time.time_ns()
            return all(h.done(now, window_ns, drain_ns) for h in heard.values())

        # Each topic's window opens with its first message, so that a topic whose publisher this
        # tool discovers or matches late (discovery goes at its own pace on a loaded machine) has a
        # whole window too.
        subscribe(seen)
        graph.spin_until(all_done, DISCOVERY_S[1] + 2 * window + DRAIN_S)
        rows = [("topic", "type", "pubs", "subs", "rate (Hz)", "stamped (Hz)")]
        me = graph.node.get_name()
        for name, types in sorted(seen.items()):
            pubs = sum(i.node_name != me for i in graph.node.get_publishers_info_by_topic(name))
            n_subs = sum(i.node_name != me for i in graph.node.get_subscriptions_info_by_topic(name))
            if name in heard:
                wall, stamped = rates(heard[name].in_window(window_ns), pubs)
                rate, per_stamp = _rate_text(wall), _rate_text(stamped)
            else:
                rate, per_stamp = "? (type not installed)", "?"
            rows.append((name, ", ".join(types), str(pubs), str(n_subs), rate, per_stamp))
    finally:
        graph.close()
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for r in rows:
        print("  ".join(c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))).rstrip())
    print(f"({len(rows) - 1} topics. rate: messages per wall second in the {window:g} s from each topic's first message, "
          "counted to the last in them; stamped: the same per second of the messages' own stamps (sim time under the sim); "
          "-: fewer than two messages, or for stamped, no stamp or several publishers)")
    return 0


# --- registration --------------------------------------------------------------------------------

def _radians(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of radians") from None


def add_parser(sub: Any) -> None:
    """Register ``huhr yaw``, ``huhr echo`` and ``huhr topics``."""
    y = sub.add_parser("yaw", help="send a desired yaw (rad) to a running robot")
    y.add_argument("rad", type=_radians, help="desired heading in the plane the robot stands on (floor: yaw from +x; "
                                                     "wall: 0 = straight up), rad")
    y.add_argument("--namespace", default=DEFAULT_NAMESPACE)
    y.add_argument("--timeout", type=float, default=10.0, help="one deadline (s) for a subscriber and its acknowledgement together")
    y.set_defaults(func=lambda a: send_yaw(a.rad, a.namespace, a.timeout))
    e = sub.add_parser("echo", help="print a topic's messages")
    e.add_argument("topic", help="topic name; relative names are under --namespace (imu -> /huhr/imu)")
    e.add_argument("--count", type=int, default=None, help="exit after this many messages")
    e.add_argument("--namespace", default=DEFAULT_NAMESPACE)
    e.add_argument("--timeout", type=float, default=10.0,
                   help="seconds to wait for the topic to appear and, with --count, between two messages")
    e.set_defaults(func=lambda a: echo(a.topic, a.count, a.namespace, a.timeout))
    t = sub.add_parser("topics", help="list the topics with their types and rates")
    t.add_argument("--window", type=float, default=2.0, help="wall seconds over which the rates are measured")
    t.set_defaults(func=lambda a: topics(a.window))
