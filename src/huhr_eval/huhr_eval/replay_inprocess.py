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
import random
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterator, Mapping
from contextlib import ExitStack, contextmanager
from typing import Any

import rclpy
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock

from huhr_bag.msgtools import message_class
from huhr_bag.reader import RunBag
from huhr_core.graph import CONTROLLER_OUTPUTS, CONTROLLERS
from huhr_eval.compare import PORTABLE, Tolerance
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
from huhr_ros.node import ControllerNode
from huhr_ros.processes import controller_params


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
    subs = [(name, s) for name, node in nodes.items() for s in node.subscriptions if s.topic_name in topics]
    deadline = time.monotonic() + timeout_s
    while not all(s.get_publisher_count() > 0 for _, s in subs):
        if time.monotonic() > deadline:
            missing = sorted({f"{name}: {s.topic_name}" for name, s in subs if s.get_publisher_count() == 0})
            raise ReplayError(f"in-process replay: no publisher seen on {', '.join(missing)} within {timeout_s:g} s")
        time.sleep(0.01)


def _node_class(module: str) -> type:
    """The ControllerNode subclass a node module defines."""
    mod = importlib.import_module(module)
    found = [c for _, c in inspect.getmembers(mod, inspect.isclass) if issubclass(c, ControllerNode) and c.__module__ == module]
    if len(found) != 1:
        raise RuntimeError(f"{module}: expected one ControllerNode subclass, found {len(found)}")
    return found[0]


def start_nodes(nodes: dict[str, Any], context: Any, namespace: str, node_params: Mapping[str, Any]) -> None:
    """Build and start the four controller nodes (huhr_core.graph.CONTROLLERS) in ``context``, as their
    processes do, with ``node_params`` as parameter overrides; each goes into ``nodes`` as it is
    built, so that the caller can destroy those built before one that fails."""
    overrides = [Parameter(k, value=v) for k, v in node_params.items()]
    for spec in CONTROLLERS:
        node = _node_class(spec.module)(namespace=namespace, context=context, parameter_overrides=overrides,
                                   allow_undeclared_parameters=False)
        nodes[spec.name] = node
        node.start()



class InProcessReplay:
    """The four controller nodes stepped through a bag's inputs in this process: ``setup`` builds
    them and the router, ``step`` runs one control step, ``collect`` compares their outputs with the bag."""

    def __init__(self, run: RunBag, params_file: str, scenario: str, overrides: dict[str, Any],
                 tolerance: Tolerance = PORTABLE) -> None:
        self.bag = run
        self.params_file, self.scenario, self.overrides, self.tolerance = params_file, scenario, overrides, tolerance
        self.steps = run.steps
        self.inputs = fed_inputs(run)
        self.outputs = compared_outputs(run)
        self.result = ReplayResult(diffs=[], steps=len(self.steps), sim_s=0.0, wall_s=0.0)
        self.raw: dict[str, dict[int, bytes]] = {t: {} for t in CONTROLLER_OUTPUTS}
        self.schedule = operator_schedule(run, self.steps)
        self.ns = ""
        self.nodes: dict[str, Any] = {}
        self.feeder: Any = None
        self.router = _Router({})
        self.cleanup = ExitStack()

    def run(self, progress: bool = True) -> ReplayResult:
        """Set up, step through the bag, tear down, and compare."""
        with self.cleanup:
            self.setup()
            with _published_to(self.router):
                step_through(self.steps, self.step, self.result, progress)
        return self.collect()

    def setup(self) -> None:
        """The four nodes in a context of their own, started as their processes start them; a feeder
        node with the bag's publishers; the router to their subscriptions, tapped for the outputs."""
        join_local_domain()  # the nodes still join a DDS graph
        self.ns = f"/huhr_replay_{random.getrandbits(32):08x}"
        params = controller_params(node_parameters(self.params_file, self.scenario, self.overrides, self.inputs))
        context = rclpy.Context()
        rclpy.init(args=[], context=context)
        self.cleanup.callback(rclpy.try_shutdown, context=context)
        self.cleanup.callback(self._destroy_nodes)
        start_nodes(self.nodes, context, self.ns, params)
        # The bag's input topics get publishers here, as in the process replay: a node may look at the
        # graph (the mode switcher takes wall_distance only while it has a publisher).
        self.feeder = rclpy.create_node("huhr_replay_feeder", namespace=self.ns, context=context)
        for t in (*self.inputs, *(topic for _, topic, _ in self.bag.operator)):
            self.feeder.create_publisher(message_class(self.bag.types[t]), f"{self.ns}/{t}", 10)
        _wait_for_publishers(self.nodes, {f"{self.ns}/{t}" for t in self.inputs})
        self.router = _Router(self.nodes)
        for t in CONTROLLER_OUTPUTS:
            self.router.taps[f"{self.ns}/{t}"] = self._keeper(t)

    def step(self, i: int, stamp: int) -> bool:
        """Control step ``i``: ``/clock``, the recorded sensors, every callback they lead to, then the
        operator's commands; False when the replay stops (a node raised, too many timeouts)."""
        router = self.router
        router.deliver("/clock", self.bag.clock.get(stamp) or serialize_message(Clock(clock=time_from_ns(stamp))))
        for t in self.inputs:
            if stamp in self.bag.stepped[t]:
                router.deliver(f"{self.ns}/{t}", self.bag.stepped[t][stamp])
        router.pump()
        if router.failure is not None:
            self.result.problems.append(router.failure)
            return False
        if self.bag.sensed(stamp) and not all(stamp in self.raw[t] for t in due_outputs(self.bag, stamp, self.outputs)):
            if self.result.timed_out(stamp):
                return False
        for topic, data in self.schedule.get(i, []):
            router.deliver(f"{self.ns}/{topic}", data)
            router.pump()
        return True

    def collect(self) -> ReplayResult:
        """The outputs received, decoded and compared with the bag's, field by field."""
        self.result.diffs = compare_outputs(self.bag, decode_outputs(self.raw), self.tolerance)
        return self.result

    def _keeper(self, topic: str) -> Callable[[bytes], None]:
        def keep(data: bytes) -> None:  # decoded after the loop: only the stamp is needed now
            stamp = cdr_stamp_ns(data)
            if stamp in self.raw[topic]:
                self.result.problems.append(f"{topic}: two messages for the stamp {stamp / 1e9:.9g} s")
            self.raw[topic][stamp] = data
        return keep

    def _destroy_nodes(self) -> None:
        for node in (*self.nodes.values(), *([self.feeder] if self.feeder is not None else [])):
            node.destroy_node()
