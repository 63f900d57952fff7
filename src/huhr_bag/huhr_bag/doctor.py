"""``huhr bag doctor | recover | info``: check, repair and describe a rosbag2 MCAP bag.

    huhr bag doctor BAG              what is damaged; exit 0 healthy, 1 damaged, 2 not a bag
    huhr bag recover BAG [--out DIR] rewrite every intact message into a new, finalized bag
    huhr bag info BAG                files, duration, topics with types, counts and QoS

BAG is a bag directory (``metadata.yaml`` + ``.mcap`` files, as the recorder and ``ros2 bag
record -s mcap`` write) or a single ``.mcap`` file. The checks are huhr_bag.scan's;
recover writes with huhr_bag.writer: one output file per input file, each message with its
log time, publish time and sequence number unchanged, schemas and channel metadata (offered QoS,
type hash) copied from the damaged file, and a fresh ``metadata.yaml`` and ``rosbag2`` metadata
records, whose ``ros_distro`` and ``custom_data`` are the input's (its ``metadata.yaml``, else the
``rosbag2`` record of its first file). What a killed recorder had not yet
written (its last chunk) is gone; everything before it comes back.
"""

from __future__ import annotations

import argparse
import datetime
from collections import Counter
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import yaml
from mcap.records import Metadata
from mcap.stream_reader import StreamReader

from huhr_bag.errors import BagError, NotABagError
from huhr_bag.scan import Diagnosis, diagnose
from huhr_bag.scene import Derived
from huhr_bag.writer import COMPRESSIONS, RECORD_KEY, RECORD_NAME, TYPE_HASH, BagWriter

__all__ = ["BagError", "Derive", "NotABagError", "RecoverResult", "add_commands", "doctor", "info_lines", "recover"]

HEALTHY, DAMAGED = 0, 1


def _summary(d: Diagnosis) -> str:
    counts = d.topic_counts()
    files = len(d.files)
    return f"{d.message_count} messages on {len(counts)} topics in {files} file{'s' if files != 1 else ''}"


def doctor(path: Path) -> tuple[int, list[str]]:
    """(exit status, report lines): 0 healthy, 1 damaged. Raises NotABagError (exit 2)."""
    d = diagnose(Path(path))
    if d.healthy:
        return HEALTHY, [f"{path}: healthy ({_summary(d)})"]
    lines = [f"{path}: damaged ({len(d.problems)} problem{'s' if len(d.problems) != 1 else ''})"]
    lines += [f"  {p}" for p in d.problems]
    counts = d.topic_counts()
    lines.append(f"  intact: {_summary(d)}" + (" (" + ", ".join(f"{t}: {n}" for t, n in sorted(counts.items())) + ")" if counts else ""))
    lines.append(f"  to rewrite what is intact: huhr bag recover {path}")
    return DAMAGED, lines


@dataclass
class RecoverResult:
    """What ``recover`` wrote."""

    out: Path
    counts: Counter = field(default_factory=Counter)
    skipped: Counter = field(default_factory=Counter)  # topic -> messages that could not be copied (no schema)
    files: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)  # of the input
    derived: set[str] = field(default_factory=set)  # topics the ``derive`` hook added


def _default_out(path: Path) -> Path:
    stem = path.stem if path.is_file() else path.name
    return path.parent / f"{stem}_recovered"


def _meta_qos(d: Diagnosis) -> dict[str, list[dict[str, Any]]]:
    out: dict[str, list[dict[str, Any]]] = {}
    try:
        for entry in (d.metadata or {}).get("topics_with_message_count", []):
            qos = entry["topic_metadata"].get("offered_qos_profiles", [])
            if isinstance(qos, str):
                qos = yaml.safe_load(qos) or []
            out[entry["topic_metadata"]["name"]] = list(qos)
    except (TypeError, KeyError, AttributeError, yaml.YAMLError):
        pass
    return out


def _meta_hashes(d: Diagnosis) -> dict[str, str]:
    out: dict[str, str] = {}
    try:
        for entry in (d.metadata or {}).get("topics_with_message_count", []):
            out[entry["topic_metadata"]["name"]] = str(entry["topic_metadata"].get("type_description_hash") or "")
    except (TypeError, KeyError, AttributeError):
        pass
    return out


def _channel_hash(channel: Any, fallback: str) -> str:
    """The channel's ``topic_type_hash``, else the metadata's; ``""`` when neither is a well-formed hash."""
    for text in ((channel.metadata or {}).get("topic_type_hash", ""), fallback):
        if TYPE_HASH.fullmatch(text or ""):
            return text
    return ""


def _record_info(path: Path) -> dict[str, Any]:
    """The bag metadata in the last ``rosbag2`` metadata record of an MCAP file that can be read,
    as far as the file can be read; {} when there is none."""
    info: dict[str, Any] = {}
    try:
        with path.open("rb") as f:
            for record in StreamReader(f, emit_chunks=True, record_size_limit=max(path.stat().st_size, 1)).records:
                if isinstance(record, Metadata) and record.name == RECORD_NAME:
                    loaded = yaml.safe_load(record.metadata.get(RECORD_KEY, "") or "")
                    info = loaded if isinstance(loaded, dict) else info
    except Exception:  # a damaged file: what was read before the damage stands
        pass
    return info


def _bag_info(d: Diagnosis) -> tuple[str, dict[str, str]]:
    """(ros_distro, custom_data) of the bag: its metadata.yaml's, else its first file's rosbag2 record's."""
    info = d.metadata if d.metadata is not None else (_record_info(d.files[0].path) if d.files else {})
    distro = info.get("ros_distro") if isinstance(info, dict) else None
    custom = info.get("custom_data") if isinstance(info, dict) else None
    custom = {str(k): str(v) for k, v in custom.items()} if isinstance(custom, dict) else {}
    return (distro if isinstance(distro, str) else ""), custom


def _channel_qos(channel: Any, fallback: list[dict[str, Any]]) -> list[dict[str, Any]]:
    text = (channel.metadata or {}).get("offered_qos_profiles", "")
    try:
        qos = yaml.safe_load(text) if text else None
    except yaml.YAMLError:
        qos = None
    return list(qos) if isinstance(qos, list) else list(fallback)


class Derive(Protocol):
    """A hook of ``recover`` that adds topics: their (name, type, ros2msg text, offered QoS), and after
    each copied message the messages it derives from it (huhr_bag.scene_cmd)."""

    def topics(self) -> list[tuple[str, str, str, list[dict[str, Any]]]]: ...

    def __call__(self, topic: str, typename: str, msgdef: str, data: bytes, log_ns: int) -> list[Derived]: ...


def recover(path: Path, out: Path | None = None, compression: str = "zstd", derive: Derive | None = None,
            library: str = "huhr bag recover", exclude: Collection[str] = ()) -> RecoverResult:
    """Rewrite every intact message of the bag at ``path`` into a new bag (module docstring); with
    ``derive``, add what it derives, each at the log time of the message it comes from; the topics
    in ``exclude`` are left out (counted as skipped)."""
    path = Path(path)
    if compression not in COMPRESSIONS:
        raise BagError(f"--compression must be one of {', '.join(COMPRESSIONS)}, got {compression!r}")
    first = diagnose(path)  # raises NotABagError before anything is written
    out = Path(out) if out is not None else _default_out(path)
    if out.resolve() == path.resolve() or path.resolve() in out.resolve().parents:
        raise BagError(f"{out}: the recovered bag must not be written into the bag it recovers ({path})")
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise BagError(f"{out}: exists and is not an empty directory; choose another --out")
    meta_qos, meta_hashes = _meta_qos(first), _meta_hashes(first)
    distro, custom = _bag_info(first)
    writer = BagWriter(out, compression=compression, library=library, ros_distro=distro, custom_data=custom)
    result = RecoverResult(out, problems=list(first.problems))
    types: dict[str, str] = {}
    for name, typename, msgdef, qos in derive.topics() if derive is not None else ():
        writer.add_topic(name, typename, msgdef, qos)
        result.derived.add(name)

    def topic_for(schema: Any, channel: Any):
        if channel.topic in exclude:
            return None
        if channel.topic in writer.topics:
            return writer.topics[channel.topic]
        if schema is None or schema.encoding != "ros2msg" or channel.message_encoding != "cdr":
            return None
        types[channel.topic] = schema.name
        qos = _channel_qos(channel, meta_qos.get(channel.topic, []))
        type_hash = _channel_hash(channel, meta_hashes.get(channel.topic, ""))
        return writer.add_topic(channel.topic, schema.name, schema.data.decode(), qos, type_hash)

    def sink(schema: Any, channel: Any, msg: Any) -> None:
        topic = topic_for(schema, channel)
        if topic is None or (schema is not None and schema.name != topic.typename):
            result.skipped[channel.topic] += 1
            return
        writer.write(topic, msg.log_time, msg.data, msg.publish_time, msg.sequence)
        result.counts[channel.topic] += 1
        for d in derive(channel.topic, topic.typename, topic.msgdef, msg.data, msg.log_time) if derive is not None else ():
            writer.write(writer.topics[d.topic], msg.log_time, d.data, d.stamp_ns)
            result.counts[d.topic] += 1

    def before_file(_p: Path) -> None:
        if writer.files[-1].count:
            writer.split()

    try:
        d = diagnose(path, sink=sink, before_file=before_file)
        for scan in d.files:  # topics whose channel survived without any message
            for channel in scan.channels.values():
                if channel.topic not in writer.topics:
                    topic_for(scan.schemas.get(channel.schema_id), channel)
    finally:
        writer.close()
    result.files = [f.path for f in writer.files]
    return result


def _time(ns: int) -> str:
    if ns > 10**18:  # wall (epoch) time
        return datetime.datetime.fromtimestamp(ns / 1e9, tz=datetime.timezone.utc).isoformat(timespec="milliseconds")
    return f"{ns / 1e9:.3f} s"


def _qos_text(qos: list[dict[str, Any]]) -> str:
    if not qos:
        return "no publisher QoS"
    parts = []
    for q in qos:
        parts.append(f"{q.get('reliability', '?')}/{q.get('durability', '?')}/{q.get('history', '?')} {q.get('depth', '?')}")
    return ", ".join(sorted(set(parts)))


def info_lines(path: Path) -> list[str]:
    """``huhr bag info``: what the bag holds, read from its files (and its metadata's QoS)."""
    path = Path(path)
    d = diagnose(path)
    starts = [f.start_ns for f in d.files if f.start_ns is not None]
    ends = [f.end_ns for f in d.files if f.end_ns is not None]
    start, end = (min(starts), max(ends)) if starts else (0, 0)
    meta_qos = _meta_qos(d)
    lines = [f"bag:       {path}  ({'healthy' if d.healthy else f'DAMAGED: {len(d.problems)} problems, see huhr bag doctor'})"]
    size = sum(f.size for f in d.files)
    lines.append(f"files:     {len(d.files)}, {size / 1e6:.2f} MB: " + ", ".join(f"{f.path.name} ({f.message_count})" for f in d.files))
    lines.append(f"duration:  {(end - start) / 1e9:.3f} s  (start {_time(start)}, end {_time(end)})")
    lines.append(f"messages:  {d.message_count}")
    counts, types = d.topic_counts(), d.topic_types()
    qos: dict[str, list[dict[str, Any]]] = dict(meta_qos)
    for f in d.files:
        for ch in f.channels.values():
            qos.setdefault(ch.topic, _channel_qos(ch, []))
    width = max((len(t) for t in types), default=0)
    twidth = max((len(t) for t in types.values()), default=0)
    lines.append(f"topics:    {len(types)}")
    for topic in sorted(types):
        lines.append(f"  {topic:{width}s}  {types[topic]:{twidth}s}  {counts.get(topic, 0):7d} msgs  {_qos_text(qos.get(topic, []))}")
    return lines


# --- the command line ----------------------------------------------------------------------------


def _cmd_doctor(args: argparse.Namespace) -> int:
    status, lines = doctor(Path(args.bag))
    print("\n".join(lines))
    return status


def _cmd_recover(args: argparse.Namespace) -> int:
    result = recover(Path(args.bag), Path(args.out) if args.out else None, compression=args.compression)
    total = sum(result.counts.values())
    print(f"huhr bag recover: {total} messages on {len(result.counts)} topics -> {result.out} ({', '.join(result.files)})")
    for topic, n in sorted(result.counts.items()):
        print(f"  {topic}: {n}")
    for topic, n in sorted(result.skipped.items()):
        print(f"  {topic}: {n} messages not copied (no ros2msg schema / cdr channel)")
    if result.problems:
        print(f"  the input had {len(result.problems)} problem(s); first: {result.problems[0]}")
    status, lines = doctor(result.out)
    print(lines[0])
    return status


def _cmd_info(args: argparse.Namespace) -> int:
    print("\n".join(info_lines(Path(args.bag))))
    return 0


def add_commands(bs: Any) -> None:
    """Add ``doctor``, ``recover`` and ``info`` to the ``huhr bag`` subparsers (huhr_bag.cli)."""
    d = bs.add_parser("doctor", help="report what is damaged: exit 0 healthy, 1 damaged, 2 not a bag")
    d.add_argument("bag", help="bag directory or .mcap file")
    d.set_defaults(func=_cmd_doctor)
    r = bs.add_parser("recover", help="rewrite every intact message into a new, finalized bag")
    r.add_argument("bag", help="bag directory or .mcap file")
    r.add_argument("--out", default=None, help="output bag directory (default: BAG_recovered next to BAG)")
    r.add_argument("--compression", default="zstd", help="chunk compression of the output: zstd, lz4 or none")
    r.set_defaults(func=_cmd_recover)
    i = bs.add_parser("info", help="files, duration, topics with types, message counts and QoS")
    i.add_argument("bag", help="bag directory or .mcap file")
    i.set_defaults(func=_cmd_info)
