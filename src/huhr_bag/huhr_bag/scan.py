"""Read a possibly damaged rosbag2 MCAP bag record by record, and say what is wrong with it.

``scan_file`` walks one MCAP file with mcap's ``StreamReader`` (chunks kept whole, then opened
and CRC-checked one by one), so that it gets every message of every intact chunk and stops
cleanly at the first record it cannot frame. ``diagnose`` does that for every file of a bag
directory and compares what it found with ``metadata.yaml`` and with each file's summary.

Damage reported (each a line naming the file and what is wrong):

- a file that is empty, or not MCAP (bad magic);
- a file not finalized: no data end, summary or footer (its writer was killed);
- a truncated record (typically the last chunk of a killed writer), and where;
- a chunk whose data does not decompress or fails its CRC;
- a summary whose statistics disagree with the messages the chunks hold;
- ``metadata.yaml`` missing, unreadable, listing files that are missing, not listing files
  that are there, or counting other numbers of messages (per topic, per file, in all).

A path that is neither an MCAP file nor a directory holding ``metadata.yaml`` or ``.mcap``
files is not a bag: ``NotABagError``.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.exceptions import EndOfFile
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, DataEnd, Footer, Message, Schema, Statistics
from mcap.stream_reader import StreamReader, breakup_chunk

from huhr_bag.errors import BagError, NotABagError
from huhr_bag.writer import METADATA

__all__ = ["BagError", "Diagnosis", "FileScan", "MessageSink", "NotABagError", "bag_files", "diagnose", "scan_file"]

MAGIC = bytes((137, 77, 67, 65, 80, 48, 13, 10))


@dataclass
class FileScan:
    """What one MCAP file holds, as far as it can be read."""

    path: Path
    size: int = 0
    problems: list[str] = field(default_factory=list)
    schemas: dict[int, Any] = field(default_factory=dict)
    channels: dict[int, Any] = field(default_factory=dict)
    counts: Counter = field(default_factory=Counter)  # channel id -> intact messages
    chunks: int = 0
    broken_chunks: int = 0
    finalized: bool = False
    statistics: Any = None
    start_ns: int | None = None
    end_ns: int | None = None

    @property
    def message_count(self) -> int:
        return sum(self.counts.values())

    def topic_counts(self) -> Counter:
        out: Counter = Counter()
        for cid, n in self.counts.items():
            out[self.channels[cid].topic] += n
        return out


MessageSink = Callable[[Any, Any, Any], None]
"""Called as sink(schema or None, channel, message) for every intact message, in file order."""


def _record_name(path: Path, pos: int, size: int) -> str:
    """'chunk at byte 123 (4567 bytes announced, 89 present)' for a record that does not fit."""
    with path.open("rb") as f:
        f.seek(pos)
        head = f.read(9)
    if len(head) < 9:
        return f"record header at byte {pos} ({len(head)} of 9 bytes present)"
    opcode, length = head[0], int.from_bytes(head[1:], "little")
    try:
        name = Opcode(opcode).name.lower().replace("_", " ")
    except ValueError:
        name = f"record of unknown opcode 0x{opcode:02x}"
    return f"{name} at byte {pos} ({length} bytes announced, {max(size - pos - 9, 0)} present)"


def scan_file(path: Path, sink: MessageSink | None = None) -> FileScan:
    """Scan one MCAP file (module docstring). Raises NotABagError when it is not MCAP at all."""
    scan = FileScan(Path(path), size=Path(path).stat().st_size)
    name = scan.path.name
    with scan.path.open("rb") as f:
        if f.read(len(MAGIC)) != MAGIC:
            raise NotABagError(f"{path}: is not an MCAP file (it does not start with the MCAP magic)")
        reader = StreamReader(f, skip_magic=True, emit_chunks=True, record_size_limit=max(scan.size, 1))
        records = reader.records
        data_end = False
        orphans: Counter = Counter()  # channel id -> messages on a channel no record defines

        def message(msg: Any) -> None:
            channel = scan.channels.get(msg.channel_id)
            if channel is None:
                orphans[msg.channel_id] += 1
                return
            scan.counts[msg.channel_id] += 1
            scan.start_ns = msg.log_time if scan.start_ns is None else min(scan.start_ns, msg.log_time)
            scan.end_ns = msg.log_time if scan.end_ns is None else max(scan.end_ns, msg.log_time)
            if sink is not None:
                sink(scan.schemas.get(channel.schema_id), channel, msg)

        while True:
            pos = f.tell()
            try:
                record = next(records)
            except StopIteration:
                break
            except Exception as exc:  # any record that cannot be framed or parsed ends the readable part
                if pos >= scan.size:
                    scan.problems.append(
                        f"{name}: not finalized: it ends after byte {pos} with no "
                        + ("summary or footer" if data_end else "data end, summary or footer")
                        + " (its writer was stopped without closing it, e.g. kill -9)"
                    )
                else:
                    what = _record_name(scan.path, pos, scan.size)
                    why = "the file ends inside it" if isinstance(exc, EndOfFile) or not str(exc) else str(exc)
                    scan.problems.append(f"{name}: truncated or corrupt {what}: {why}")
                break
            if isinstance(record, Schema):
                scan.schemas.setdefault(record.id, record)
            elif isinstance(record, Channel):
                scan.channels.setdefault(record.id, record)
            elif isinstance(record, Chunk):
                scan.chunks += 1
                try:
                    inner = breakup_chunk(record, validate_crc=True)
                except Exception as exc:  # a bad CRC, or data that does not decompress
                    scan.broken_chunks += 1
                    scan.problems.append(f"{name}: chunk at byte {pos} is corrupt ({type(exc).__name__}: {exc}); its messages are lost")
                    continue
                for r in inner:
                    if isinstance(r, Schema):
                        scan.schemas.setdefault(r.id, r)
                    elif isinstance(r, Channel):
                        scan.channels.setdefault(r.id, r)
                    elif isinstance(r, Message):
                        message(r)
            elif isinstance(record, Message) and not data_end:
                message(record)
            elif isinstance(record, DataEnd):
                data_end = True
            elif isinstance(record, Statistics):
                scan.statistics = record
            elif isinstance(record, Footer):
                tail = f.read(len(MAGIC))
                if tail != MAGIC:
                    scan.problems.append(f"{name}: the footer is not followed by the closing MCAP magic")
                else:
                    scan.finalized = True
                break
    for cid, n in sorted(orphans.items()):
        scan.problems.append(f"{name}: {n} messages on channel {cid}, which no channel record defines; they are lost")
    _check_statistics(scan)
    return scan


def _check_statistics(scan: FileScan) -> None:
    stats = scan.statistics
    if stats is None:
        if scan.finalized:
            scan.problems.append(f"{scan.path.name}: the summary has no statistics record")
        return
    for cid, n in sorted(stats.channel_message_counts.items()):
        held = scan.counts.get(cid, 0)
        if n != held:
            topic = scan.channels[cid].topic if cid in scan.channels else f"channel {cid}"
            scan.problems.append(f"{scan.path.name}: count mismatch on {topic}: the summary says {n} messages, the chunks hold {held}")
    if stats.chunk_count != scan.chunks:
        scan.problems.append(f"{scan.path.name}: the summary says {stats.chunk_count} chunks, the file holds {scan.chunks}")


@dataclass
class Diagnosis:
    """What a bag holds and what is wrong with it."""

    bag: Path
    files: list[FileScan] = field(default_factory=list)
    metadata: dict[str, Any] | None = None
    problems: list[str] = field(default_factory=list)

    @property
    def healthy(self) -> bool:
        return not self.problems

    def topic_counts(self) -> Counter:
        out: Counter = Counter()
        for f in self.files:
            out.update(f.topic_counts())
        return out

    @property
    def message_count(self) -> int:
        return sum(f.message_count for f in self.files)

    def topic_types(self) -> dict[str, str]:
        types: dict[str, str] = {}
        for f in self.files:
            for ch in f.channels.values():
                schema = f.schemas.get(ch.schema_id)
                types.setdefault(ch.topic, schema.name if schema is not None else "?")
        return types


def _file_order(path: Path) -> tuple[int, str]:
    m = re.search(r"_(\d+)\.mcap$", path.name)
    return (int(m.group(1)) if m else 1 << 30, path.name)


def bag_files(bag: Path) -> tuple[list[Path], dict[str, Any] | None, list[str]]:
    """The MCAP files of a bag directory (listed ones first), its metadata and the problems found."""
    problems: list[str] = []
    meta_path = bag / METADATA
    on_disk = sorted(bag.glob("*.mcap"), key=_file_order)
    if not meta_path.is_file() and not on_disk:
        hint = f" (a run directory? its bag is {bag / 'bag'})" if (bag / "bag" / METADATA).is_file() else ""
        raise NotABagError(f"{bag}: not a bag: the directory holds neither {METADATA} nor .mcap files{hint}")
    info: dict[str, Any] | None = None
    listed: list[Path] = []
    if not meta_path.is_file():
        problems.append(f"{METADATA}: missing (the recording was not closed, or the file was removed)")
    else:
        try:
            doc = yaml.safe_load(meta_path.read_text())
            info = doc["rosbag2_bagfile_information"]
            storage = info.get("storage_identifier", "")
            if storage != "mcap":
                raise NotABagError(f"{meta_path}: storage_identifier is {storage!r}; these tools read 'mcap' bags only")
            listed = [bag / Path(p).name for p in info["relative_file_paths"]]
        except NotABagError:
            raise
        except (yaml.YAMLError, TypeError, KeyError, AttributeError) as exc:
            problems.append(f"{METADATA}: unreadable ({type(exc).__name__}: {exc})".replace("\n", " "))
            info = None
    for p in listed:
        if not p.is_file():
            problems.append(f"{METADATA}: lists {p.name}, which is missing")
    extra = [p for p in on_disk if p not in listed]
    if info is not None:
        for p in extra:
            problems.append(f"{METADATA}: does not list {p.name}, which is in the bag")
    files = [p for p in listed if p.is_file()] + extra
    return files, info, problems


def diagnose(path: Path, sink: MessageSink | None = None, before_file: Callable[[Path], None] | None = None) -> Diagnosis:
    """Scan a bag directory or a single MCAP file; ``sink`` gets every intact message and
    ``before_file(path)`` is called before each file (recover splits its output alike)."""
    path = Path(path)
    if not path.exists():
        raise NotABagError(f"{path}: no such file or directory")
    d = Diagnosis(path)
    if path.is_file():
        files: list[Path] = [path]
    else:
        files, d.metadata, d.problems = bag_files(path)
    for p in files:
        if before_file is not None:
            before_file(p)
        if p.stat().st_size == 0:
            d.problems.append(f"{p.name}: empty (0 bytes)")
            continue
        try:
            scan = scan_file(p, sink)
        except NotABagError:
            if path.is_file():
                raise
            d.problems.append(f"{p.name}: not an MCAP file (bad magic)")
            continue
        d.files.append(scan)
        d.problems.extend(scan.problems)
    if d.metadata is not None:
        _check_metadata(d)
    return d


def _check_metadata(d: Diagnosis) -> None:
    info = d.metadata or {}
    held = d.topic_counts()
    try:
        listed = {e["topic_metadata"]["name"]: int(e["message_count"]) for e in info.get("topics_with_message_count", [])}
        for topic, n in listed.items():
            if held.get(topic, 0) != n:
                d.problems.append(f"{METADATA}: count mismatch on {topic}: it says {n} messages, the files hold {held.get(topic, 0)}")
        for topic in sorted(set(held) - set(listed)):
            d.problems.append(f"{METADATA}: does not list topic {topic} ({held[topic]} messages in the files)")
        total = int(info.get("message_count", -1))
        if total != d.message_count:
            d.problems.append(f"{METADATA}: message_count is {total}, the files hold {d.message_count}")
        by_name = {f.path.name: f for f in d.files}
        for entry in info.get("files", []):
            scan = by_name.get(Path(entry["path"]).name)
            if scan is not None and int(entry["message_count"]) != scan.message_count:
                d.problems.append(
                    f"{METADATA}: count mismatch on {scan.path.name}: it says {entry['message_count']} messages,"
                    f" the file holds {scan.message_count}"
                )
    except (TypeError, KeyError, ValueError, AttributeError) as exc:
        d.problems.append(f"{METADATA}: malformed ({type(exc).__name__}: {exc})")
