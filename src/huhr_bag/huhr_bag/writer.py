"""Write a rosbag2 directory of MCAP files: chunked, split by size or duration, kill -9 tolerant.

``BagWriter`` is the storage half of the recorder (huhr_bag.recorder) and of
``huhr bag recover``; it knows nothing of ROS. A bag is a directory ``OUT`` holding
``OUT_0.mcap``, ``OUT_1.mcap``, ... and a rosbag2 ``metadata.yaml`` (version 9), the layout
``ros2 bag record -s mcap`` writes, so rosbag2, rosbags' ``AnyReader`` and the mcap tools read it.

Each MCAP file is self-contained: every topic's ``ros2msg`` schema and its channel are
registered in every file.

The fields, as rosbag2 Jazzy writes them (rosbag2_storage_mcap/src/mcap_storage.cpp,
rosbag2_cpp/src/rosbag2_cpp/writers/sequential_writer.cpp, rosbag2_storage/yaml.hpp)
    - MCAP header: profile ``ros2``; library the writer's name (``library``; rosbag2's is libmcap's
      own, ``libmcap 1.3.0`` in Jazzy, which no reader keys on).
    - Schema: the type name, encoding ``ros2msg``, the definition with its dependencies.
    - Channel: message encoding ``cdr``; metadata ``offered_qos_profiles`` (the YAML list of the
      publishers' QoS, ``[]`` when none is known) and ``topic_type_hash`` (``RIHS01_`` + 64 hex, the
      type description hash, or ``""`` when unknown).
    - Message: log time (reception), publish time (the caller's, e.g. the DDS source timestamp;
      the log time when none is given) and sequence (0 unless given, as rosbag2 writes it).
    - Metadata record ``rosbag2`` with the one key ``serialized_metadata``: the bag's metadata as in
      ``metadata.yaml`` without its top-level ``rosbag2_bagfile_information`` key. It is written
      when a file is opened (the bag so far) and again before it is closed (with this file's
      counts); the last one in a file is what rosbag2 reads, and in the last file it equals
      ``metadata.yaml``.
    - ``metadata.yaml`` (version 9): every key rosbag2 writes, in its order; ``custom_data`` is
      ``null`` when empty (yaml-cpp's ``~``) and ``ros_distro`` is what the caller passes
      (rosbag2 writes ``$ROS_DISTRO``, empty when it is unset).

Durability (what survives ``kill -9``)
    Messages are gathered in a chunk in memory. A chunk is compressed (zstd or lz4) and written
    when it reaches ``chunk_size`` bytes uncompressed, and whenever ``flush()`` is called (the
    recorder calls it every ``flush_period`` seconds). The file is written through: nothing sits
    in a user-space buffer, so once a chunk is written it is in the operating system and a
    killed process loses at most the chunk in progress, i.e. at most ``chunk_size`` bytes or
    ``flush_period`` seconds of messages, whichever comes first. Such a file lacks its summary
    and footer; ``huhr bag doctor`` reports it and ``huhr bag recover`` rewrites it.

Splitting (``ros2 bag record -b / -d``)
    ``max_bag_size`` (bytes, 0 = off): a file is closed once its size on disk reaches the limit.
    The chunk in progress counts once it is written, so a file can pass the limit by up to one
    compressed chunk plus its closing ``rosbag2`` record and summary; the chunk size is therefore
    capped at a quarter of the limit. What every file starts with (its ``rosbag2`` record, which
    lists every file so far, schemas and channels) counts too: a limit near that size gives files
    of one chunk each. ``max_bag_duration`` (seconds, 0 = off): a message whose log time lies that far or
    farther after the first message of the current file starts a new file. ``metadata.yaml`` is
    rewritten at every split, so a killed recording still describes the files it closed.
"""

from __future__ import annotations

import io
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.writer import CompressionType, Writer

COMPRESSIONS = ("zstd", "lz4", "none")
DEFAULT_CHUNK_SIZE = 1024 * 1024
MIN_CHUNK_SIZE = 1024
METADATA = "metadata.yaml"
METADATA_VERSION = 9
LIBRARY = "huhr_recorder"
PROFILE = "ros2"
RECORD_NAME = "rosbag2"
"""Name of the MCAP metadata record that holds the bag's metadata (rosbag2_storage_mcap)."""
RECORD_KEY = "serialized_metadata"
TYPE_HASH = re.compile(r"RIHS[0-9]{2}_[0-9a-f]{64}")
"""A type description hash as rosidl writes it (``RIHS01_`` + sha256 in hex for version 1)."""


def check_type_hash(type_hash: str) -> str:
    """``type_hash`` when it is ``""`` (unknown) or a ``RIHSnn_<64 hex>`` string; ValueError otherwise."""
    if type_hash and not TYPE_HASH.fullmatch(type_hash):
        raise ValueError(f"type hash must be '' or RIHS<2 digits>_<64 lowercase hex digits> (RIHS01_... in Jazzy), got {type_hash!r}")
    return type_hash


class _WriteThrough:
    """A file the MCAP writer writes straight to the OS (no user-space buffer to lose on kill -9)."""

    def __init__(self, path: Path) -> None:
        self._raw = io.FileIO(path, "wb")
        self._pos = 0

    def write(self, data: bytes) -> int:
        view = memoryview(data)
        while view:
            n = self._raw.write(view)
            view = view[n:]
            self._pos += n
        return len(data)

    def tell(self) -> int:
        return self._pos

    def flush(self) -> None:
        """Nothing is buffered here."""

    def close(self) -> None:
        self._raw.close()


@dataclass
class Topic:
    """One topic of a bag: its type, ros2msg definition, offered QoS, type hash and message count."""

    name: str
    typename: str
    msgdef: str
    offered_qos: list[dict[str, Any]]
    type_hash: str = ""
    """``RIHS01_<hex>`` (rosbag2's ``type_description_hash``), or ``""`` when unknown."""
    count: int = 0
    channel_id: int = 0  # in the file being written


@dataclass
class FileInfo:
    """One MCAP file of a bag, for metadata.yaml."""

    path: str
    start_ns: int = 0
    end_ns: int = 0
    count: int = 0


@dataclass
class _OpenFile:
    info: FileInfo
    stream: _WriteThrough
    writer: Any
    schema_ids: dict[str, int] = field(default_factory=dict)


def qos_yaml(offered: list[dict[str, Any]]) -> str:
    """The ``offered_qos_profiles`` text of an MCAP channel's metadata (rosbag2's format; ``[]`` for none)."""
    return yaml.safe_dump(list(offered), sort_keys=False)


class BagWriter:
    """A rosbag2 MCAP bag being written (module docstring). Not thread-safe."""

    def __init__(
        self,
        out: Path,
        *,
        compression: str = "zstd",
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        max_bag_size: int = 0,
        max_bag_duration: float = 0.0,
        library: str = LIBRARY,
        ros_distro: str = "",
        custom_data: Mapping[str, str] | None = None,
    ) -> None:
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {', '.join(COMPRESSIONS)}, got {compression!r}")
        if chunk_size < MIN_CHUNK_SIZE:
            raise ValueError(f"chunk_size must be >= {MIN_CHUNK_SIZE} bytes, got {chunk_size}")
        if max_bag_size < 0 or max_bag_duration < 0:
            raise ValueError("max_bag_size and max_bag_duration must be >= 0 (0: no splitting)")
        self.out = Path(out)
        self.compression = compression
        self.chunk_size = min(chunk_size, max(max_bag_size // 4, MIN_CHUNK_SIZE)) if max_bag_size else chunk_size
        self.max_bag_size = int(max_bag_size)
        self.max_bag_duration_ns = int(round(max_bag_duration * 1e9))
        self.library = library
        self.ros_distro = ros_distro
        self.custom_data = dict(custom_data or {})
        self.topics: dict[str, Topic] = {}
        self.files: list[FileInfo] = []
        self.total = 0
        self.flushed = 0  # messages known to be written to the OS
        self.first_ns: int | None = None
        self.last_ns = 0
        self.closed = False
        self.out.mkdir(parents=True, exist_ok=True)
        self._file: _OpenFile | None = None
        self._open()

    # -- topics
    def add_topic(
        self, name: str, typename: str, msgdef: str, offered_qos: Iterable[dict[str, Any]] = (), type_hash: str = "",
    ) -> Topic:
        """Register a topic (in the current file and in every later one).

        ``offered_qos``: the publishers' QoS (none for a topic the caller writes itself);
        ``type_hash``: ``RIHS01_<hex>`` when known, else ``""`` (ValueError when malformed)."""
        if name in self.topics:
            raise ValueError(f"topic {name} is already registered")
        topic = Topic(name, typename, msgdef, list(offered_qos), check_type_hash(type_hash))
        self.topics[name] = topic
        self._register(topic)
        return topic

    def update_topic(self, name: str, offered_qos: Iterable[dict[str, Any]] = (), type_hash: str = "") -> None:
        """Add QoS profiles offered by publishers seen later, and a type hash not known before
        (metadata.yaml; the next files: channels already written keep theirs)."""
        topic = self.topics[name]
        for qos in offered_qos:
            if qos not in topic.offered_qos:
                topic.offered_qos.append(qos)
        if not topic.type_hash:
            topic.type_hash = check_type_hash(type_hash)

    def _register(self, topic: Topic) -> None:
        f = self._file
        assert f is not None
        if topic.typename not in f.schema_ids:
            f.schema_ids[topic.typename] = f.writer.register_schema(topic.typename, "ros2msg", topic.msgdef.encode())
        topic.channel_id = f.writer.register_channel(
            topic.name, "cdr", f.schema_ids[topic.typename],
            metadata={"offered_qos_profiles": qos_yaml(topic.offered_qos), "topic_type_hash": topic.type_hash},
        )

    # -- messages
    def write(self, topic: Topic, log_ns: int, data: bytes, publish_ns: int | None = None, sequence: int = 0) -> None:
        """Add one serialized (CDR) message at log time ``log_ns``; its publish time is ``publish_ns``
        (the log time when None) and its sequence ``sequence``. Splits first when a limit says so."""
        if self.closed:
            raise ValueError("the bag is closed")
        f = self._file
        assert f is not None
        too_long = self.max_bag_duration_ns and log_ns - f.info.start_ns >= self.max_bag_duration_ns
        too_big = self.max_bag_size and f.stream.tell() >= self.max_bag_size
        if f.info.count and (too_long or too_big):
            self.split()
            f = self._file
            assert f is not None
        before = f.stream.tell()
        f.writer.add_message(topic.channel_id, log_ns, data, log_ns if publish_ns is None else publish_ns, sequence & 0xFFFFFFFF)
        topic.count += 1
        self.total += 1
        info = f.info
        info.start_ns = log_ns if info.count == 0 else min(info.start_ns, log_ns)
        info.end_ns = max(info.end_ns, log_ns)
        info.count += 1
        self.first_ns = log_ns if self.first_ns is None else min(self.first_ns, log_ns)
        self.last_ns = max(self.last_ns, log_ns)
        if f.stream.tell() != before:  # a chunk holding this message went out
            self.flushed = self.total

    def flush(self) -> None:
        """Write the chunk in progress now (bounds what a kill -9 loses, in time)."""
        if self._file is not None and not self.closed:
            self._file.writer.flush()
            self.flushed = self.total

    # -- files
    def _open(self) -> None:
        name = f"{self.out.resolve().name}_{len(self.files)}.mcap"
        info = FileInfo(name)
        self.files.append(info)
        stream = _WriteThrough(self.out / name)
        kind = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}[self.compression]
        writer = Writer(stream, chunk_size=self.chunk_size, compression=kind)
        writer.start(profile=PROFILE, library=self.library)
        self._file = _OpenFile(info, stream, writer)
        self._write_record()
        for topic in self.topics.values():
            self._register(topic)

    def _finish_file(self) -> None:
        f = self._file
        assert f is not None
        self._write_record()
        f.writer.finish()
        f.stream.close()
        self.flushed = self.total
        self._file = None

    def split(self) -> None:
        """Close the current file (summary, index, footer) and go on in the next one."""
        self._finish_file()
        self.write_metadata()
        self._open()

    def close(self) -> None:
        """Finish the current file and write metadata.yaml. Idempotent."""
        if self.closed:
            return
        self.closed = True
        self._finish_file()
        self.write_metadata()

    @property
    def current_file(self) -> Path | None:
        return self.out / self._file.info.path if self._file is not None else None

    def metadata(self, files: list[FileInfo]) -> dict[str, Any]:
        """The bag's rosbag2 metadata (version 9) over ``files``."""
        return metadata_dict(list(self.topics.values()), files, ros_distro=self.ros_distro, custom_data=self.custom_data)

    def _write_record(self) -> None:
        """The ``rosbag2`` metadata record of the file being written: the bag up to and with this file."""
        f = self._file
        assert f is not None
        info = self.metadata(self.files)["rosbag2_bagfile_information"]
        f.writer.add_metadata(RECORD_NAME, {RECORD_KEY: yaml.safe_dump(info, sort_keys=False)})

    def write_metadata(self) -> None:
        """metadata.yaml for the files closed so far (and the one in progress, once closed)."""
        done = self.files if self.closed else self.files[:-1]
        write_yaml(self.out, self.metadata(done))


def metadata_dict(
    topics: list[Topic], files: list[FileInfo], ros_distro: str = "", custom_data: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """rosbag2 metadata (version 9) of a bag of MCAP files: the keys of rosbag2_storage/yaml.hpp, in its order."""
    counted = [f for f in files if f.count]
    start = min((f.start_ns for f in counted), default=0)
    end = max((f.end_ns for f in counted), default=0)
    total = sum(f.count for f in files)
    info = {
        "version": METADATA_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": total,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t.name, "type": t.typename, "serialization_format": "cdr",
                    "offered_qos_profiles": t.offered_qos, "type_description_hash": t.type_hash,
                },
                "message_count": t.count,
            }
            for t in topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f.path for f in files],
        "files": [
            {
                "path": f.path,
                "starting_time": {"nanoseconds_since_epoch": f.start_ns},
                "duration": {"nanoseconds": f.end_ns - f.start_ns},
                "message_count": f.count,
            }
            for f in files
        ],
        "custom_data": dict(custom_data) if custom_data else None,  # yaml-cpp writes an empty map as ~
        "ros_distro": ros_distro,
    }
    return {"rosbag2_bagfile_information": info}


def write_yaml(out: Path, metadata: dict[str, Any]) -> Path:
    """Write ``metadata`` (metadata_dict's) to ``out/metadata.yaml`` atomically (a kill mid-write leaves the previous one)."""
    path = Path(out) / METADATA
    tmp = path.with_name(METADATA + ".tmp")
    tmp.write_text(yaml.safe_dump(metadata, sort_keys=False))
    tmp.replace(path)
    return path

