"""Processes and a graph to watch them: what a launcher (``huhr run``) and the tests share.

ROS 2 launch is not on PyPI, so HUHR starts its nodes as plain processes
(``python -m MODULE --ros-args ...``) and watches their /diagnostics to know when every
connection is up.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from huhr_core import stack
from huhr_core.graph import CONTROLLERS, controller, controller_inputs
from huhr_core.stack import DIAGNOSTICS_PERIOD_S, JOIN_TIMEOUT_S
from huhr_ros import qos

__all__ = ["DIAGNOSTICS_PERIOD_S", "JOIN_TIMEOUT_S", "START_TIMEOUT", "DiagnosticsWatch", "Graph", "NodeProcess", "connected",
           "controller_params", "controller_process", "start_controllers"]

START_TIMEOUT = 90.0
"""Wall seconds a stack (``huhr run``, ``huhr replay``, the benchmarks) has to connect."""


def _param_text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_param_text(v) for v in value) + "]"
    return str(value)


class NodeProcess:
    """``python -m MODULE --ros-args -r __ns:=NS [--params-file FILE] -p k:=v ...``, output to a log file
    (the ``-p`` values win over the file's, as a launch file's ``<param>`` after its ``<param from>``)."""

    def __init__(self, module: str, log: Path, namespace: str | None = None, params: Mapping[str, Any] | None = None,
                 env: Mapping[str, str] | None = None, extra_args: Iterable[str] = (), params_file: str | None = None) -> None:
        self.module, self.log, self.namespace = module, Path(log), namespace
        args = ["--ros-args"]
        if namespace:
            args += ["-r", f"__ns:={namespace}"]
        if params_file:
            args += ["--params-file", str(params_file)]
        for k, v in (params or {}).items():
            args += ["-p", f"{k}:={_param_text(v)}"]
        args += list(extra_args)
        self._out = open(self.log, "w")  # noqa: SIM115 (closed in stop)
        self.proc = subprocess.Popen([sys.executable, "-m", module, *args], env=dict(env or os.environ), stdout=self._out,
                                     stderr=subprocess.STDOUT, text=True)

    def output(self) -> str:
        if not self._out.closed:
            self._out.flush()
        return self.log.read_text()

    def running(self) -> bool:
        return self.proc.poll() is None

    def wait(self, timeout: float) -> int:
        return self.proc.wait(timeout=timeout)

    def stop(self, timeout: float = 10.0) -> int:
        """SIGINT, then SIGKILL after ``timeout``; returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if not self._out.closed:
            self._out.close()
        return self.proc.returncode


class Graph:
    """One rclpy context, node and executor in the test process (or a launcher's).

    ``executor``: ``single`` (default) runs one callback per ``spin_once``, so a test can reason
    about what arrived before what; ``events`` (huhr_ros.executors) runs every ready callback per
    ``spin_once`` at a fraction of the CPU: for a launcher that only collects."""

    def __init__(self, name: str = "huhr_test_graph", namespace: str = "/", executor: str = "single") -> None:
        import rclpy

        from huhr_ros.executors import make_executor

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, namespace=namespace, context=self.context)
        self.executor = make_executor(executor, context=self.context)
        self.executor.add_node(self.node)
        self._pubs: list[Any] = []
        self._subs: list[Any] = []

    def publisher(self, msg_type: type, topic: str) -> Any:
        pub = self.node.create_publisher(msg_type, topic, qos.CONTROL)
        self._pubs.append(pub)
        return pub

    def collect(self, msg_type: type, topic: str, into: list | None = None, fn: Callable[[Any], Any] | None = None,
                raw: bool = False) -> list:
        """Subscribe, with keep-all history (huhr_ros.qos: nothing another publisher floods the topic
        with pushes a sample out); every message (or fn(message)) is appended to the returned
        list. ``raw``: the message is its serialised bytes (no deserialisation in the callback)."""
        out = [] if into is None else into
        take = (lambda m: out.append(fn(m))) if fn else out.append
        sub = self.node.create_subscription(msg_type, topic, take, qos.INPUT, raw=raw)
        self._subs.append(sub)
        return out

    def spin_until(self, pred: Callable[[], bool], timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if pred():
                return True
            self.executor.spin_once(timeout_sec=0.005)
        return pred()

    def spin_for(self, seconds: float) -> None:
        self.spin_until(lambda: False, seconds)

    def matched(self) -> bool:
        """Every publisher and subscription made here has a peer."""
        return all(p.get_subscription_count() > 0 for p in self._pubs) and all(s.get_publisher_count() > 0 for s in self._subs)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


class DiagnosticsWatch:
    """The latest /diagnostics values of one node (by its fully qualified name)."""

    def __init__(self, graph: Graph, fqn: str) -> None:
        from diagnostic_msgs.msg import DiagnosticArray

        self.fqn = fqn
        self.latest: dict[str, str] = {}
        self.levels: list[int] = []
        graph.node.create_subscription(DiagnosticArray, "/diagnostics", self._on, qos.DIAGNOSTICS)

    def _on(self, msg: Any) -> None:
        for status in msg.status:
            if status.name == self.fqn:
                self.latest = {kv.key: kv.value for kv in status.values}
                self.levels.append(int.from_bytes(status.level, "little") if isinstance(status.level, bytes) else int(status.level))

    def count(self, key: str) -> int:
        return int(self.latest.get(key, "0"))


def controller_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """The parameters a launcher gives every controller node of a simulated run (huhr_core.stack,
    driver sim): ``params`` over ``use_sim_time`` true (the sim bridge's or the bag's /clock is the
    run's clock) and the stack's literal ones (JOIN_TIMEOUT_S, DIAGNOSTICS_PERIOD_S)."""
    entry = stack.launched(CONTROLLERS[0].module)  # the controllers share their parameters
    literal = {p.name: p.value for p in entry.parameters if not p.from_arg and "sim" in p.drivers}
    return {**literal, "use_sim_time": True, **params}


def start_controllers(logs: Path, namespace: str, params: Mapping[str, Any], env: Mapping[str, str]) -> dict[str, NodeProcess]:
    """The four controller nodes (huhr_core.graph.CONTROLLERS) as processes in ``namespace``, each
    logging to ``logs/<name>.log``, with ``controller_params(params)`` and, when ``params`` names a
    ``params_file``, that file as their ROS params file too (huhr_core.stack: ``params_from_file``)."""
    params = controller_params(params)
    return {node.name: controller_process(node.name, logs / f"{node.name}.log", namespace, params, env) for node in CONTROLLERS}


def controller_process(name: str, log: Path, namespace: str, params: Mapping[str, Any], env: Mapping[str, str]) -> NodeProcess:
    """The controller node ``name`` as a process with ``params`` as they are and, when they name a
    ``params_file``, that file as its ROS params file too (huhr_core.stack: ``params_from_file``)."""
    node = controller(name)
    from_file = params.get("params_file") if stack.launched(node.module).params_from_file else None
    return NodeProcess(node.module, log, namespace, params, env, params_file=from_file)


def connected(graph: Graph, diags: Mapping[str, DiagnosticsWatch], namespace: str, expected: Mapping[str, int],
              inputs: Mapping[str, tuple[str, ...]] | None = None) -> bool:
    """Each node reports (its /diagnostics) a publisher on each of its ``inputs`` (default: the
    graph's), and the graph shows at least ``expected[topic]`` subscriptions on each topic."""
    inputs = controller_inputs() if inputs is None else inputs
    ok = all(diags[n].count(f"publishers_{topic}") >= 1 for n, topics in inputs.items() for topic in topics)
    return ok and all(graph.node.count_subscribers(f"{namespace}/{t}") >= n for t, n in expected.items())
