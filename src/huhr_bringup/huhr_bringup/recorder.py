"""A minimal, lossless MCAP recorder: a stand-in for `ros2 bag record` where rosbag2 is not installed.

    python -m huhr_bringup.recorder --ros-args -p output:=bags/runs/x -p topics:="[/huhr/hip_efforts]"

Every message is taken from a serialized (raw) subscription and its CDR bytes are written unchanged
into `<output>/<basename>_0.mcap` (chunked, zstd / lz4 / none), with one `ros2msg` schema per type
that carries its dependencies, so the file decodes without the message packages. On SIGINT or
SIGTERM it finishes the MCAP and writes a rosbag2 `metadata.yaml`, so that the directory opens with
`ros2 bag info`, rosbags' `AnyReader` and the mcap tools alike.

Parameters: `output` (directory, required, must not exist or be empty), `topics` (string array;
empty: every topic in the graph, re-scanned every 0.5 s), `compression` (`zstd`, `lz4`, `none`).
Per-topic received counts go to /diagnostics at 1 Hz.
"""

from __future__ import annotations

import importlib
import signal
import struct
import sys
import time
from pathlib import Path

import yaml

COMPRESSIONS = ("zstd", "lz4", "none")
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


def header_stamp_ns(data: bytes) -> int | None:
    """builtin_interfaces/Time of a leading std_msgs/Header, read straight from the CDR bytes."""
    if len(data) < 12:
        return None
    fmt = "<iI" if data[1] & 1 else ">iI"
    sec, nanosec = struct.unpack_from(fmt, data, 4)
    return sec * 1_000_000_000 + nanosec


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


class _Topic:
    def __init__(self, name: str, typename: str, channel_id: int, has_header: bool, qos: list[dict]) -> None:
        self.name = name
        self.typename = typename
        self.channel_id = channel_id
        self.has_header = has_header
        self.qos = qos
        self.count = 0
        self.subscription = None


def make_node(argv: list[str]):
    """Build the recorder node (after rclpy.init). Raises ParameterError on bad parameters."""
    from mcap.writer import CompressionType, Writer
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
            except (ParameterException, TypeError, ValueError) as exc:
                raise ParameterError(f"bad parameter: {exc}") from None
            if not output:
                raise ParameterError("parameter 'output' is required (-p output:=DIR)")
            if compression not in COMPRESSIONS:
                raise ParameterError(f"compression must be one of {', '.join(COMPRESSIONS)}, got {compression!r}")
            self.out = Path(output)
            if self.out.exists() and (not self.out.is_dir() or any(self.out.iterdir())):
                raise ParameterError(f"output {output} exists and is not an empty directory")
            try:  # `-p topics:=[]` arrives as an unset (None) parameter
                self.wanted = {self.resolve_topic_name(t) for t in (topics or []) if t}
            except Exception as exc:  # an invalid topic name
                raise ParameterError(f"bad topic name in 'topics' {list(topics)}: {str(exc).splitlines()[0]}") from None
            self.out.mkdir(parents=True, exist_ok=True)
            self.file_name = f"{self.out.resolve().name}_0.mcap"
            self.stream = open(self.out / self.file_name, "wb")  # noqa: SIM115 (closed in finish)
            kind = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
            self.writer = Writer(self.stream, compression=kind[compression])
            self.writer.start(profile="ros2", library="huhr_recorder")
            self.compression = compression
            self.schemas = Schemas()
            self.schema_ids: dict[str, int] = {}
            self.topics: dict[str, _Topic] = {}
            self.skipped: set[str] = set()
            self.first_ns: int | None = None
            self.last_ns = 0
            self.total = 0
            self.finished = False
            from diagnostic_msgs.msg import DiagnosticArray

            self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
            wall = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(SCAN_PERIOD_S, self.scan, clock=wall)
            self.create_timer(DIAGNOSTICS_PERIOD_S, self.publish_diagnostics, clock=wall)
            mode = ", ".join(sorted(self.wanted)) if self.wanted else "every topic"
            self.get_logger().info(f"recording {mode} to {self.out / self.file_name} ({compression})")
            self.scan()

        # -- discovery
        def scan(self) -> None:
            for name, types in self.get_topic_names_and_types():
                if name in self.topics or name in self.skipped:
                    continue
                if self.wanted and name not in self.wanted:
                    continue
                if not self.wanted and any(p.startswith("_") for p in name.split("/")):  # hidden topics
                    continue
                if len(types) > 1:
                    self.get_logger().warning(f"{name} has several types {types}; recording {types[0]}")
                try:
                    self.subscribe(name, types[0])
                except Exception as exc:  # an unknown type must not stop the recording of the others
                    self.skipped.add(name)
                    self.get_logger().error(f"cannot record {name} ({types[0]}): {exc!r}")

        def subscribe(self, name: str, typename: str) -> None:
            cls = message_class(typename)
            if typename not in self.schema_ids:
                text = self.schemas.msgdef(typename)
                self.schema_ids[typename] = self.writer.register_schema(typename, "ros2msg", text.encode())
            infos = self.get_publishers_info_by_topic(name)
            offered = [_qos_dict(i.qos_profile) for i in infos]
            reliable = all(i.qos_profile.reliability != ReliabilityPolicy.BEST_EFFORT for i in infos)
            qos = QoSProfile(
                history=HistoryPolicy.KEEP_LAST, depth=DEPTH, durability=DurabilityPolicy.VOLATILE,
                reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            )
            qos_text = yaml.safe_dump(offered, sort_keys=False) if offered else ""
            channel = self.writer.register_channel(
                name, "cdr", self.schema_ids[typename], metadata={"offered_qos_profiles": qos_text}
            )
            topic = _Topic(name, typename, channel, self.schemas.has_header(typename), offered)
            topic.subscription = self.create_subscription(
                cls, name, lambda data, t=topic: self.on_message(t, data), qos, raw=True
            )
            self.topics[name] = topic
            self.get_logger().info(f"subscribed to {name} [{typename}]")

        def on_message(self, topic: _Topic, data: bytes) -> None:
            if self.finished:
                return
            now = self.get_clock().now().nanoseconds or time.time_ns()
            publish = header_stamp_ns(data) if topic.has_header else None
            self.writer.add_message(topic.channel_id, now, data, publish if publish is not None else now, topic.count)
            topic.count += 1
            self.total += 1
            if self.first_ns is None:
                self.first_ns = now
            self.first_ns = min(self.first_ns, now)
            self.last_ns = max(self.last_ns, now)

        def publish_diagnostics(self) -> None:
            from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

            msg = DiagnosticArray()
            msg.header.stamp = self.get_clock().now().to_msg()
            status = DiagnosticStatus(
                level=DiagnosticStatus.OK, name=f"{self.get_fully_qualified_name()}", hardware_id="",
                message=f"{self.total} messages on {len(self.topics)} topics",
            )
            status.values = [KeyValue(key=t.name, value=str(t.count)) for t in self.topics.values()]
            msg.status = [status]
            self.diag_pub.publish(msg)

        # -- shutdown
        def finish(self) -> str:
            if self.finished:
                return ""
            self.finished = True
            self.writer.finish()
            self.stream.close()
            start = self.first_ns or 0
            duration = self.last_ns - start if self.total else 0
            info = {
                "version": 9,
                "storage_identifier": "mcap",
                "duration": {"nanoseconds": duration},
                "starting_time": {"nanoseconds_since_epoch": start},
                "message_count": self.total,
                "topics_with_message_count": [
                    {
                        "topic_metadata": {
                            "name": t.name, "type": t.typename, "serialization_format": "cdr",
                            "offered_qos_profiles": t.qos, "type_description_hash": "",
                        },
                        "message_count": t.count,
                    }
                    for t in self.topics.values()
                ],
                "compression_format": "",
                "compression_mode": "",
                "relative_file_paths": [self.file_name],
                "files": [
                    {
                        "path": self.file_name,
                        "starting_time": {"nanoseconds_since_epoch": start},
                        "duration": {"nanoseconds": duration},
                        "message_count": self.total,
                    }
                ],
                "custom_data": {},
                "ros_distro": "jazzy",
            }
            (self.out / "metadata.yaml").write_text(
                yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False)
            )
            per_topic = ", ".join(f"{t.name}: {t.count}" for t in self.topics.values()) or "no topics"
            return (
                f"recorder: {self.total} messages in {duration / 1e9:.2f} s to {self.out / self.file_name} ({per_topic})"
            )

    return Recorder()


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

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
        executor = SingleThreadedExecutor()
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
