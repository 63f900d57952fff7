"""The common shell of the HUHR controller nodes, and their ``main``.

A ``ControllerNode``:
- lives in namespace ``/huhr`` unless remapped (``-r __ns:=/robot2``), like the sim bridge, so
  the relative topic names meet;
- runs on sim time: ``use_sim_time`` defaults to true (an explicit ``-p use_sim_time:=false``
  is kept). The computation uses only the inputs' header stamps, never the node's clock;
- declares the robot parameters (``huhr_ros.params.RobotParameters``) and the join parameters
  ``stamp_tolerance``, ``join_timeout`` and ``diagnostics_period``;
- reports on /diagnostics (``huhr_ros.diagnostics``);
- watches its inputs (``huhr_ros.watchdog``): a step at which a watched input has been silent
  for more than ``safety.watchdog_timeout`` of sim time gets the node's safe output
  (:meth:`ControllerNode.safe_step`) instead of the normal one, and /diagnostics goes to ERROR.
  The node subscribes to ``/clock`` for this: a tick at t acts for step t even when the node's
  primary input is the silent one (``safe_on_tick``), and gives up on pending steps older than
  the timeout (an upstream node died). A node publishes at most one output per stamp.

``run(NodeClass)`` is the body of each node's ``main``: exit 0 on shutdown (SIGINT/SIGTERM),
2 with one log line naming the file or parameter, the key and the rule when the configuration is
bad (any huhr_core HuhrError), never a traceback for that.
"""

from __future__ import annotations

import re
import sys
import time
from abc import ABCMeta, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter

from huhr_core.errors import HuhrError
from huhr_core.params import Params
from huhr_ros import qos
from huhr_ros.diagnostics import Diagnostics
from huhr_ros.executors import make_executor, spin
from huhr_ros.msgs import ABSURD_VELOCITY_FACTOR, cdr_stamp_ns, joint_reading, set_stamp, stamp_ns
from huhr_ros.params import RobotParameters, declare_node_parameter
from huhr_ros.sync import Joined, StampJoin
from huhr_ros.watchdog import Watchdog

DEFAULT_NAMESPACE = "/huhr"
DEFAULT_TOLERANCE_S = 0.01
DEFAULT_JOIN_TIMEOUT_S = 1.0
DEFAULT_DIAGNOSTICS_PERIOD_S = 1.0
FUTURE_TOLERANCE_NS = 1_000_000_000
"""An input stamped more than this ahead of the node's (sim) clock is rejected; not checked
before the clock has started (no /clock yet)."""

COMMON_PARAMETERS = """\
  params_file (string, read-only): the robot parameter file; default huhr_core.params.default_params_file()
                ($HUHR_PARAMS, else huhr_bringup's config/huhr.params.yaml). Each of its keys is also a
                parameter (cpg.omega, hip_motor.kp, ...), with unit and range in its descriptor,
                validated on set.
  stamp_tolerance (double, s, read-only, default 0.01): join inputs within this of the step's stamp
                when no exactly stamped one comes.
  join_timeout (double, s, read-only, default 1.0): wall seconds to wait for the exactly stamped inputs.
  diagnostics_period (double, s, read-only, default 1.0): wall seconds between /diagnostics reports.
  use_sim_time (bool, default true)."""


class ControllerNode(Node, metaclass=ABCMeta):
    """Base of the four controller nodes. Subclasses set ``node_name`` and implement ``start``."""

    node_name: ClassVar[str] = "controller"
    safe_on_tick: ClassVar[bool] = True
    """Whether :meth:`safe_step` is called from a /clock tick (with no joined inputs)."""
    safe_text: ClassVar[str] = "safe state"
    """What the safe output is, for the log and /diagnostics."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault("namespace", DEFAULT_NAMESPACE)
        super().__init__(self.node_name, **kwargs)
        if "use_sim_time" not in getattr(self, "_parameter_overrides", {}):  # rclpy's overrides
            self.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        self.robot: RobotParameters | None = None
        self.diag: Diagnostics | None = None
        self._joins: list[StampJoin] = []
        self._publish_time = [0.0, 0.0]
        self.watchdog: Watchdog | None = None
        self._last_out_ns = -1
        """Wall and thread CPU seconds spent in the publishers' ``publish`` during the current step (TimedPublisher)."""
        self._given_up = 0
        """Steps given up because an input they waited for went silent after them (``_compute``)."""

    @property
    def params(self) -> Params:
        assert self.robot is not None
        return self.robot.params

    @abstractmethod
    def start(self) -> None:
        """Declare parameters, load files, create the interfaces. Raises HuhrError on bad config."""

    @abstractmethod
    def _step(self, joined: Any) -> bool:
        """Compute and publish one step from its joined inputs; True when it published."""

    def safe_step(self, t_ns: int, joined: Joined | None) -> bool:
        """Publish the safe output for step ``t_ns`` (``joined``: its inputs, None from a /clock
        tick); True when it published. Default: nothing."""
        return False

    # --- helpers for start() ---

    def setup_common(self, inputs: Sequence[str], on_params: Callable[[Params], None] | None = None) -> None:
        """Robot parameters, join parameters and diagnostics (``inputs``: the rejection counters)."""
        def changed(params: Params) -> None:
            if self.watchdog is not None:  # safety.watchdog_timeout may be set while running
                self.watchdog.timeout_ns = round(params.safety.watchdog_timeout * 1e9)
            if on_params is not None:
                on_params(params)

        self.robot = RobotParameters(self, on_change=changed)
        self.tolerance_s = float(declare_node_parameter(
            self, "stamp_tolerance", DEFAULT_TOLERANCE_S,
            "join an input whose stamp lies within this of the step's, when no exactly stamped one comes", unit="s", lo=0.0, hi=10.0))
        self.join_timeout_s = float(declare_node_parameter(
            self, "join_timeout", DEFAULT_JOIN_TIMEOUT_S,
            "wall seconds to wait for the exactly stamped inputs of a step before joining within the tolerance", unit="s",
            lo=0.001, hi=600.0))
        period = float(declare_node_parameter(
            self, "diagnostics_period", DEFAULT_DIAGNOSTICS_PERIOD_S, "wall seconds between /diagnostics reports", unit="s",
            lo=0.01, hi=3600.0))
        self.diag = Diagnostics(self, inputs, period)

    def setup_watchdog(self, watched: Sequence[str], optional: Sequence[str] = ()) -> None:
        """Watch ``watched`` (inputs of the join, or topics of :meth:`watch_only`) on sim time;
        ``optional`` inputs are tracked too, so that the join does not wait for them when silent,
        but their silence is no fault (the range sensor)."""
        from rosgraph_msgs.msg import Clock as ClockMsg

        self.watchdog = Watchdog(watched, round(self.params.safety.watchdog_timeout * 1e9), optional)
        self.create_subscription(ClockMsg, "/clock", self._on_clock, qos.INPUT, raw=True)  # only its stamp: cdr_stamp_ns
        assert self.diag is not None
        self.diag.extra.update({"safe_state": False, "silent_inputs": "", "safe_steps": 0, "watchdog_trips": 0})

    def watch_only(self, msg_type: type, topic: str, qos_profile: Any) -> Any:
        """A subscription only for the watchdog: it notes the stamps of ``topic``. It takes the
        serialised bytes and reads only the header stamp from them (``cdr_stamp_ns``): a
        deserialised JointState or ThrusterCommand costs 60-110 us of CPU more per message.
        Keep-all history, as :meth:`subscribe`."""
        def seen(data: bytes) -> None:
            t = cdr_stamp_ns(data)
            if t is not None and self._plausible(t):
                self.watchdog.seen(topic, t)
        sub = self.create_subscription(msg_type, topic, seen, qos.keep_all(qos_profile), raw=True)
        assert self.diag is not None
        self.diag.watch(topic, sub)
        return sub

    def _silent(self, name: str, t: int) -> bool:
        """For the join: do not wait for ``name`` at step t if it is silent at t, or silent as of the
        newest time the node knows (a step queued before the silence was judged must not wait
        for a sample that is not coming, nor hold up the steps behind it)."""
        wd = self.watchdog
        return wd is not None and (name in wd.silent_at(t) or name in wd.silent_at(wd.latest_ns))

    def republish_last(self, pub: Any, last: Any, t_ns: int) -> bool:
        """Safe output of a node that holds its last command: ``last`` again, stamped t (nothing
        before the first)."""
        if last is None:
            return False
        set_stamp(last, t_ns)
        pub.publish(last)
        return True

    def _plausible(self, t: int) -> bool:
        now = self.get_clock().now().nanoseconds
        return not (now > 0 and t > now + FUTURE_TOLERANCE_NS)

    def _on_clock(self, data: bytes) -> None:
        """A /clock tick at t (the serialised rosgraph_msgs/Clock): give up on steps that can no
        longer complete, then act for step t if a watched input is silent."""
        wd = self.watchdog
        t = cdr_stamp_ns(data)
        if t is None:
            return
        if wd.tick(t):
            self._last_out_ns = -1  # sim time went back
        for join in self._joins:
            self._compute(join.expire_older_than(t - wd.timeout_ns))
        self._poll_joins()  # first the pending steps this tick resolves (given up, _compute), as when t's inputs come first
        silent = wd.faults_at(t)
        if silent and self.safe_on_tick and t > self._last_out_ns:
            self._note_safety(t, silent)
            self._publish_step(t, lambda: self.safe_step(t, None))

    def _note_safety(self, t: int, silent: tuple[str, ...]) -> None:
        if not silent and not self.watchdog.silent and not self.diag.error:
            return  # the normal path: nothing to note
        change = self.watchdog.note(t, silent)
        d = self.diag
        d.extra.update({"safe_state": bool(silent), "silent_inputs": ",".join(silent), "safe_steps": self.watchdog.safe_steps,
                        "watchdog_trips": self.watchdog.trips})
        if not silent:
            d.error = ""
        if change is None:
            return
        timeout = self.params.safety.watchdog_timeout
        if silent:
            d.error = (f"{self.safe_text}: {', '.join(silent)} silent for more than safety.watchdog_timeout = {timeout:g} s "
                       f"(from t = {t / 1e9:.9g} s)")
            self.get_logger().error(d.error)
        else:
            d.error = ""
            self.get_logger().info(f"{', '.join(change.before)} back at t = {t / 1e9:.9g} s: normal operation")

    def subscribe(self, msg_type: type, topic: str, callback: Callable[[Any], None], qos_profile: Any) -> Any:
        """create_subscription with ``qos_profile``'s keep-all twin (huhr_ros.qos: a flood by another
        publisher must not push the real samples out of a keep-last history), with its publisher
        count on /diagnostics."""
        sub = self.create_subscription(msg_type, topic, callback, qos.keep_all(qos_profile))
        assert self.diag is not None
        self.diag.watch(topic, sub)
        return sub

    def advertise(self, msg_type: type, topic: str, qos_profile: Any) -> Any:
        """create_publisher, with its subscription count on /diagnostics. Its ``publish`` is timed,
        so that the step time can be reported without the middleware (``compute_only_*``)."""
        pub = self.create_publisher(msg_type, topic, qos_profile)
        assert self.diag is not None
        self.diag.watch(topic, pub)
        return TimedPublisher(pub, self._publish_time)

    def make_join(self, primary: str, others: Sequence[str], optional: Mapping[str, Callable[[int], bool]] | None = None,
                  on_time_reset: Callable[[], None] | None = None) -> StampJoin:
        """A StampJoin with this node's tolerance and timeout, polled by a wall timer."""
        def time_reset() -> None:
            self._last_out_ns = -1
            if on_time_reset is not None:
                on_time_reset()

        join = StampJoin(primary, others, tolerance_ns=round(self.tolerance_s * 1e9), timeout_s=self.join_timeout_s,
                         optional=optional, on_time_reset=time_reset, silent=self._silent)
        self._joins.append(join)
        assert self.diag is not None
        self.diag.join_stats.append(join.stats)
        if not self._joins[1:]:
            self.create_timer(min(0.05, self.join_timeout_s / 2), self._poll_joins, clock=Clock(clock_type=ClockType.STEADY_TIME))
        return join

    def _poll_joins(self) -> None:
        for join in self._joins:
            if join.pending:
                for joined in join.poll():
                    self.on_joined(join, joined)

    def on_joined(self, join: StampJoin, joined: Any) -> None:
        """A step resolved by the timer: computed as from a callback."""
        self._compute([joined])

    def read_joints(self, msg: Any) -> tuple[object, str]:
        """A sensor_msgs/JointState as msgs.joint_reading, with the absurd-velocity bound of the
        parameter file: the joint_states reader of every node that takes the encoders."""
        return joint_reading(msg, max_velocity=ABSURD_VELOCITY_FACTOR * self.params.hip_motor.velocity_limit)

    def input(self, name: str, convert: Callable[[Any], tuple[Any, str]]) -> Callable[[Any], None]:
        """Subscription callback for input ``name`` of ``self.join``: checks the message with
        ``convert`` (value, reason) and its stamp (not from the future), counts a rejection on
        /diagnostics, and computes every step the message completes. Stale and out-of-order
        stamps are the join's business (huhr_ros.sync: counted as ``out_of_order``)."""

        def callback(msg: Any) -> None:
            t = stamp_ns(msg.header.stamp)
            if not self._plausible(t):  # it would become the newest stamp and stall the join
                now = self.get_clock().now().nanoseconds
                self.diag.reject(name, f"stamp {t / 1e9:.9g} s is {(t - now) / 1e9:.3g} s ahead of the clock (from the future)")
                return
            value, reason = convert(msg)
            if value is None:
                self.diag.reject(name, reason)
                self._compute(self.join.reject(name, t))
            else:
                if self.watchdog is not None and name in self.watchdog.names:
                    self.watchdog.seen(name, t)
                self._compute(self.join.add(name, t, value))

        return callback

    def _compute(self, steps: list[Any]) -> None:
        for joined in steps:
            t = joined.stamp_ns
            if t <= self._last_out_ns:
                continue  # published already (the safe output, from a /clock tick), or older than that
            silent = self.watchdog.faults_at(t) if self.watchdog is not None else ()
            if self.watchdog is not None and not silent:  # a required input the join gave up on: safe too
                silent = tuple(n for n in self.watchdog.required if joined.values.get(n, 0) is None)
                wd = self.watchdog
                if silent and wd.latest_ns is not None and all(n in wd.silent_at(wd.latest_ns) for n in silent):
                    # Not silent at t, only as of a newer stamp or tick: a step that waited for an input
                    # which then went silent gets no output. (Given a late safe output instead, it got
                    # one or none depending on whether that tick or the newer step's inputs came first.)
                    self._given_up += 1
                    self.diag.extra["steps_given_up"] = self._given_up
                    continue
            if self.watchdog is not None:
                self._note_safety(t, silent)
            if silent:
                self._publish_step(t, lambda j=joined: self.safe_step(j.stamp_ns, j))
            else:
                self._publish_step(t, lambda j=joined: self._step(j))

    def _publish_step(self, t: int, fn: Callable[[], bool]) -> None:
        if self.timed_step(fn):
            self._last_out_ns = t

    def timed_step(self, fn: Callable[[], bool]) -> bool:
        """Run one step callback; a step that published counts, with its duration (wall, thread
        CPU, and both less the time inside ``publish``), in diagnostics."""
        spent = self._publish_time
        spent[0] = spent[1] = 0.0
        t0, c0 = time.perf_counter(), time.thread_time()
        published = fn()
        if published:
            wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
            assert self.diag is not None
            self.diag.step_done(wall, cpu, wall - spent[0], cpu - spent[1])
        return bool(published)


class TimedPublisher:
    """A publisher whose ``publish`` adds its wall time to ``spent[0]`` and its thread CPU time to
    ``spent[1]``; everything else is the rclpy publisher's."""

    __slots__ = ("_pub", "_spent")

    def __init__(self, pub: Any, spent: list[float]) -> None:
        self._pub = pub
        self._spent = spent

    def publish(self, msg: Any) -> None:
        t0, c0 = time.perf_counter(), time.thread_time()
        self._pub.publish(msg)
        self._spent[0] += time.perf_counter() - t0
        self._spent[1] += time.thread_time() - c0

    def __getattr__(self, name: str) -> Any:
        return getattr(self._pub, name)


def usage(doc: str | None) -> str:
    return (doc or "").strip() + "\n\nCommon parameters:\n" + COMMON_PARAMETERS + "\n"


def run(node_class: type[ControllerNode], args: list[str] | None = None, doc: str | None = None) -> int:
    """The main of a controller node; returns the exit code (0, or 2 on a bad configuration)."""
    argv = list(sys.argv[1:] if args is None else args)
    ros_at = argv.index("--ros-args") if "--ros-args" in argv else len(argv)
    if any(a in ("-h", "--help") for a in argv[:ros_at]):
        print(usage(doc))
        return 0
    try:
        rclpy.init(args=[sys.argv[0], *argv])
    except RuntimeError as exc:  # rclpy's RCLError: e.g. a --params-file that does not parse
        text = re.sub(r"\s*\n\s*", "; ", str(exc).strip())
        print(f"[ERROR] [{node_class.node_name}]: {text} (exit 2)", file=sys.stderr, flush=True)
        return 2
    node: ControllerNode | None = None
    executor = make_executor()  # huhr_ros.executors: the events executor unless HUHR_EXECUTOR=single
    started = False
    try:
        node = node_class()
        try:
            node.start()
        except HuhrError as exc:
            text = re.sub(r"\s*\n\s*", "; ", str(exc).strip())  # one line, also for a YAML parser's message
            node.get_logger().error(f"{text} (exit 2)")
            return 2
        started = True
        executor.add_node(node)
        spin(executor)
        return 0
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    except RuntimeError:  # rclpy's RCLError from a callback the shutdown overtook ("context is invalid")
        if not rclpy.ok():
            return 0
        raise
    finally:
        if started and node is not None and node.diag is not None:
            # after a signal, ROS logging is already shut down with the context
            print(f"[INFO] [{node.get_logger().name}]: {node.diag.summary()}", file=sys.stderr, flush=True)
        executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
