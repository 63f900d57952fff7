"""A minimal, lossless MCAP recorder: a stand-in for `ros2 bag record` where rosbag2 is not installed.

    python -m huhr_bag.recorder --ros-args -p output:=bags/runs/x -p topics:="[/huhr/hip_efforts]"

Every message is taken from a serialized (raw) subscription and its CDR bytes are written unchanged
into `<output>/<basename>_0.mcap`, `_1.mcap`, ... (chunked, zstd / lz4 / none), with one `ros2msg`
schema per type that carries its dependencies, so the file decodes without the message packages,
and each channel's `offered_qos_profiles` (in the MCAP channel metadata and in metadata.yaml). On
SIGINT or SIGTERM it finishes the MCAP (summary, index, footer) and writes a rosbag2
`metadata.yaml`, so that the directory opens with `ros2 bag info`, rosbags' `AnyReader` and the
mcap tools alike. Storage, splitting and what survives `kill -9`: huhr_bag.writer.

Parameters (the scene's topics: /robot_description, /tf_static, /tf, `<ns>/planes` and
`<ns>/thrust_markers`, in the recorder's namespace; with `scene` true a live topic of one of those
names is not recorded):

| name | default | meaning |
| --- | --- | --- |
| `output` | `huhr_YYYY_MM_DD-HH_MM_SS` | bag directory, must not exist or be empty (default: in the working directory) |
| `topics` | `[]` | topics to record; empty: every topic in the graph, re-scanned every 0.5 s |
| `include_unpublished_topics` | `false` | also subscribe to topics nobody publishes yet (`ros2 bag record --include-unpublished-topics`) |
| `compression` | `zstd` | chunk compression: `zstd`, `lz4` or `none` |
| `max_bag_size` | `0` | split when a file reaches this many bytes (`ros2 bag record -b`); 0: never |
| `max_bag_duration` | `0.0` | split when a file spans this many seconds (`ros2 bag record -d`); 0: never |
| `chunk_size` | `1048576` | bytes (uncompressed) gathered before a chunk is compressed and written |
| `flush_period` | `1.0` | s (steady clock): the chunk in progress is written at least this often; 0: only by size |
| `scene` | `false` | also write the 3-D scene derived from what is recorded (docs/scene.md); huhr run sets it |
| `params_file` | the installed parameter file | the robot the scene's URDF and frames come from |
| `scenario` | empty | scenario name or file of the plane markers; empty: none |

As `ros2 bag record` does, a topic is subscribed to once it has a publisher, whose QoS and type
description hash (`RIHS01_...`, from rclpy's endpoint info; empty when the publishers do not agree
or give none) are then known; publishers seen later add theirs to metadata.yaml. Each message's
publish time is the DDS source timestamp its publisher set, as rosbag2 writes it (under
`use_sim_time` too: then it is wall time while the log time is sim time); where the middleware
gives none, the header stamp of a stamped type, else the log time. Its sequence is 0, as rosbag2
writes it. `ros_distro` in the metadata is `$ROS_DISTRO` (apt's setup.bash sets it); where it is
unset (the PyPI wheels set nothing) it is written empty, as rosbag2 writes it, with a warning, since
the distro cannot be told from the environment. Log times are the node's clock: with
`use_sim_time`, /clock time. A message that comes before the first /clock message is held and
written with that message's time, so that log times never jump back to 0 (a recorder restarted
mid-run sees messages before /clock; `ros2 bag record --use-sim-time` drops them instead); held messages
still unwritten at shutdown are written with time 0, so nothing is lost. After `kill -9` at most
the chunk in progress is lost: at most `chunk_size` bytes or `flush_period` seconds of messages.
Per-topic recorded counts, the number of messages written to disk (`flushed_messages`) and of
those held for the first /clock (`held_messages`) go to /diagnostics at 1 Hz.
"""

from __future__ import annotations

import inspect
import json
import os
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import rclpy
from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.type_hash import TypeHash
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosgraph_msgs.msg import Clock as ClockMsg

from huhr_bag.errors import RecorderParameterError
from huhr_bag.msgtools import message_class
from huhr_bag.scene import Scene
from huhr_bag.writer import COMPRESSIONS, DEFAULT_CHUNK_SIZE, MIN_CHUNK_SIZE, BagWriter, Topic
from huhr_core.errors import HuhrError
from huhr_core.params import default_params_file, load_params
from huhr_core.scenario import load_scenario
from huhr_ros.executors import make_executor
from huhr_ros.msgs import cdr_stamp_ns

NODE_NAME = "recorder"
NAMESPACE = "/huhr"
DEPTH = 1000
SCAN_PERIOD_S = 0.5
DIAGNOSTICS_PERIOD_S = 1.0
DRAIN_S = 1.0
"""At shutdown, wall seconds at most spent taking in what DDS has already delivered."""


# --- message definitions (rosbags typestore) -------------------------------------------------


class Schemas:
    """ros2msg schema text for a type, with its dependencies, from rosbags' Jazzy store.

    Types missing from the store (huhr_msgs, or any other package of the workspace) are
    registered from the `.msg` files in that package's share directory.
    """

    def __init__(self) -> None:
        self.store = get_typestore(Stores.ROS2_JAZZY)
        self._tried: set[str] = set()

    def _register_package(self, pkg: str) -> None:
        if pkg in self._tried:
            return
        self._tried.add(pkg)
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
        """The ros2msg text of a type with its dependencies; KeyError when it is nowhere to be found."""
        self._ensure(typename, set())
        text, _ = self.store.generate_msgdef(typename, ros_version=2)
        return text

    def type_hash(self, typename: str) -> str:
        """The type's ``RIHS01_...`` hash from the type description rosidl installs next to its
        definition (``share/<pkg>/msg/<Name>.json``); ``""`` where there is none. For topics the
        recorder writes itself, which have no publisher whose endpoint info says it."""
        try:
            pkg, kind, name = typename.split("/")
            path = Path(get_package_share_directory(pkg)) / kind / f"{name}.json"
            hashes = json.loads(path.read_text())["type_hashes"]
        except (PackageNotFoundError, OSError, ValueError, KeyError, TypeError):
            return ""
        return next((h.get("hash_string", "") for h in hashes if h.get("type_name") == typename), "")

    def has_header(self, typename: str) -> bool:
        """Whether the type's first field is a std_msgs/Header (its stamp is the publish time where DDS gives none)."""
        fields = self.store.fielddefs[typename][1]
        return bool(fields) and fields[0][0] == "header" and fields[0][1][1] == "std_msgs/msg/Header"


def _named_types(desc: Any) -> list[str]:
    """The message type names a rosbags field descriptor refers to."""
    kind, rest = desc
    if kind == Nodetype.NAME:
        return [rest]
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        return _named_types(rest[0])
    return []


def _qos_dict(qos: QoSProfile) -> dict[str, Any]:
    """A QoS profile as rosbag2 writes it in ``offered_qos_profiles``."""

    def dur(d: Any) -> dict[str, int]:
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


def type_hash_text(type_hash: TypeHash) -> str:
    """``RIHS01_<hex>`` for a version-1 hash, ``""`` for an unset or unknown one (rosbag2's type_hash_to_string)."""
    if type_hash.version != 1 or len(type_hash.value) != 32:
        return ""
    return f"RIHS01_{type_hash.value.hex()}"


def topic_type_hash(infos: list[Any]) -> str:
    """The type hash the publishers of a topic agree on, ``""`` when none gives one or two differ
    (rosbag2_transport's type_description_hash_for_topic)."""
    hashes = {type_hash_text(i.topic_type_hash) for i in infos} - {""}
    return hashes.pop() if len(hashes) == 1 else ""


def ros_distro() -> str:
    """``$ROS_DISTRO``, ``""`` when unset (what rosbag2 then writes)."""
    return os.environ.get("ROS_DISTRO", "")


class _WithInfo:
    """A subscription callback that takes ``(message, message_info)``.

    rclpy passes the message info (a dict with ``source_timestamp``, ``received_timestamp``,
    ``publication_sequence_number``, ``reception_sequence_number``) to a callback whose signature
    takes two arguments. Its SingleThreadedExecutor calls ``callback(msg, info)``; the Jazzy
    EventsExecutor (rclpy 7.1) calls ``callback((msg, info))``. This object declares the
    two-argument signature and accepts both calls."""

    __signature__ = inspect.Signature([
        inspect.Parameter("msg", inspect.Parameter.POSITIONAL_ONLY),
        inspect.Parameter("info", inspect.Parameter.POSITIONAL_ONLY),
    ])

    def __init__(self, on_message: Any) -> None:
        self.on_message = on_message

    def __call__(self, *args: Any) -> None:
        msg, info = args if len(args) == 2 else args[0]
        self.on_message(msg, info)


# --- parameters ------------------------------------------------------------------------------


@dataclass(frozen=True)
class RecorderConfig:
    """The recorder's parameters, checked (the table of the module docstring)."""

    output: Path
    topics: frozenset[str]
    """The resolved names of the topics to record; empty: every topic in the graph."""
    include_unpublished_topics: bool
    compression: str
    max_bag_size: int
    max_bag_duration: float
    chunk_size: int
    flush_period: float
    use_sim_time: bool
    scene: bool = False
    """Write the 3-D scene topics (huhr_bag.scene) derived from what is recorded."""
    params_file: str = ""
    """The robot parameter file the scene's URDF and frames come from."""
    scenario: str = ""
    """The scenario of the plane markers; empty: none."""


def _number(node: Node, name: str, default: float, kind: type) -> Any:
    """A numeric parameter that accepts `:=2` and `:=2.0` alike (dynamic typing, checked here)."""
    value = node.declare_parameter(name, default, ParameterDescriptor(dynamic_typing=True)).value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RecorderParameterError(f"parameter {name!r} must be a number, got {value!r}")
    if kind is int and float(value) != int(value):
        raise RecorderParameterError(f"parameter {name!r} must be a whole number of bytes, got {value!r}")
    if value < 0:
        raise RecorderParameterError(f"parameter {name!r} must be >= 0, got {value!r}")
    return kind(value)


def read_config(node: Node) -> RecorderConfig:
    """Declare the recorder's parameters on ``node`` and check them; RecorderParameterError (one line) on a bad one."""
    try:
        output = node.declare_parameter("output", "").value
        topics = node.declare_parameter("topics", [""], ParameterDescriptor(type=ParameterType.PARAMETER_STRING_ARRAY)).value
        compression = node.declare_parameter("compression", "zstd").value
        unpublished = bool(node.declare_parameter("include_unpublished_topics", False).value)
        max_bag_size = _number(node, "max_bag_size", 0, int)
        max_bag_duration = _number(node, "max_bag_duration", 0.0, float)
        chunk_size = _number(node, "chunk_size", DEFAULT_CHUNK_SIZE, int)
        flush_period = _number(node, "flush_period", 1.0, float)
        scene = bool(node.declare_parameter("scene", False).value)
        params_file = str(node.declare_parameter("params_file", str(default_params_file())).value)
        scenario = str(node.declare_parameter("scenario", "").value)
    except (ParameterException, TypeError, ValueError) as exc:
        raise RecorderParameterError(f"bad parameter: {exc}") from None
    if not output:  # as `ros2 bag record` names it (rosbag2_YYYY_MM_DD-HH_MM_SS), in the working directory
        output = time.strftime("huhr_%Y_%m_%d-%H_%M_%S")
    if compression not in COMPRESSIONS:
        raise RecorderParameterError(f"compression must be one of {', '.join(COMPRESSIONS)}, got {compression!r}")
    if chunk_size < MIN_CHUNK_SIZE:
        raise RecorderParameterError(f"parameter 'chunk_size' must be >= {MIN_CHUNK_SIZE} bytes, got {chunk_size}")
    if 0 < max_bag_size < 4 * MIN_CHUNK_SIZE:
        raise RecorderParameterError(f"parameter 'max_bag_size' must be 0 or >= {4 * MIN_CHUNK_SIZE} bytes, got {max_bag_size}")
    out = Path(output)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise RecorderParameterError(f"output {output} exists and is not an empty directory")
    try:  # `-p topics:=[]` arrives as an unset (None) parameter
        wanted = frozenset(node.resolve_topic_name(t) for t in (topics or []) if t)
    except Exception as exc:  # an invalid topic name
        raise RecorderParameterError(f"bad topic name in 'topics' {list(topics)}: {str(exc).splitlines()[0]}") from None
    return RecorderConfig(
        output=out,
        topics=wanted,
        include_unpublished_topics=unpublished,
        compression=compression,
        max_bag_size=max_bag_size,
        max_bag_duration=max_bag_duration,
        chunk_size=chunk_size,
        flush_period=flush_period,
        use_sim_time=bool(node.get_parameter("use_sim_time").value),
        scene=scene,
        params_file=params_file,
        scenario=scenario,
    )


def make_scene(cfg: RecorderConfig, namespace: str, store: Any) -> Scene | None:
    """The scene of ``cfg`` (None with ``scene`` false); RecorderParameterError (one line) on a bad
    parameter file or scenario."""
    if not cfg.scene:
        return None
    try:
        params = load_params(cfg.params_file)
        scenario = load_scenario(cfg.scenario) if cfg.scenario else None
    except HuhrError as exc:
        raise RecorderParameterError(f"scene: {exc}") from None
    return Scene(params, scenario, namespace, store=store)


# --- the node --------------------------------------------------------------------------------


class _Recorded:
    """A recorded topic: its bag entry, subscription and whether its messages carry a Header."""

    def __init__(self, entry: Topic, has_header: bool) -> None:
        self.entry = entry
        self.has_header = has_header
        self.subscription: Any = None


class Recorder(Node):
    """The recorder node (module docstring). Construct after rclpy.init; raises RecorderParameterError
    on a bad parameter, before anything is written."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME, namespace=NAMESPACE)
        self.cfg = read_config(self)
        self.schemas = Schemas()
        self.scene = make_scene(self.cfg, self.get_namespace(), self.schemas.store)
        self.bag = self._open_bag()
        self.derived: dict[str, Topic] = self._add_scene_topics()
        """The scene topics written here (huhr_bag.scene), by name."""
        self.scene_started = False
        self.topics: dict[str, _Recorded] = {}
        self.skipped: set[str] = set()
        """Topics that cannot be recorded (an unknown type): not tried again."""
        self.finished = False
        self.clock_ns: int | None = None
        """The latest /clock time (sim time only); None until the first /clock message."""
        self.held: list[tuple[_Recorded, bytes, int]] = []
        """Messages that came before the first /clock (sim time only), with their topic and source time."""
        if self.cfg.use_sim_time:
            self._subscribe_clock()
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._start_timers()
        self.get_logger().info(self._start_line())
        self.scan()

    @property
    def total(self) -> int:
        """Messages written so far."""
        return self.bag.total

    # -- setup
    def _add_scene_topics(self) -> dict[str, Topic]:
        if self.scene is None:
            return {}
        return {name: self.bag.add_topic(name, typename, msgdef, qos, self.schemas.type_hash(typename))
                for name, typename, msgdef, qos in self.scene.topics()}

    def _open_bag(self) -> BagWriter:
        cfg = self.cfg
        distro = ros_distro()
        if not distro:
            self.get_logger().warning("ROS_DISTRO is not set: ros_distro in the bag's metadata is empty")
        return BagWriter(
            cfg.output, compression=cfg.compression, chunk_size=cfg.chunk_size, max_bag_size=cfg.max_bag_size,
            max_bag_duration=cfg.max_bag_duration, ros_distro=distro,
        )

    def _subscribe_clock(self) -> None:
        """Its own /clock subscription: the time source's callback may run after a message's."""
        clock_qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE)
        self.create_subscription(ClockMsg, "/clock", self.on_clock, clock_qos, raw=True)

    def _start_timers(self) -> None:
        """Discovery, diagnostics and flushing run on the steady clock (also under sim time)."""
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(SCAN_PERIOD_S, self.scan, clock=wall)
        self.create_timer(DIAGNOSTICS_PERIOD_S, self.publish_diagnostics, clock=wall)
        if self.cfg.flush_period > 0:
            self.create_timer(self.cfg.flush_period, self.bag.flush, clock=wall)

    def _start_line(self) -> str:
        cfg = self.cfg
        mode = ", ".join(sorted(cfg.topics)) if cfg.topics else "every topic"
        split = []
        if cfg.max_bag_size:
            split.append(f"{cfg.max_bag_size} bytes")
        if cfg.max_bag_duration:
            split.append(f"{cfg.max_bag_duration:g} s")
        return (
            f"recording {mode} to {self.bag.current_file} ({cfg.compression}, chunks of {self.bag.chunk_size} bytes"
            f" or {cfg.flush_period:g} s" + (f", split at {' or '.join(split)}" if split else "") + ")"
        )

    # -- discovery
    def scan(self) -> None:
        """Subscribe to the topics to record that have come up; add the QoS of new publishers of the recorded ones."""
        for name, types in self.get_topic_names_and_types():
            if name in self.topics:
                infos = self.get_publishers_info_by_topic(name)
                self.bag.update_topic(name, [_qos_dict(i.qos_profile) for i in infos], topic_type_hash(infos))
            elif name in self.derived and name not in self.skipped and self._wants(name):
                self.skipped.add(name)
                self.get_logger().warning(f"not recording the live {name}: this bag's {name} is derived (parameter scene; "
                                          "set scene:=false to record a bringup's own)")
            elif name not in self.skipped and self._wants(name):
                self._try_subscribe(name, types)

    def _wants(self, name: str) -> bool:
        """Whether to subscribe to ``name`` now (not yet recorded)."""
        if self.cfg.topics:
            if name not in self.cfg.topics:
                return False
        elif any(p.startswith("_") for p in name.split("/")):  # hidden topics
            return False
        # Without a publisher: at a later scan, once it has one, with that publisher's QoS.
        return self.cfg.include_unpublished_topics or bool(self.count_publishers(name))

    def _try_subscribe(self, name: str, types: list[str]) -> None:
        if len(types) > 1:
            self.get_logger().warning(f"{name} has several types {types}; recording {types[0]}")
        try:
            self.subscribe(name, types[0])
        except Exception as exc:  # an unknown type must not stop the recording of the others
            self.skipped.add(name)
            self.get_logger().error(f"cannot record {name} ({types[0]}): {exc!r}")

    def subscribe(self, name: str, typename: str) -> None:
        """Add ``name`` to the bag and subscribe to it (raw CDR) with a QoS that matches its publishers."""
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
        entry = self.bag.add_topic(name, typename, text, offered, topic_type_hash(infos))
        topic = _Recorded(entry, self.schemas.has_header(typename))
        callback = _WithInfo(lambda data, info, t=topic: self.on_message(t, data, info))
        topic.subscription = self.create_subscription(cls, name, callback, qos, raw=True)
        self.topics[name] = topic
        self.get_logger().info(f"subscribed to {name} [{typename}]")

    # -- messages
    def on_clock(self, data: bytes) -> None:
        stamp = cdr_stamp_ns(data)  # a rosgraph_msgs/Clock is one builtin_interfaces/Time
        if stamp is None:
            return
        self.clock_ns = stamp
        held, self.held = self.held, []
        for topic, message, source_ns in held:
            self.write(topic, message, self.clock_ns, source_ns)

    def on_message(self, topic: _Recorded, data: bytes, info: dict[str, Any]) -> None:
        if self.finished:
            return
        source_ns = int(info.get("source_timestamp") or 0)
        if self.cfg.use_sim_time and self.clock_ns is None:
            self.held.append((topic, data, source_ns))
            return
        now = self.get_clock().now().nanoseconds
        self.write(topic, data, now if self.clock_ns is None else max(now, self.clock_ns), source_ns)

    def write(self, topic: _Recorded, data: bytes, log_ns: int, source_ns: int = 0) -> None:
        """Write one message at log time ``log_ns``. Its publish time is ``source_ns``, the DDS source
        timestamp; where that is 0 (none given), its header stamp if it has one, else the log time."""
        publish = source_ns or (cdr_stamp_ns(data) if topic.has_header else None)
        self.bag.write(topic.entry, log_ns, data, publish if publish is not None else log_ns)
        if self.scene is not None:
            self._write_scene(topic.entry.name, data, log_ns)

    def _write_scene(self, name: str, data: bytes, log_ns: int) -> None:
        """The scene's static messages before the first recorded one, then what ``name``'s message gives."""
        assert self.scene is not None
        derived = [] if self.scene_started else self.scene.static(log_ns)
        self.scene_started = True
        try:
            derived += self.scene.derive(name, data)
        except Exception as exc:  # a message the scene cannot read must not stop the recording
            self.get_logger().error(f"scene: cannot derive from a {name} message: {exc!r}", throttle_duration_sec=5.0)
        for d in derived:
            self.bag.write(self.derived[d.topic], log_ns, d.data, d.stamp_ns)

    # -- diagnostics
    def publish_diagnostics(self) -> None:
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.status = [self._status()]
        self.diag_pub.publish(msg)

    def _status(self) -> DiagnosticStatus:
        """Per-topic recorded counts, flushed_messages, files and held_messages."""
        bag = self.bag
        status = DiagnosticStatus(
            level=DiagnosticStatus.OK, name=f"{self.get_fully_qualified_name()}", hardware_id="",
            message=f"{bag.total} messages on {len(self.topics)} topics in {len(bag.files)} files",
        )
        status.values = [KeyValue(key=t.entry.name, value=str(t.entry.count)) for t in self.topics.values()]
        status.values.append(KeyValue(key="flushed_messages", value=str(bag.flushed)))
        status.values.append(KeyValue(key="files", value=str(len(bag.files))))
        status.values.append(KeyValue(key="held_messages", value=str(len(self.held))))
        return status

    # -- shutdown
    def finish(self) -> str:
        """Write what is held, close the bag and return the summary line; "" when already finished."""
        if self.finished:
            return ""
        for topic, data, source_ns in self.held:  # no /clock came: at the node's time (0), not lost
            self.write(topic, data, self.get_clock().now().nanoseconds, source_ns)
        self.held = []
        self.finished = True
        self.bag.close()
        return self._summary()

    def _summary(self) -> str:
        bag = self.bag
        duration = bag.last_ns - (bag.first_ns or 0) if bag.total else 0
        per_topic = ", ".join(f"{t.entry.name}: {t.entry.count}" for t in self.topics.values()) or "no topics"
        where = bag.out / bag.files[0].path if len(bag.files) == 1 else f"{len(bag.files)} files in {bag.out}"
        return f"recorder: {bag.total} messages in {duration / 1e9:.2f} s to {where} ({per_topic})"


# --- the process -----------------------------------------------------------------------------


def _drain(executor: Executor, node: Recorder) -> None:
    """Take in what DDS has already delivered: spin until the counts stop moving (at most DRAIN_S)."""
    deadline = time.monotonic() + DRAIN_S
    last = -1
    while node.total != last and time.monotonic() < deadline:
        last = node.total
        for _ in range(50):
            executor.spin_once(timeout_sec=0.01)


def main(argv: list[str] | None = None) -> int:
    """Record until SIGINT or SIGTERM, then finish the bag: exit 0; 2 on bad arguments or parameters (one line)."""
    argv = list(sys.argv if argv is None else argv)
    stop: list[int] = []

    def on_signal(signum: int, _frame: Any) -> None:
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
            node = Recorder()
        except RecorderParameterError as exc:
            print(f"recorder: {exc}", file=sys.stderr)
            return 2
        executor = make_executor()  # the events executor, as every other HUHR process (HUHR_EXECUTOR=single: rclpy's)
        executor.add_node(node)
        while not stop:
            executor.spin_once(timeout_sec=0.1)
        _drain(executor, node)
        node.get_logger().info(node.finish())
        return 0
    finally:
        if node is not None:
            node.finish()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


if __name__ == "__main__":
    sys.exit(main())
