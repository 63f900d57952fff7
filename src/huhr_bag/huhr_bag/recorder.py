"""A minimal, lossless MCAP recorder: a stand-in for `ros2 bag record` where rosbag2 is not installed.

    python -m huhr_bag.recorder --ros-args -p output:=bags/runs/x -p topics:="[/huhr/hip_efforts]"

Every message is taken from a serialized (raw) subscription and its CDR bytes are written unchanged
into `<output>/<basename>_0.mcap`, `_1.mcap`, ... (chunked, zstd / lz4 / none), with one `ros2msg`
schema per type that carries its dependencies, so the file decodes without the message packages,
and each channel's `offered_qos_profiles` (in the MCAP channel metadata and in metadata.yaml). On
SIGINT or SIGTERM it finishes the MCAP (summary, index, footer) and writes a rosbag2
`metadata.yaml`, so that the directory opens with `ros2 bag info`, rosbags' `AnyReader` and the
mcap tools alike. Storage, splitting and what survives `kill -9`: huhr_bag.writer.

Parameters:

| name | default | meaning |
| --- | --- | --- |
| `output` | (required) | bag directory; must not exist or be empty |
| `topics` | `[]` | topics to record; empty: every topic in the graph, re-scanned every 0.5 s |
| `include_unpublished_topics` | `false` | also subscribe to topics nobody publishes yet (`ros2 bag record --include-unpublished-topics`) |
| `compression` | `zstd` | chunk compression: `zstd`, `lz4` or `none` |
| `max_bag_size` | `0` | split when a file reaches this many bytes (`ros2 bag record -b`); 0: never |
| `max_bag_duration` | `0.0` | split when a file spans this many seconds (`ros2 bag record -d`); 0: never |
| `chunk_size` | `1048576` | bytes (uncompressed) gathered before a chunk is compressed and written |
| `flush_period` | `1.0` | s (steady clock): the chunk in progress is written at least this often; 0: only by size |

As `ros2 bag record` does, a topic is subscribed to once it has a publisher, whose QoS is then
known (publishers seen later add theirs to metadata.yaml). Log times are the node's clock: with
`use_sim_time`, /clock time. A message that comes before the first /clock message is held and
written with that message's time, so that log times never jump back to 0 (a recorder restarted
mid-run met this; `ros2 bag record --use-sim-time` drops such messages instead); held messages
still unwritten at shutdown are written with time 0, so nothing is lost. After `kill -9` at most
the chunk in progress is lost: at most `chunk_size` bytes or `flush_period` seconds of messages.
Per-topic recorded counts, the number of messages written to disk (`flushed_messages`) and of
those held for the first /clock (`held_messages`) go to /diagnostics at 1 Hz.
"""

from __future__ import annotations

import importlib
import signal
import sys
import time
from pathlib import Path

from huhr_bag.writer import COMPRESSIONS, DEFAULT_CHUNK_SIZE, MIN_CHUNK_SIZE, BagWriter, Topic
from huhr_ros.msgs import cdr_stamp_ns

DEPTH = 1000
SCAN_PERIOD_S = 0.5
DIAGNOSTICS_PERIOD_S = 1.0


class ParameterError(Exception):
    """A user mistake in the parameters: reported as one line, exit 2."""


# --- message definitions (rosbags typestore) -------------------------------------------------


class Schemas:
    """ros2msg schema text for a type, with its dependencies, from rosbags' Jazzy store.

    Types missing from the store (huhr_msgs, or any other package of the workspace) are
    registered from the `.msg` files in that package's share directory.
    """

    def __init__(self) -> None:
        from rosbags.typesys import Stores, get_typestore

        self.store = get_typestore(Stores.ROS2_JAZZY)
        self._tried: set[str] = set()

    def _register_package(self, pkg: str) -> None:
        if pkg in self._tried:
            return
        self._tried.add(pkg)
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
        from rosbags.typesys import get_types_from_msg

        try:
            share = Path(get_package_share_directory(pkg))
        except PackageNotFoundError:
            return
        types: dict = {}
        for path in sorted((share / "msg").glob("*.msg")):
            types.update(get_types_from_msg(path.read_text(), f"{pkg}/msg/{path.stem}"))
        types = {k: v for k, v in types.items() if k not in self.store.fielddefs}
        if types:
            self.store.register(types)

    def _ensure(self, typename: str, seen: set[str]) -> None:
        if typename in seen:
            return
        seen.add(typename)
        if typename not in self.store.fielddefs:
            self._register_package(typename.split("/")[0])
        if typename not in self.store.fielddefs:
            raise KeyError(typename)
        for _, desc in self.store.fielddefs[typename][1]:
            for sub in _named_types(desc):
                self._ensure(sub, seen)

    def msgdef(self, typename: str) -> str:
        self._ensure(typename, set())
        text, _ = self.store.generate_msgdef(typename, ros_version=2)
        return text

    def has_header(self, typename: str) -> bool:
        fields = self.store.fielddefs[typename][1]
        return bool(fields) and fields[0][0] == "header" and fields[0][1][1] == "std_msgs/msg/Header"


def _named_types(desc) -> list[str]:
    """The message type names a rosbags field descriptor refers to."""
    from rosbags.interfaces import Nodetype

    kind, rest = desc
    if kind == Nodetype.NAME:
        return [rest]
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        return _named_types(rest[0])
    return []


def message_class(typename: str):
    pkg, _, name = typename.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def _qos_dict(qos) -> dict:
    def dur(d):
        ns = d.nanoseconds
        return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}

    return {
        "history": qos.history.name.lower(),
        "depth": int(qos.depth),
        "reliability": qos.reliability.name.lower(),
        "durability": qos.durability.name.lower(),
        "deadline": dur(qos.deadline),
        "lifespan": dur(qos.lifespan),
        "liveliness": qos.liveliness.name.lower(),
        "liveliness_lease_duration": dur(qos.liveliness_lease_duration),
        "avoid_ros_namespace_conventions": False,
    }


# --- the node --------------------------------------------------------------------------------


class _Recorded:
    """A recorded topic: its bag entry, subscription and whether its messages carry a Header."""

    def __init__(self, entry: Topic, has_header: bool) -> None:
        self.entry = entry
        self.has_header = has_header
        self.subscription = None


def _number(node, name: str, default: float, kind: type) -> float:
    """A numeric parameter that accepts `:=2` and `:=2.0` alike (dynamic typing, checked here)."""
    from rcl_interfaces.msg import ParameterDescriptor

    value = node.declare_parameter(name, default, ParameterDescriptor(dynamic_typing=True)).value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"parameter {name!r} must be a number, got {value!r}")
    if kind is int and float(value) != int(value):
        raise ParameterError(f"parameter {name!r} must be a whole number of bytes, got {value!r}")
    if value < 0:
        raise ParameterError(f"parameter {name!r} must be >= 0, got {value!r}")
    return kind(value)


def make_node(argv: list[str]):
    """Build the recorder node (after rclpy.init). Raises ParameterError on bad parameters."""
    from rcl_interfaces.msg import ParameterDescriptor, ParameterType
    from rclpy.clock import Clock, ClockType
    from rclpy.exceptions import ParameterException
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    class Recorder(Node):
        def __init__(self) -> None:
            super().__init__("recorder", namespace="/huhr")
            try:
                output = self.declare_parameter("output", "").value
                topics = self.declare_parameter(
                    "topics", [""], ParameterDescriptor(type=ParameterType.PARAMETER_STRING_ARRAY)
                ).value
                compression = self.declare_parameter("compression", "zstd").value
                self.unpublished = bool(self.declare_parameter("include_unpublished_topics", False).value)
                max_bag_size = _number(self, "max_bag_size", 0, int)
                max_bag_duration = _number(self, "max_bag_duration", 0.0, float)
                chunk_size = _number(self, "chunk_size", DEFAULT_CHUNK_SIZE, int)
                flush_period = _number(self, "flush_period", 1.0, float)
            except (ParameterException, TypeError, ValueError) as exc:
                raise ParameterError(f"bad parameter: {exc}") from None
            if not output:
                raise ParameterError("parameter 'output' is required (-p output:=DIR)")
            if compression not in COMPRESSIONS:
                raise ParameterError(f"compression must be one of {', '.join(COMPRESSIONS)}, got {compression!r}")
            if chunk_size < MIN_CHUNK_SIZE:
                raise ParameterError(f"parameter 'chunk_size' must be >= {MIN_CHUNK_SIZE} bytes, got {chunk_size}")
            if 0 < max_bag_size < 4 * MIN_CHUNK_SIZE:
                raise ParameterError(f"parameter 'max_bag_size' must be 0 or >= {4 * MIN_CHUNK_SIZE} bytes, got {max_bag_size}")
            self.out = Path(output)
            if self.out.exists() and (not self.out.is_dir() or any(self.out.iterdir())):
                raise ParameterError(f"output {output} exists and is not an empty directory")
            try:  # `-p topics:=[]` arrives as an unset (None) parameter
                self.wanted = {self.resolve_topic_name(t) for t in (topics or []) if t}
            except Exception as exc:  # an invalid topic name
                raise ParameterError(f"bad topic name in 'topics' {list(topics)}: {str(exc).splitlines()[0]}") from None
            self.bag = BagWriter(
                self.out, compression=compression, chunk_size=chunk_size, max_bag_size=max_bag_size,
                max_bag_duration=max_bag_duration,
            )
            self.schemas = Schemas()
            self.topics: dict[str, _Recorded] = {}
            self.skipped: set[str] = set()
            self.finished = False
            self.sim_time = bool(self.get_parameter("use_sim_time").value)
            self.clock_ns: int | None = None
            """The latest /clock time (sim time only); None until the first /clock message."""
            self.held: list[tuple[_Recorded, bytes]] = []
            if self.sim_time:  # its own subscription: the time source's callback may run after a message's
                from rosgraph_msgs.msg import Clock as ClockMsg

                clock_qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE)
                self.create_subscription(ClockMsg, "/clock", self.on_clock, clock_qos, raw=True)
            from diagnostic_msgs.msg import DiagnosticArray

            self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
            wall = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(SCAN_PERIOD_S, self.scan, clock=wall)
            self.create_timer(DIAGNOSTICS_PERIOD_S, self.publish_diagnostics, clock=wall)
            if flush_period > 0:
                self.create_timer(flush_period, self.bag.flush, clock=wall)
            mode = ", ".join(sorted(self.wanted)) if self.wanted else "every topic"
            split = []
            if max_bag_size:
                split.append(f"{max_bag_size} bytes")
            if max_bag_duration:
                split.append(f"{max_bag_duration:g} s")
            self.get_logger().info(
                f"recording {mode} to {self.bag.current_file} ({compression}, chunks of {self.bag.chunk_size} bytes"
                f" or {flush_period:g} s" + (f", split at {' or '.join(split)}" if split else "") + ")"
            )
            self.scan()

        @property
        def total(self) -> int:
            return self.bag.total

        # -- discovery
        def scan(self) -> None:
            for name, types in self.get_topic_names_and_types():
                if name in self.topics:
                    self.bag.update_qos(name, [_qos_dict(i.qos_profile) for i in self.get_publishers_info_by_topic(name)])
                    continue
                if name in self.skipped:
                    continue
                if self.wanted and name not in self.wanted:
                    continue
                if not self.wanted and any(p.startswith("_") for p in name.split("/")):  # hidden topics
                    continue
                if not self.unpublished and not self.count_publishers(name):
                    continue  # next scan: once it has a publisher, with that publisher's QoS
                if len(types) > 1:
                    self.get_logger().warning(f"{name} has several types {types}; recording {types[0]}")
                try:
                    self.subscribe(name, types[0])
                except Exception as exc:  # an unknown type must not stop the recording of the others
                    self.skipped.add(name)
                    self.get_logger().error(f"cannot record {name} ({types[0]}): {exc!r}")

        def subscribe(self, name: str, typename: str) -> None:
            cls = message_class(typename)
            text = self.schemas.msgdef(typename)
            infos = self.get_publishers_info_by_topic(name)
            offered = [_qos_dict(i.qos_profile) for i in infos]
            reliable = all(i.qos_profile.reliability != ReliabilityPolicy.BEST_EFFORT for i in infos)
            # Reliable publishers: KEEP_ALL, so a burst waits in DDS (flow control) instead of being
            # overwritten in a bounded queue before the executor takes it. Best effort: a deep queue.
            qos = QoSProfile(
                history=HistoryPolicy.KEEP_ALL if reliable else HistoryPolicy.KEEP_LAST, depth=DEPTH,
                durability=DurabilityPolicy.VOLATILE,
                reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            )
            topic = _Recorded(self.bag.add_topic(name, typename, text, offered), self.schemas.has_header(typename))
            topic.subscription = self.create_subscription(
                cls, name, lambda data, t=topic: self.on_message(t, data), qos, raw=True
            )
            self.topics[name] = topic
            self.get_logger().info(f"subscribed to {name} [{typename}]")

        def on_clock(self, data: bytes) -> None:
            stamp = cdr_stamp_ns(data)  # a rosgraph_msgs/Clock is one builtin_interfaces/Time
            if stamp is None:
                return
            self.clock_ns = stamp
            held, self.held = self.held, []
            for topic, message in held:
                self.write(topic, message, self.clock_ns)

        def on_message(self, topic: _Recorded, data: bytes) -> None:
            if self.finished:
                return
            if self.sim_time and self.clock_ns is None:
                self.held.append((topic, data))
                return
            now = self.get_clock().now().nanoseconds
            self.write(topic, data, now if self.clock_ns is None else max(now, self.clock_ns))

        def write(self, topic: _Recorded, data: bytes, log_ns: int) -> None:
            publish = cdr_stamp_ns(data) if topic.has_header else None
            self.bag.write(topic.entry, log_ns, data, publish if publish is not None else log_ns)

        def publish_diagnostics(self) -> None:
            from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

            msg = DiagnosticArray()
            msg.header.stamp = self.get_clock().now().to_msg()
            status = DiagnosticStatus(
                level=DiagnosticStatus.OK, name=f"{self.get_fully_qualified_name()}", hardware_id="",
                message=f"{self.bag.total} messages on {len(self.topics)} topics in {len(self.bag.files)} files",
            )
            status.values = [KeyValue(key=t.entry.name, value=str(t.entry.count)) for t in self.topics.values()]
            status.values.append(KeyValue(key="flushed_messages", value=str(self.bag.flushed)))
            status.values.append(KeyValue(key="files", value=str(len(self.bag.files))))
            status.values.append(KeyValue(key="held_messages", value=str(len(self.held))))
            msg.status = [status]
            self.diag_pub.publish(msg)

        # -- shutdown
        def finish(self) -> str:
            if self.finished:
                return ""
            for topic, data in self.held:  # no /clock came: at the node's time (0), not lost
                self.write(topic, data, self.get_clock().now().nanoseconds)
            self.held = []
            self.finished = True
            self.bag.close()
            bag = self.bag
            duration = bag.last_ns - (bag.first_ns or 0) if bag.total else 0
            per_topic = ", ".join(f"{t.entry.name}: {t.entry.count}" for t in self.topics.values()) or "no topics"
            where = bag.out / bag.files[0].path if len(bag.files) == 1 else f"{len(bag.files)} files in {bag.out}"
            return f"recorder: {bag.total} messages in {duration / 1e9:.2f} s to {where} ({per_topic})"

    return Recorder()


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from huhr_ros.executors import make_executor

    stop = []

    def on_signal(signum, _frame) -> None:
        stop.append(signum)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    try:
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # malformed --ros-args
        print(f"recorder: bad arguments: {exc}".splitlines()[0], file=sys.stderr)
        return 2
    node = None
    try:
        try:
            node = make_node(argv)
        except ParameterError as exc:
            print(f"recorder: {exc}", file=sys.stderr)
            return 2
        executor = make_executor()  # the events executor, as every other HUHR process (HUHR_EXECUTOR=single: rclpy's)
        executor.add_node(node)
        while not stop:
            executor.spin_once(timeout_sec=0.1)
        # Drain what DDS has already delivered: spin until the counts stop moving (at most 1 s).
        deadline = time.monotonic() + 1.0
        last = -1
        while node.total != last and time.monotonic() < deadline:
            last = node.total
            for _ in range(50):
                executor.spin_once(timeout_sec=0.01)
        summary = node.finish()
        node.get_logger().info(summary)
        return 0
    finally:
        if node is not None:
            node.finish()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


if __name__ == "__main__":
    sys.exit(main())
