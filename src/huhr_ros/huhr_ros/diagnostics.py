"""/diagnostics of a controller node: rejected inputs, dropped steps and callback timing.

One ``diagnostic_msgs/DiagnosticStatus`` named after the node (``/huhr/cpg``), published every
``period_s`` wall seconds. Level WARN when something was rejected or dropped since the last
report, else OK. Values (strings; floats with repr so that they parse back exactly):
Level ERROR while the node is in its safe state (``error``: why; huhr_ros.node, the watchdog).
``steps`` (published steps), ``rejected_<input>`` per input, ``rejected_total``,
``nonfinite_outputs`` (computed values that were not published), the join counters of
``huhr_ros.sync.JoinStats``, ``compute_p50_us`` / ``compute_p99_us`` / ``compute_max_us``
(wall time inside the step callback: compute and publish, over the last ``window`` steps),
``cpu_p50_us`` / ``cpu_p99_us`` (the same as thread CPU time: without the time the process
waited for a core), ``compute_only_p50_us`` / ``compute_only_p99_us`` (the step callback's wall
time less the time inside ``publish``: the node's own compute, without the middleware),
``cpu_only_p50_us`` / ``cpu_only_p99_us`` (thread CPU time less that inside ``publish``: the
node's own compute, without the middleware and without the waits for a core) and
``last_problem``, and the graph as this node sees it: ``publishers_<topic>`` for each of its
subscriptions and ``subscribers_<topic>`` for each of its publishers (a launcher can wait on
these until every input and output is matched), and for each subscription the publishers whose QoS
does not match it (rclpy's incompatible-QoS event): ``incompatible_qos_<topic>`` (how many were
seen) and ``incompatible_qos_policy_<topic>`` (the last policy that did not match, e.g.
RELIABILITY; empty before any); a new one makes the next report WARN. ``<topic>`` is the name
the node subscribes with, without a leading slash (``imu``, ``clock``).
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from huhr_ros import qos
from huhr_ros.sync import JoinStats

HARDWARE_ID = "huhr"
LOG_PERIOD_S = 1.0
"""Wall seconds between two logged problems (the others are counted, and the last is on /diagnostics)."""


def render(v: Any) -> str:
    """A diagnostic value as text: true/false, floats with repr, else str."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def values_of(status: DiagnosticStatus) -> dict[str, str]:
    """The key/value pairs of a status, as a dict."""
    return {kv.key: kv.value for kv in status.values}


class Window:
    """The last ``size`` samples of a float, in a preallocated ring: an append is one store, and
    the percentiles read the ring in place (a deque of thousands of floats took milliseconds to
    turn into an array at every report, in each node)."""

    def __init__(self, size: int) -> None:
        self._buf = np.empty(int(size))
        self._next = 0
        self._count = 0

    def append(self, value: float) -> None:
        self._buf[self._next] = value
        self._next = (self._next + 1) % self._buf.size
        self._count = min(self._count + 1, self._buf.size)

    def __len__(self) -> int:
        return self._count

    def values(self) -> np.ndarray:
        """The samples held (a view, not in time order)."""
        return self._buf[: self._count]

    def percentiles(self, scale: float = 1.0) -> tuple[float, float, float]:
        """(p50, p99, max) of the samples times ``scale`` (linear interpolation, as np.percentile's
        default, from one sort: a third of np.percentile's time here)."""
        a = np.sort(self.values())
        out = []
        for q in (0.5, 0.99):
            pos = q * (a.size - 1)
            lo = int(pos)
            hi = min(lo + 1, a.size - 1)
            out.append(float((a[lo] + (a[hi] - a[lo]) * (pos - lo)) * scale))
        return out[0], out[1], float(a[-1] * scale)


class Diagnostics:
    """Counters and timing of one node, published on /diagnostics."""

    def __init__(self, node: Node, inputs: Iterable[str], period_s: float, window: int = 5000) -> None:
        self.node = node
        self.rejected = {name: 0 for name in inputs}
        self.nonfinite_outputs = 0
        self.steps = 0
        self.last_problem = ""
        self.join_stats: list[JoinStats] = []
        self.compute_s = Window(window)
        self.cpu_s = Window(window)
        self.compute_only_s = Window(window)
        self.cpu_only_s = Window(window)
        self.error = ""
        """Non-empty while the node is in its safe state: level ERROR with this message."""
        self.extra: dict[str, Any] = {}
        """Node-specific values (the cpg node's current desired_yaw)."""
        self._subscriptions: dict[str, Any] = {}
        self._publishers: dict[str, Any] = {}
        self._incompatible: dict[str, tuple[int, str]] = {}
        self._bad_reported = 0
        self._next_log = 0.0
        self._pub = node.create_publisher(DiagnosticArray, "/diagnostics", qos.DIAGNOSTICS)
        self._timer = node.create_timer(period_s, self.publish, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def watch(self, topic: str, endpoint: Any) -> None:
        """Report the peers of a subscription (publishers_<topic>) or publisher (subscribers_<topic>)."""
        if hasattr(endpoint, "get_publisher_count"):
            self._subscriptions[topic] = endpoint
            self.watch_qos(topic)
        else:
            self._publishers[topic] = endpoint

    def watch_qos(self, topic: str) -> None:
        """Report the incompatible publishers of a subscription to ``topic`` (0 until one comes)."""
        self._incompatible.setdefault(topic.lstrip("/"), (0, ""))

    def reject(self, name: str, reason: str) -> None:
        """Count a rejected input and log it (throttled)."""
        self.rejected[name] = self.rejected.get(name, 0) + 1
        self.problem(f"rejected {name}: {reason}")

    def incompatible_qos(self, topic: str, total: int, policy: str) -> None:
        """rclpy's incompatible-QoS event of the subscription to ``topic``: ``total`` publishers so far,
        the last on ``policy`` (the node logs it)."""
        self._incompatible[topic.lstrip("/")] = (int(total), policy)
        self.last_problem = f"incompatible QoS on {topic}: {policy}"

    def nonfinite(self, what: str) -> None:
        """Count a computed output that was withheld (non-finite or out of its limits)."""
        self.nonfinite_outputs += 1
        self.problem(f"not published: {what}")

    def problem(self, text: str) -> None:
        """Note a problem for /diagnostics and log it, at most once every LOG_PERIOD_S. The throttle is
        ours: rclpy's ``throttle_duration_sec`` still looks up its caller's source file on every call
        (inspect, realpath), 0.4-1.4 ms of CPU even when it logs nothing: under a stray publisher's
        1,000 garbage messages a second, that alone puts the nodes behind their input queues."""
        self.last_problem = text
        now = time.monotonic()
        if now >= self._next_log:
            self._next_log = now + LOG_PERIOD_S
            self.node.get_logger().warning(text)

    def step_done(self, seconds: float, cpu_seconds: float, compute_only_seconds: float | None = None,
                  cpu_only_seconds: float | None = None) -> None:
        """One published step that took ``seconds`` (wall) and ``cpu_seconds`` (thread CPU) inside the
        callback, ``compute_only_seconds`` of the wall time and ``cpu_only_seconds`` of the thread CPU
        time outside ``publish`` (default: all of it)."""
        self.steps += 1
        self.compute_s.append(seconds)
        self.cpu_s.append(cpu_seconds)
        self.compute_only_s.append(seconds if compute_only_seconds is None else compute_only_seconds)
        self.cpu_only_s.append(cpu_seconds if cpu_only_seconds is None else cpu_only_seconds)

    def bad_total(self) -> int:
        dropped = sum(s.dropped for s in self.join_stats)
        incompatible = sum(n for n, _ in self._incompatible.values())
        return sum(self.rejected.values()) + self.nonfinite_outputs + dropped + incompatible

    def timing(self) -> dict[str, float]:
        """compute_*, cpu_*, compute_only_* and cpu_only_* percentiles (µs) over the window ({} before a step)."""
        if not len(self.compute_s):
            return {}
        a50, a99, amax = self.compute_s.percentiles(1e6)
        c50, c99, _ = self.cpu_s.percentiles(1e6)
        o50, o99, _ = self.compute_only_s.percentiles(1e6)
        u50, u99, _ = self.cpu_only_s.percentiles(1e6)
        return {
            "compute_p50_us": a50,
            "compute_p99_us": a99,
            "compute_max_us": amax,
            "cpu_p50_us": c50,
            "cpu_p99_us": c99,
            "compute_only_p50_us": o50,
            "compute_only_p99_us": o99,
            "cpu_only_p50_us": u50,
            "cpu_only_p99_us": u99,
        }

    def values(self) -> dict[str, Any]:
        out: dict[str, Any] = {"steps": self.steps}
        out.update({f"rejected_{k}": v for k, v in self.rejected.items()})
        out["rejected_total"] = sum(self.rejected.values())
        out["nonfinite_outputs"] = self.nonfinite_outputs
        totals: dict[str, int] = {}
        for stats in self.join_stats:
            for k, v in stats.as_dict().items():
                totals[k] = totals.get(k, 0) + v
        out.update(totals)
        out.update(self.timing())
        out.update(self.extra)
        out.update({f"publishers_{t}": sub.get_publisher_count() for t, sub in self._subscriptions.items()})
        out.update({f"subscribers_{t}": pub.get_subscription_count() for t, pub in self._publishers.items()})
        for t, (n, policy) in self._incompatible.items():
            out[f"incompatible_qos_{t}"] = n
            out[f"incompatible_qos_policy_{t}"] = policy
        out["last_problem"] = self.last_problem
        return out

    def publish(self) -> None:
        if not self.node.context.ok():  # shutting down: the publishers' context is gone
            return
        bad = self.bad_total()
        level = DiagnosticStatus.WARN if bad > self._bad_reported else DiagnosticStatus.OK
        self._bad_reported = bad
        status = DiagnosticStatus()
        status.name = self.node.get_fully_qualified_name()
        status.hardware_id = HARDWARE_ID
        status.message = self.last_problem if level == DiagnosticStatus.WARN else "running"
        if self.error:
            level, status.message = DiagnosticStatus.ERROR, self.error
        status.level = level
        status.values = [KeyValue(key=k, value=render(v)) for k, v in self.values().items()]
        msg = DiagnosticArray()
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.status = [status]
        self._pub.publish(msg)

    def summary(self) -> str:
        """One line for the log at shutdown."""
        t = self.timing()
        text = f"{self.steps} steps"
        if t:
            text += (f"; step callback p50 {t['compute_p50_us']:.0f} us, p99 {t['compute_p99_us']:.0f} us, max {t['compute_max_us']:.0f} us"
                     f" (thread CPU p50 {t['cpu_p50_us']:.0f} us, p99 {t['cpu_p99_us']:.0f} us;"
                     f" without publish p50 {t['compute_only_p50_us']:.0f} us, p99 {t['compute_only_p99_us']:.0f} us;"
                     f" thread CPU without publish p50 {t['cpu_only_p50_us']:.0f} us, p99 {t['cpu_only_p99_us']:.0f} us)")
        text += f"; {sum(self.rejected.values())} rejected inputs, {sum(s.dropped for s in self.join_stats)} dropped steps"
        return text
