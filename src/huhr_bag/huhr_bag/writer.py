"""Write a rosbag2 directory of MCAP files: chunked, split by size or duration, kill -9 tolerant.

``BagWriter`` is the storage half of the recorder (huhr_bag.recorder) and of
``huhr bag recover``; it knows nothing of ROS. A bag is a directory ``OUT`` holding
``OUT_0.mcap``, ``OUT_1.mcap``, ... and a rosbag2 ``metadata.yaml`` (version 9), the layout
``ros2 bag record -s mcap`` writes, so rosbag2, rosbags' ``AnyReader`` and the mcap tools read it.

Each MCAP file is self-contained: every topic's ``ros2msg`` schema and its channel (with the
``offered_qos_profiles`` YAML in the channel metadata, as rosbag2's MCAP plugin writes it) are
registered in every file.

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
    compressed chunk plus its summary; the chunk size is therefore capped at a quarter of the
    limit. ``max_bag_duration`` (seconds, 0 = off): a message whose log time lies that far or
    farther after the first message of the current file starts a new file. ``metadata.yaml`` is
    rewritten at every split, so a killed recording still describes the files it closed.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.writer import CompressionType, Writer

COMPRESSIONS = ("zstd", "lz4", "none")
DEFAULT_CHUNK_SIZE = 1024 * 1024
MIN_CHUNK_SIZE = 1024
METADATA = "metadata.yaml"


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
    """One topic of a bag: its type, ros2msg definition, offered QoS and message count."""

    name: str
    typename: str
    msgdef: str
    offered_qos: list[dict[str, Any]]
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
    """The ``offered_qos_profiles`` text of an MCAP channel's metadata (rosbag2's format)."""
    return yaml.safe_dump(offered, sort_keys=False) if offered else ""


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
        library: str = "huhr_recorder",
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
    def add_topic(self, name: str, typename: str, msgdef: str, offered_qos: list[dict[str, Any]]) -> Topic:
        """Register a topic (in the current file and in every later one)."""
        if name in self.topics:
            raise ValueError(f"topic {name} is already registered")
        topic = Topic(name, typename, msgdef, list(offered_qos))
        self.topics[name] = topic
        self._register(topic)
        return topic

    def update_qos(self, name: str, offered_qos: list[dict[str, Any]]) -> None:
        """Add QoS profiles offered by publishers seen later (metadata.yaml; the next files)."""
        topic = self.topics[name]
        for qos in offered_qos:
            if qos not in topic.offered_qos:
                topic.offered_qos.append(qos)

    def _register(self, topic: Topic) -> None:
        f = self._file
        assert f is not None
        if topic.typename not in f.schema_ids:
            f.schema_ids[topic.typename] = f.writer.register_schema(topic.typename, "ros2msg", topic.msgdef.encode())
        topic.channel_id = f.writer.register_channel(
            topic.name, "cdr", f.schema_ids[topic.typename],
            metadata={"offered_qos_profiles": qos_yaml(topic.offered_qos), "topic_type_hash": ""},
        )

    # -- messages
    def write(self, topic: Topic, log_ns: int, data: bytes, publish_ns: int | None = None, sequence: int | None = None) -> None:
        """Add one serialized (CDR) message; splits first when a limit says so."""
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
        seq = topic.count if sequence is None else sequence
        f.writer.add_message(topic.channel_id, log_ns, data, log_ns if publish_ns is None else publish_ns, seq & 0xFFFFFFFF)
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
        writer.start(profile="ros2", library=self.library)
        self._file = _OpenFile(info, stream, writer)
        for topic in self.topics.values():
            self._register(topic)

    def _finish_file(self) -> None:
        f = self._file
        assert f is not None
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

    def write_metadata(self) -> None:
        """metadata.yaml for the files closed so far (and the one in progress, once closed)."""
        done = self.files if self.closed else self.files[:-1]
        write_metadata(self.out, list(self.topics.values()), done)


def metadata_dict(topics: list[Topic], files: list[FileInfo]) -> dict[str, Any]:
    """rosbag2 metadata (version 9) of a bag of MCAP files."""
    counted = [f for f in files if f.count]
    start = min((f.start_ns for f in counted), default=0)
    end = max((f.end_ns for f in counted), default=0)
    total = sum(f.count for f in files)
    info = {
        "version": 9,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": total,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t.name, "type": t.typename, "serialization_format": "cdr",
                    "offered_qos_profiles": t.offered_qos, "type_description_hash": "",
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
        "custom_data": {},
        "ros_distro": "jazzy",
    }
    return {"rosbag2_bagfile_information": info}


def write_metadata(out: Path, topics: list[Topic], files: list[FileInfo]) -> Path:
    """Write ``out/metadata.yaml`` atomically (a kill mid-write leaves the previous one)."""
    path = Path(out) / METADATA
    tmp = path.with_name(METADATA + ".tmp")
    tmp.write_text(yaml.safe_dump(metadata_dict(topics, files), sort_keys=False))
    tmp.replace(path)
    return path
