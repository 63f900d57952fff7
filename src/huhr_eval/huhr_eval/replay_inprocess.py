"""``huhr replay --in-process``: the four controller nodes in this process, without DDS.

The nodes are the classes the processes run (huhr_core.graph.CONTROLLERS), built with the same
parameters and started the same way (``ControllerNode.start``); only the transport differs:

- every ``publish`` is serialised to CDR (``rclpy.serialization``, as the middleware does), and
  the bytes are handed, in publish order, to each subscription of that topic in the four nodes,
  after the callback that published returns: one FIFO, as a single-threaded executor would run
  them. Each message is deserialised once per type and that object goes to every subscription of
  the topic (the nodes read their inputs and never modify them); nothing a node publishes is
  shared with it by reference.
- ``/clock`` goes to every node's time source and watchdog, then the step's recorded sensor
  messages (the bag's CDR bytes) to their subscriptions, exactly as the process replay sends them.
- timers never fire: no wall-clock join timeout, no /diagnostics reports. A step whose outputs
  are not all in once the queue is empty counts as a timeout, as in the process replay.

What it checks: the node code and huhr_core, at the speed of the computation. What it does not check: DDS, QoS, discovery and the processes;
the default ``huhr replay`` does, and both compare the outputs the same way.
"""

from __future__ import annotations

import importlib
import inspect
import os
import random
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any

from huhr_bag.reader import INPUTS, OUTPUTS, RunBag
from huhr_core.graph import CONTROLLERS, topic_type


class _Router:
    """Topic -> the subscriptions of the in-process nodes; a FIFO of (topic, CDR bytes)."""

    def __init__(self, nodes: Mapping[str, Any]) -> None:
        self.subs: dict[str, list[tuple[str, Callable[[Any], None], type | None]]] = {}
        for name, node in nodes.items():
            for sub in node.subscriptions:  # a raw subscription (the watchdog's stamp-only ones) gets the bytes
                self.subs.setdefault(sub.topic_name, []).append((name, sub.callback, None if sub.raw else sub.msg_type))
        self.queue: deque[tuple[str, bytes]] = deque()
        self.taps: dict[str, Callable[[bytes], None]] = {}
        self.failure: str | None = None

    def deliver(self, topic: str, data: bytes) -> None:
        self.queue.append((topic, data))

    def pump(self) -> None:
        """Run every callback the queue leads to; a node that raises stops the replay (``failure``)."""
        from rclpy.serialization import deserialize_message

        while self.queue and self.failure is None:
            topic, data = self.queue.popleft()
            tap = self.taps.get(topic)
            if tap is not None:
                tap(data)
            decoded: dict[type, Any] = {}
            for name, callback, msg_type in self.subs.get(topic, ()):
                msg = data if msg_type is None else decoded.get(msg_type)
                if msg is None:
                    msg = decoded[msg_type] = deserialize_message(data, msg_type)
                try:
                    callback(msg)
                except Exception:  # a node that raises would have died as a process
                    self.failure = f"{name}: raised on {topic}:\n{traceback.format_exc()}"
                    return


@contextmanager
def _published_to(router: _Router) -> Iterator[None]:
    """Route every rclpy ``Publisher.publish`` in this process to ``router`` while the block runs."""
    from rclpy.publisher import Publisher
    from rclpy.serialization import serialize_message

    original = Publisher.publish

    def publish(self: Any, msg: Any) -> None:
        router.deliver(self.topic_name, msg if isinstance(msg, bytes) else serialize_message(msg))

    Publisher.publish = publish  # type: ignore[method-assign]
    try:
        yield
    finally:
        Publisher.publish = original  # type: ignore[method-assign]


def _wait_for_publishers(nodes: Mapping[str, Any], topics: set[str], timeout_s: float = 10.0) -> None:
    """Until each node's subscription on each of ``topics`` counts a publisher (the graph of this
    process; no discovery across processes is involved)."""
    from huhr_eval.replay import ReplayError

    subs = [(name, s) for name, node in nodes.items() for s in node.subscriptions if s.topic_name in topics]
    deadline = time.monotonic() + timeout_s
    while not all(s.get_publisher_count() > 0 for _, s in subs):
        if time.monotonic() > deadline:
            missing = sorted({f"{name}: {s.topic_name}" for name, s in subs if s.get_publisher_count() == 0})
            raise ReplayError(f"in-process replay: no publisher seen on {', '.join(missing)} within {timeout_s:g} s")
        time.sleep(0.01)


def _node_class(module: str) -> type:
    """The ControllerNode subclass a node module defines."""
    from huhr_ros.node import ControllerNode

    mod = importlib.import_module(module)
    found = [c for _, c in inspect.getmembers(mod, inspect.isclass) if issubclass(c, ControllerNode) and c.__module__ == module]
    if len(found) != 1:
        raise RuntimeError(f"{module}: expected one ControllerNode subclass, found {len(found)}")
    return found[0]


def start_nodes(nodes: dict[str, Any], context: Any, namespace: str, node_params: Mapping[str, Any]) -> None:
    """Build and start the four controller nodes (huhr_core.graph.CONTROLLERS) in ``context``, as their
    processes do, with ``node_params`` as parameter overrides; each goes into ``nodes`` as it is
    built, so that the caller can destroy those built before one that fails."""
    from rclpy.parameter import Parameter

    overrides = [Parameter(k, value=v) for k, v in node_params.items()]
    for spec in CONTROLLERS:
        node = _node_class(spec.module)(namespace=namespace, context=context, parameter_overrides=overrides,
                                   allow_undeclared_parameters=False)
        nodes[spec.name] = node
        node.start()


def replay_in_process(run: RunBag, params_file: str, scenario: str, overrides: dict[str, Any], result: Any,
                      max_timeouts: int, progress: bool = True) -> dict[str, dict[int, Any]]:
    """Step the four nodes through the bag's inputs in this process; fills ``result`` (steps,
    timing, timeouts, problems) and returns the outputs received, topic -> stamp -> message."""
    import rclpy
    from rclpy.serialization import deserialize_message, serialize_message
    from rosgraph_msgs.msg import Clock

    from huhr_bag.msgtools import message_class
    from huhr_eval.replay import _operator_schedule, due_outputs, finish_timing, progress_line
    from huhr_ros.processes import controller_params
    from huhr_ros.msgs import cdr_stamp_ns, time_from_ns

    os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(1, 100)))  # the nodes still join a DDS graph
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    ns = f"/huhr_replay_{random.getrandbits(32):08x}"
    steps = run.steps
    inputs = [t for t in INPUTS if run.stepped.get(t)]
    outputs = [t for t in OUTPUTS if t in run.stepped]
    node_params: dict[str, Any] = controller_params({"params_file": params_file, "scenario": scenario, **overrides})
    if "wall_distance" not in inputs:
        node_params["use_range"] = False
    received: dict[str, dict[int, Any]] = {t: {} for t in OUTPUTS}
    context = rclpy.Context()
    rclpy.init(args=[], context=context)
    nodes: dict[str, Any] = {}
    feeder: Any = None
    try:
        start_nodes(nodes, context, ns, node_params)
        # The bag's input topics get publishers here, as in the process replay: a node may look at the
        # graph (the mode switcher takes wall_distance only while it has a publisher).
        feeder = rclpy.create_node("huhr_replay_feeder", namespace=ns, context=context)
        for t in (*inputs, *(topic for _, topic, _ in run.operator)):
            feeder.create_publisher(message_class(run.types[t]), f"{ns}/{t}", 10)
        _wait_for_publishers(nodes, {f"{ns}/{t}" for t in inputs})
        router = _Router(nodes)

        raw: dict[str, dict[int, bytes]] = {t: {} for t in OUTPUTS}

        def keep(topic: str) -> Callable[[bytes], None]:
            def on(data: bytes) -> None:  # decoded after the loop: only the stamp is needed now
                stamp = cdr_stamp_ns(data)
                if stamp in raw[topic]:
                    result.problems.append(f"{topic}: two messages for the stamp {stamp / 1e9:.9g} s")
                raw[topic][stamp] = data
            return on

        for t in OUTPUTS:
            router.taps[f"{ns}/{t}"] = keep(t)
        operator_of = _operator_schedule(run, steps)
        with _published_to(router):
            started = last_print = time.monotonic()
            for i, stamp in enumerate(steps):
                router.deliver("/clock", run.clock.get(stamp) or serialize_message(Clock(clock=time_from_ns(stamp))))
                for t in inputs:
                    if stamp in run.stepped[t]:
                        router.deliver(f"{ns}/{t}", run.stepped[t][stamp])
                router.pump()
                if router.failure is not None:
                    result.problems.append(router.failure)
                    break
                if run.sensed(stamp) and not all(stamp in raw[t] for t in due_outputs(run, stamp, outputs)):
                    result.timeouts.append(stamp)
                    if len(result.timeouts) >= max_timeouts:
                        result.problems.append(f"the nodes gave no outputs for {max_timeouts} steps (last at t = {stamp / 1e9:.2f} s); "
                                               "stopped")
                        break
                for topic, data in operator_of.get(i, []):
                    router.deliver(f"{ns}/{topic}", data)
                    router.pump()
                last_print = progress_line(stamp, steps, started, last_print) if progress else last_print
            finish_timing(result, steps, started)
        for t in OUTPUTS:
            msg_type = message_class(topic_type(t))
            received[t] = {stamp: deserialize_message(data, msg_type) for stamp, data in raw[t].items()}
    finally:
        for node in (*nodes.values(), *([feeder] if feeder is not None else [])):
            node.destroy_node()
        rclpy.try_shutdown(context=context)
    return received


