"""A recorded HUHR run read back from its bag, step by step: what ``huhr replay`` feeds and compares.

A *run bag* is a rosbag2 directory of MCAP files (``metadata.yaml`` + ``*.mcap``, as the recorder
writes it). ``huhr replay`` also accepts the run directory that holds it (``huhr run --out DIR``
writes ``DIR/bag``), and reads the run's scenario from ``scenario.yaml`` in the bag directory or
in the run directory.

Messages are taken as recorded (CDR bytes), grouped by topic:

- *stepped* topics (a std_msgs/Header whose stamp is the control step t_k): keyed by stamp;
- ``/clock``: keyed by the time it carries;
- the operator's ``desired_yaw`` (no stamp): kept with its log time, the recorder's sim clock
  when the message came in. The recorder logs wall time when its sim clock still reads 0; such a
  log time is read as t = 0.

A bag holding a sim-time reset (stamps of a topic going back) is read from its last reset on.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.reader import make_reader

from huhr_bag.errors import BagError
from huhr_bag.msgtools import header_stamp_ns, message_class
from huhr_core.errors import HuhrError
from huhr_core.graph import CONTROLLER_OUTPUTS, OPERATOR, SENSORS

INPUTS = SENSORS
"""The sensor topics the controller nodes take (relative names), in the order the bridge publishes
them each step (huhr_core.graph); the replays send them so."""
OUTPUTS = CONTROLLER_OUTPUTS
"""What the four controller nodes publish."""
CLOCK = "/clock"
WALL_TIME_NS = 10**17
"""A log time beyond this (about 3 years of sim time) is wall time: the recorder's sim clock read 0."""


@dataclass
class RunBag:
    """The messages of one recorded run, by relative topic name."""

    path: Path
    """The bag directory."""
    run_dir: Path | None
    """The directory above it when that is a ``huhr run`` output (holds scenario.yaml)."""
    namespace: str
    types: dict[str, str] = field(default_factory=dict)
    """Relative topic -> type name (``huhr_msgs/msg/GaitMode``), for the topics read."""
    stepped: dict[str, dict[int, bytes]] = field(default_factory=dict)
    """Relative topic -> stamp (ns) -> CDR bytes (the last message of a stamp)."""
    clock: dict[int, bytes] = field(default_factory=dict)
    operator: list[tuple[int, str, bytes]] = field(default_factory=list)
    """(log time ns, relative topic, CDR bytes) of the unstamped operator messages, in log order."""
    duplicates: dict[str, int] = field(default_factory=dict)
    """Messages of a stepped topic whose stamp was already seen (after the last reset)."""

    @property
    def steps(self) -> list[int]:
        """The stamps of the control steps: those of the IMU, and of every /clock tick of the run
        (the bridge ticks each step, also through a sensor dropout, when the nodes' watchdogs
        act on the ticks alone)."""
        imu = self.stepped.get("imu", {})
        if not imu:
            return []
        first, last = min(imu), max(imu)
        return sorted(set(imu) | {s for s in self.clock if first <= s <= last})

    def sensed(self, stamp: int) -> bool:
        """Whether step ``stamp`` has an IMU sample (not a tick of a sensor dropout)."""
        return stamp in self.stepped.get("imu", {})

    def file_near(self, name: str) -> Path | None:
        """``name`` in the bag directory, else in the run directory, else None."""
        for d in (self.path, self.run_dir):
            if d is not None and (d / name).is_file():
                return d / name
        return None


def resolve(path: str | Path) -> tuple[Path, Path | None]:
    """(bag directory, run directory or None) of a bag or run directory; raises BagError."""
    p = Path(path)
    if not p.exists():
        raise BagError(f"{p}: no such bag (a directory with metadata.yaml and .mcap files, or a run directory with bag/)")
    if p.is_file():
        if p.suffix == ".mcap" or p.name == "metadata.yaml":
            p = p.parent
        else:
            raise BagError(f"{p}: not a bag (give the bag directory, with metadata.yaml and .mcap files)")
    if not _has_bag_files(p) and _has_bag_files(p / "bag"):
        return p / "bag", p
    if not _has_bag_files(p):
        raise BagError(f"{p}: not a bag: no metadata.yaml or .mcap file in it")
    parent = p.parent if (p.parent / "scenario.yaml").is_file() else None
    return p, parent


def _has_bag_files(d: Path) -> bool:
    return d.is_dir() and ((d / "metadata.yaml").is_file() or any(d.glob("*.mcap")))


def mcap_files(bag: Path) -> list[Path]:
    """The bag's MCAP files: those metadata.yaml lists (in order), else every ``*.mcap``, sorted."""
    meta = bag / "metadata.yaml"
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
            names = info.get("relative_file_paths") or [f["path"] for f in info.get("files", [])]
        except (yaml.YAMLError, KeyError, TypeError) as exc:
            raise BagError(f"{meta}: not a rosbag2 metadata file ({type(exc).__name__})") from None
        files = [bag / n for n in names]
        missing = [f for f in files if not f.is_file()]
        if missing:
            raise BagError(f"{missing[0]}: listed in {meta} but missing")
        if files:
            return files
    files = sorted(bag.glob("*.mcap"), key=lambda f: (len(f.name), f.name))
    if not files:
        raise BagError(f"{bag}: no .mcap file")
    return files


def read_run(path: str | Path, namespace: str | None = None) -> RunBag:
    """Read a run bag (or run directory); raises BagError naming the file on any problem."""
    bag, run_dir = resolve(path)
    records = list(_records(mcap_files(bag)))
    ns = namespace.rstrip("/") if namespace else _namespace(records, bag)
    run = RunBag(path=bag, run_dir=run_dir, namespace=ns)
    wanted = {f"{ns}/{t}": t for t in (*INPUTS, *OPERATOR, *OUTPUTS)}
    per_topic: dict[str, list[tuple[int, int, bytes]]] = defaultdict(list)  # (index, stamp, data)
    operator: list[tuple[int, int, str, bytes]] = []
    for index, (topic, typename, log_time, data) in enumerate(records):
        if topic == CLOCK:
            per_topic[CLOCK].append((index, _clock_ns(data, topic, bag), data))
            run.types[CLOCK] = typename
        elif topic in wanted:
            rel = wanted[topic]
            run.types[rel] = typename
            if rel in OPERATOR:
                operator.append((index, log_time, rel, data))
            else:
                stamp = header_stamp_ns(decode(run, rel, data))
                if stamp is None:
                    raise BagError(f"{bag}: {topic} ({typename}) has no header stamp")
                per_topic[rel].append((index, stamp, data))
    if not per_topic.get("imu"):
        raise BagError(f"{bag}: no {ns}/imu messages: not a recorded HUHR run (topics: {_topic_list(records)})")
    reset_at = 0  # file index of the last sim-time reset of the IMU
    for rel, items in per_topic.items():
        start = 0
        for i in range(1, len(items)):
            if items[i][1] < items[i - 1][1]:
                start = i
        if rel == "imu" and start:
            reset_at = items[start][0]
        kept: dict[int, bytes] = {}
        for _, stamp, data in items[start:]:
            if stamp in kept:
                run.duplicates[rel] = run.duplicates.get(rel, 0) + 1
            kept[stamp] = data
        if rel == CLOCK:
            run.clock = kept
        else:
            run.stepped[rel] = kept
    run.operator = [(lt if lt < WALL_TIME_NS else 0, rel, data) for index, lt, rel, data in operator if index > reset_at]
    return run


def _records(files: list[Path]):
    """(topic, type, log time, CDR) of every message, in file order; BagError on damage."""
    for f in files:
        try:
            with open(f, "rb") as stream:
                reader = make_reader(stream, validate_crcs=True)
                for schema, channel, message in reader.iter_messages(log_time_order=False):
                    typename = schema.name if schema is not None else ""
                    yield channel.topic, typename, message.log_time, bytes(message.data)
        except OSError as exc:
            raise BagError(f"{f}: cannot be read: {exc.strerror or exc}") from None
        except Exception as exc:  # mcap's errors, zstd/lz4 errors, struct errors of a damaged file
            text = str(exc).splitlines()[0] if str(exc) else ""
            raise BagError(f"{f}: damaged or not an MCAP file ({type(exc).__name__}{': ' + text if text else ''});"
                           " `huhr bag doctor` tells more") from None


def _namespace(records: list[tuple], bag: Path) -> str:
    found = sorted({t[: -len("/imu")] for t, typename, *_ in records if t.endswith("/imu") and typename == "sensor_msgs/msg/Imu"})
    if not found:
        raise BagError(f"{bag}: no sensor_msgs/msg/Imu topic: not a recorded HUHR run (topics: {_topic_list(records)})")
    if len(found) > 1:
        raise BagError(f"{bag}: several robots ({', '.join(found)}); pick one with --namespace")
    return found[0]


def _topic_list(records: list[tuple]) -> str:
    names = sorted({r[0] for r in records})
    return ", ".join(names[:12]) + (", ..." if len(names) > 12 else "") if names else "none"


def _clock_ns(data: bytes, topic: str, bag: Path) -> int:
    # rclpy and the message packages: local, so that the module imports without ROS (huhr bag, the CLI)
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock

    try:
        msg = deserialize_message(data, Clock)
    except Exception:
        raise BagError(f"{bag}: a {topic} message does not decode as rosgraph_msgs/msg/Clock") from None
    return int(msg.clock.sec) * 1_000_000_000 + int(msg.clock.nanosec)


def decode(run: RunBag, topic: str, data: bytes):
    """The CDR bytes of a topic of the run as an rclpy message (the installed type)."""
    from rclpy.serialization import deserialize_message  # local: the module imports without ROS

    try:
        return deserialize_message(data, message_class(run.types[topic]))
    except HuhrError:
        raise
    except Exception:
        raise BagError(f"{run.path}: a {run.namespace}/{topic} message does not decode as the installed {run.types[topic]}"
                       " (recorded with another message definition?)") from None
