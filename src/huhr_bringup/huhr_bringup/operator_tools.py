"""Operator tools for a running robot, where there is no ``ros2`` command (PyPI ROS 2 wheels).

    huhr yaw 0.4                      # desired heading in the plane the robot stands on, rad
    huhr echo imu --count 1           # a topic's messages (relative names are under --namespace)
    huhr topics                       # every topic: type, publishers, subscribers, rate

``huhr yaw RAD`` publishes one std_msgs/Float64 on ``<namespace>/desired_yaw`` (reliable,
volatile: the cpg node's QoS) once a subscriber is matched, waits until every matched subscriber
has acknowledged it, prints who got it, and exits 0. A non-finite value is refused (exit 2);
with no subscriber within ``--timeout`` it exits 2 too. On a real Jazzy install the same is
``ros2 topic pub --once /huhr/desired_yaw std_msgs/msg/Float64 "{data: 0.4}"``.

``huhr echo TOPIC`` finds the topic's type in the graph, subscribes with its publishers' QoS and
prints each message as YAML (as ``ros2 topic echo``), ``---`` between messages; ``--count N``
exits after N.

``huhr topics`` lists the visible topics, measures each one's rate over ``--window`` wall
seconds (it subscribes to every topic, serialized, so decoding costs nothing, and counts the
messages by their publication time, so a callback that runs late still counts in its window),
and prints type, publisher and subscriber counts (its own endpoints not counted) and the
rate in Hz.

They use the environment's ROS domain (``ROS_DOMAIN_ID``) and discovery settings as they are.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Any

from huhr_core.errors import HuhrError

DEFAULT_NAMESPACE = "/huhr"
DISCOVERY_S = (2.0, 10.0)
"""``huhr topics``: at least, at most this long (s) to let the graph fill before measuring."""
SETTLED_S = 1.0
"""``huhr topics``: the graph is taken as complete once unchanged for this long (after the minimum)."""
DRAIN_S = 0.5
"""``huhr topics``: spin this long after the window for messages published in it but not yet taken."""
MATCH_SETTLE_S = 0.5
"""``huhr topics``: wait this long after its subscriptions see every publisher, before the window
opens (the publishers' side of the matching comes later; without it, a 1 s window once counted
32 thrust commands against 77 IMU samples of a lockstep run)."""
FIRST_MESSAGE_S = 3.0
"""``huhr topics``: before the window opens, wait at most this long for a first message on every
topic that has a publisher: one that has sent us a message has matched our subscription (the
settle above alone once counted 103 IMU samples against 115 thrust commands on a loaded machine,
the IMU's writer matching 0.1 s into the window). A topic silent that long is measured as it is."""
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

    from huhr_bringup.msgtools import message_class, to_yaml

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

def topics(window: float = 2.0) -> int:
    """List the topics with type, publishers, subscribers and rate over ``window`` s; returns 0."""
    from huhr_bringup.msgtools import MessageTypeError, message_class

    if not (window > 0 and math.isfinite(window)):
        raise OperatorError(f"--window {window!r}: must be a number of seconds > 0")
    graph = _graph("huhr_topics")
    try:
        seen: dict[str, list[str]] = {}
        stable = [time.monotonic()]

        ends: dict[str, tuple[int, int]] = {}

        def settled() -> bool:
            now = {n: t for n, t in graph.node.get_topic_names_and_types() if not any(p.startswith("_") for p in n.split("/"))}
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
        counts: dict[str, int] = {}
        subs: dict[str, Any] = {}
        window_ns = [0, 0]

        heard: set[str] = set()

        def counter(name: str):
            def on(_data: bytes, info: Any) -> None:  # counted by publication time: a late callback counts right
                heard.add(name)
                if window_ns[0] <= info["source_timestamp"] < window_ns[1]:
                    counts[name] += 1
            return on

        for name, types in sorted(seen.items()):
            try:
                cls = message_class(types[0])
            except MessageTypeError:
                continue
            counts[name] = 0
            subs[name] = graph.node.create_subscription(cls, name, counter(name), _qos_for(graph.node, name, depth=100), raw=True)
        # every publisher matched to the new subscriptions before the window opens; then a little
        # longer, because a reader sees the writer before the writer has matched the reader and sends
        graph.spin_until(lambda: all(sub.get_publisher_count() >= graph.node.count_publishers(n) for n, sub in subs.items()),
                         DISCOVERY_S[1])
        graph.spin_until(lambda: all(n in heard for n, sub in subs.items() if sub.get_publisher_count() > 0), FIRST_MESSAGE_S)
        graph.spin_for(MATCH_SETTLE_S)
        window_ns[:] = [time.time_ns(), time.time_ns() + round(window * 1e9)]
        graph.spin_for(window + DRAIN_S)
        elapsed = window
        rows = [("topic", "type", "pubs", "subs", "rate (Hz)")]
        me = graph.node.get_name()
        for name, types in sorted(seen.items()):
            pubs = sum(i.node_name != me for i in graph.node.get_publishers_info_by_topic(name))
            n_subs = sum(i.node_name != me for i in graph.node.get_subscriptions_info_by_topic(name))
            rate = f"{counts[name] / elapsed:.1f}" if name in counts else "? (type not installed)"
            rows.append((name, ", ".join(types), str(pubs), str(n_subs), rate))
    finally:
        graph.close()
    widths = [max(len(r[i]) for r in rows) for i in range(5)]
    for r in rows:
        print("  ".join(c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))).rstrip())
    print(f"({len(rows) - 1} topics; rates over {elapsed:.1f} s of wall time)")
    return 0


# --- registration --------------------------------------------------------------------------------

def _radians(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of radians") from None


def add_parsers(sub: Any) -> None:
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
