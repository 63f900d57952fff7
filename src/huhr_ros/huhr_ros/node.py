"""The common shell of the HUHR controller nodes, and their ``main``.

A ``ControllerNode``:
- lives in namespace ``/huhr`` unless remapped (``-r __ns:=/robot2``), like the sim bridge, so
  the relative topic names meet;
- computes from the inputs' header stamps only, never from the node's clock. ``use_sim_time``
  is an ordinary parameter, false by default (a robot has no ``/clock``); whatever launches the
  nodes for a simulated run sets it true (huhr_ros.processes.controller_params). It is read at
  start: it picks the watchdog's ticks (below), and a later set is refused;
- declares the robot parameters (``huhr_ros.params.RobotParameters``) and the join parameters
  ``stamp_tolerance``, ``join_timeout`` and ``diagnostics_period``;
- reports on /diagnostics (``huhr_ros.diagnostics``);
- watches its inputs (``huhr_ros.watchdog``): a step at which a watched input has been silent
  for more than ``safety.watchdog_timeout`` of robot time gets the node's safe output
  (:meth:`ControllerNode.safe_step`) instead of the normal one, and /diagnostics goes to ERROR.
  A tick at t acts for step t even when the node's primary input is the silent one
  (``safe_on_tick``), and gives up on pending steps older than the timeout (an upstream node
  died). On sim time the ticks are the ``/clock`` messages. On wall time a steady timer ticks
  every ``control.period`` at the robot time estimated from the driver's stamps
  (``huhr_ros.watchdog.RobotClock``: the newest stamp of the join's primary input plus the steady
  time since it arrived), so that the safe output follows within ``safety.watchdog_timeout`` and
  one period of the last sample, whatever the offset between the driver's clock and this
  machine's. A node publishes at most one output per stamp;
- takes each sensor input (:data:`SENSOR_INPUTS`) reliable (the default: lockstep needs it) or
  best effort (a driver on ``qos_profile_sensor_data``), by the parameter ``<input>_reliability``
  or rclpy's QoS overrides (``-p qos_overrides./huhr/imu.subscription.reliability:=best_effort``,
  which win over the parameter). A publisher whose QoS does not match one of its subscriptions
  (a best-effort publisher on a reliable input) is logged as a warning naming the topic and the
  policy, and counted on /diagnostics (``incompatible_qos_<topic>``, ``incompatible_qos_policy_<topic>``).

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
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import ReliabilityPolicy, qos_policy_name_from_kind
from rclpy.qos_overriding_options import QoSOverridingOptions

from huhr_core.errors import HuhrError, ParameterError
from huhr_core.graph import SENSORS
from huhr_core.params import Params
from huhr_ros import qos
from huhr_ros.diagnostics import Diagnostics
from huhr_ros.executors import make_executor, spin
from huhr_ros.msgs import cdr_stamp_ns, set_stamp, stamp_ns
from huhr_ros.params import RobotParameters, declare_node_parameter
from huhr_ros.sync import Joined, StampJoin
from huhr_ros.watchdog import RobotClock, Watchdog

DEFAULT_NAMESPACE = "/huhr"
DEFAULT_TOLERANCE_S = 0.01
DEFAULT_JOIN_TIMEOUT_S = 1.0
DEFAULT_DIAGNOSTICS_PERIOD_S = 1.0
FUTURE_TOLERANCE_NS = 1_000_000_000
"""An input stamped more than this ahead of the robot time is rejected ("from the future": it
would become the newest stamp and stall the join). The robot time is the node's clock on sim
time (``/clock``; not checked before it has started). On wall time it is the robot time that
``huhr_ros.watchdog.RobotClock`` estimates from the driver's own stamps, not this machine's
clock: the driver's clock need not be synchronised with the controllers' (a driver that stamps
with its own time since boot is valid), and the inputs of one join share the driver's clock
anyway. Not checked before the first sample of the primary input, nor for the primary input
after it has had no accepted sample for ``safety.watchdog_timeout`` (a driver that restarted
with its clock ahead is followed)."""
SENSOR_INPUTS = SENSORS
"""The driver's topics (huhr_core.graph): each is subscribed reliable or best effort, set per input."""
RELIABILITIES = {"reliable": ReliabilityPolicy.RELIABLE, "best_effort": ReliabilityPolicy.BEST_EFFORT}

COMMON_PARAMETERS = """\
  params_file (string, read-only): the robot parameter file; default huhr_core.params.default_params_file()
                ($HUHR_PARAMS, else huhr_bringup's config/huhr.params.yaml). Each of its keys is also a
                parameter (cpg.omega, hip_motor.kp, ...), with unit and range in its descriptor,
                validated on set.
  stamp_tolerance (double, s, read-only, default 0.01): join inputs within this of the step's stamp
                when no exactly stamped one comes.
  join_timeout (double, s, read-only, default 1.0): wall seconds to wait for the exactly stamped inputs.
  diagnostics_period (double, s, read-only, default 1.0): wall seconds between /diagnostics reports.
  use_sim_time (bool, read at start, default false): true on a simulated run (/clock: huhr run, the
                replays); false on a robot: the watchdog ticks on a steady timer at the robot time
                estimated from the driver's stamps.
  imu_reliability, joint_states_reliability, wall_distance_reliability (string, read-only, default
                reliable): reliable or best_effort, the QoS reliability of that sensor input's
                subscription (best_effort for a driver on qos_profile_sensor_data; a best-effort
                subscription also matches a reliable publisher). rclpy's
                qos_overrides.<topic>.subscription.reliability, if given, wins."""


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
        self.use_sim_time = bool(self.get_parameter("use_sim_time").value)
        self.robot_clock: RobotClock | None = None
        """On wall time: the robot time estimated from the primary input's stamps (the ticks, the stamp check)."""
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
            if self.robot_clock is not None:
                self.robot_clock.stale_s = params.safety.watchdog_timeout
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
        if not self.use_sim_time:
            self.robot_clock = RobotClock(self.params.safety.watchdog_timeout)
        self.add_on_set_parameters_callback(self._refuse_use_sim_time)

    def _refuse_use_sim_time(self, params: list[Parameter]) -> SetParametersResult:
        """use_sim_time is read at start (it picks the watchdog's ticks): a change is refused."""
        for p in params:
            if p.name == "use_sim_time" and bool(p.value) != self.use_sim_time:
                return SetParametersResult(successful=False, reason="use_sim_time is read at start (it picks the watchdog's "
                                           "ticks: /clock or the steady clock): restart the node to change it")
        return SetParametersResult(successful=True)

    def setup_watchdog(self, watched: Sequence[str], optional: Sequence[str] = ()) -> None:
        """Watch ``watched`` (inputs of the join, or topics of :meth:`watch_only`) in robot time;
        ``optional`` inputs are tracked too, so that the join does not wait for them when silent,
        but their silence is no fault (the range sensor). The ticks: /clock on sim time, else a
        steady timer every control period (module docstring)."""
        from rosgraph_msgs.msg import Clock as ClockMsg

        assert self.diag is not None
        self.watchdog = Watchdog(watched, round(self.params.safety.watchdog_timeout * 1e9), optional)
        if self.use_sim_time:
            self.create_subscription(ClockMsg, "/clock", self._on_clock, qos.INPUT, raw=True,  # only its stamp: cdr_stamp_ns
                                     event_callbacks=self._events("/clock"))
            self.diag.watch_qos("/clock")
        else:
            self.create_timer(self.params.control.period, self._on_wall_tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.diag.extra.update({"safe_state": False, "silent_inputs": "", "safe_steps": 0, "watchdog_trips": 0})

    def watch_only(self, msg_type: type, topic: str, qos_profile: Any) -> Any:
        """A subscription only for the watchdog: it notes the stamps of ``topic``. It takes the
        serialised bytes and reads only the header stamp from them (``cdr_stamp_ns``): a
        deserialised JointState or ThrusterCommand costs 60-110 us of CPU more per message.
        Keep-all history, as :meth:`subscribe`."""
        def seen(data: bytes) -> None:
            t = cdr_stamp_ns(data)
            if t is not None and self._plausible(topic, t):
                self.watchdog.seen(topic, t)
        return self._create_input(msg_type, topic, seen, qos_profile, raw=True)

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

    def _reference_ns(self, name: str) -> int:
        """What a stamp of input ``name`` is checked against (FUTURE_TOLERANCE_NS); 0: not checked."""
        if self.robot_clock is None:
            return self.get_clock().now().nanoseconds
        ref = self.robot_clock.reference_ns(self._is_primary(name))
        return 0 if ref is None else max(ref, 1)

    def _plausible(self, name: str, t: int) -> bool:
        now = self._reference_ns(name)
        return not (now > 0 and t > now + FUTURE_TOLERANCE_NS)

    def _is_primary(self, name: str) -> bool:
        return any(join.primary == name for join in self._joins)

    def _note_seen(self, name: str, t: int) -> None:
        """A valid sample of input ``name`` stamped t: for the watchdog and, on wall time, the robot clock."""
        if self.watchdog is not None and name in self.watchdog.names:
            self.watchdog.seen(name, t)
        if self.robot_clock is not None and self._is_primary(name):
            self.robot_clock.seen(t)

    def _on_clock(self, data: bytes) -> None:
        """A /clock tick (the serialised rosgraph_msgs/Clock): :meth:`_tick` at its time."""
        t = cdr_stamp_ns(data)
        if t is not None:
            self._tick(t)

    def _on_wall_tick(self) -> None:
        """The steady timer on wall time: :meth:`_tick` at the estimated robot time (nothing before
        the first sample of the primary input)."""
        t = self.robot_clock.now_ns()
        if t is not None:
            self._tick(t)

    def _tick(self, t: int) -> None:
        """A tick at robot time t: give up on steps that can no longer complete, then act for step
        t if a watched input is silent."""
        wd = self.watchdog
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
        count and incompatible publishers on /diagnostics. A sensor input (:data:`SENSOR_INPUTS`)
        takes its reliability from ``<topic>_reliability`` and rclpy's QoS overrides."""
        return self._create_input(msg_type, topic, callback, qos_profile)

    def _create_input(self, msg_type: type, topic: str, callback: Callable[[Any], None], qos_profile: Any,
                      raw: bool = False) -> Any:
        profile = qos.keep_all(qos_profile)
        overriding = None
        if topic in SENSOR_INPUTS:
            profile.reliability = self._sensor_reliability(topic)
            overriding = QoSOverridingOptions.with_default_policies()
        try:
            sub = self.create_subscription(msg_type, topic, callback, profile, raw=raw, event_callbacks=self._events(topic),
                                           qos_overriding_options=overriding)
        except (RuntimeError, ValueError, AttributeError, ParameterException) as exc:  # rclpy: an override it cannot use
            if overriding is None:
                raise
            text = re.sub(r"\s*\n\s*", "; ", str(exc).strip())
            raise ParameterError(f"{self.get_fully_qualified_name()} (ROS parameters)",
                                 f"qos_overrides.{self.resolve_topic_name(topic)}.subscription", f"must be valid QoS: {text}") from None
        assert self.diag is not None
        self.diag.watch(topic, sub)
        return sub

    def _sensor_reliability(self, topic: str) -> ReliabilityPolicy:
        """``<topic>_reliability``: reliable or best_effort (ParameterError otherwise)."""
        name = f"{topic}_reliability"
        value = str(declare_node_parameter(
            self, name, "reliable", f"QoS reliability of the {topic} subscription: reliable or best_effort (best_effort also "
            "matches a reliable publisher; rclpy's qos_overrides win)", constraints="(reliable or best_effort)"))
        if value not in RELIABILITIES:
            raise ParameterError(f"{self.get_fully_qualified_name()} (ROS parameters)", name,
                                 f"must be reliable or best_effort, got {value!r}")
        return RELIABILITIES[value]

    def _events(self, topic: str) -> SubscriptionEventCallbacks:
        """The incompatible-QoS event of a subscription to ``topic``: a warning and /diagnostics."""
        def incompatible(event: Any) -> None:
            policy = qos_policy_name_from_kind(event.last_policy_kind)
            hint = ""
            if topic in SENSOR_INPUTS and policy == "RELIABILITY":
                hint = f" (for a best-effort publisher, set {topic}_reliability:=best_effort)"
            self.get_logger().warning(
                f"a publisher on {self.resolve_topic_name(topic)} offers QoS incompatible with this node's subscription: "
                f"policy {policy}; none of its messages are received{hint}")
            if self.diag is not None:
                self.diag.incompatible_qos(topic, int(event.total_count), policy)
        return SubscriptionEventCallbacks(incompatible_qos=incompatible)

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
            if self.robot_clock is not None:  # wall time: the driver's stamps went back, and no /clock tick restarts the watchdog
                self.robot_clock.restart()
                if self.watchdog is not None:
                    self.watchdog.restart()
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

    def input(self, name: str, convert: Callable[[Any], tuple[Any, str]]) -> Callable[[Any], None]:
        """Subscription callback for input ``name`` of ``self.join``: checks the message with
        ``convert`` (value, reason) and its stamp (not from the future), counts a rejection on
        /diagnostics, and computes every step the message completes. Stale and out-of-order
        stamps are the join's business (huhr_ros.sync: counted as ``out_of_order``)."""

        def callback(msg: Any) -> None:
            t = stamp_ns(msg.header.stamp)
            if not self._plausible(name, t):  # it would become the newest stamp and stall the join
                now = self._reference_ns(name)
                clock = "the clock" if self.robot_clock is None else "the robot time estimated from the inputs"
                self.diag.reject(name, f"stamp {t / 1e9:.9g} s is {(t - now) / 1e9:.3g} s ahead of {clock} (from the future)")
                return
            value, reason = convert(msg)
            if value is None:
                self.diag.reject(name, reason)
                self._compute(self.join.reject(name, t))
            else:
                self._note_seen(name, t)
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
