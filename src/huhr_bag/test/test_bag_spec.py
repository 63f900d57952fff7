"""The recorder's bag against rosbag2 Jazzy's, field by field.

What rosbag2 Jazzy writes, and where it says so (ros2/rosbag2, branch jazzy):

- ``metadata.yaml`` (version 9): rosbag2_storage/include/rosbag2_storage/yaml.hpp
  (``convert<BagMetadata>::encode`` and the converters it calls; the QoS keys in
  rosbag2_storage/src/rosbag2_storage/qos.cpp), wrapped in ``rosbag2_bagfile_information`` by
  rosbag2_storage/src/rosbag2_storage/metadata_io.cpp; ``ros_distro`` is ``$ROS_DISTRO``
  (rosbag2_cpp/src/rosbag2_cpp/writers/sequential_writer.cpp, ``init_metadata``).
- MCAP: rosbag2_storage_mcap/src/mcap_storage.cpp: header profile ``ros2``; schema encoding
  ``ros2msg``; channel encoding ``cdr`` with metadata ``offered_qos_profiles`` and
  ``topic_type_hash``; message log time = reception, publish time = the DDS source timestamp
  (rosbag2_transport/src/rosbag2_transport/recorder.cpp), sequence 0; a metadata record
  ``rosbag2`` holding ``serialized_metadata``, the metadata without its top-level key, written when
  a file is opened and before it is closed (``update_metadata``, called by the sequential writer).
- The type hash: the publishers' endpoint info, stringified ``RIHS01_<64 hex>`` (recorder.cpp,
  ``type_description_hash_for_topic``).

A recorder process records three topics of real publishers (test_bag_tools.Bench), split by
size into several files; the test's own subscription sees each message's DDS source timestamp.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
import yaml

rclpy = pytest.importorskip("rclpy")

from mcap.reader import make_reader  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.type_hash import TypeHash  # noqa: E402
from test_bag_tools import (  # noqa: E402
    FLOAT_TOPIC,
    HIP_TOPIC,
    QOS,
    THRUST_TOPIC,
    Bench,
    _cdr_float,
    _msgdef,
    efforts,
    float_value,
    thrusts,
)

from huhr_bag.doctor import recover  # noqa: E402
from huhr_bag.recorder import Schemas, _WithInfo, ros_distro, topic_type_hash, type_hash_text  # noqa: E402
from huhr_bag.writer import BagWriter  # noqa: E402

N_FLOAT, N_STAMPED = 400, 150
MAX_BAG_SIZE = 20000
DISTRO = os.environ.get("ROS_DISTRO") or "jazzy"
"""What the recorder is given as $ROS_DISTRO (this environment's, else Jazzy's name)."""
PUBLISHER_NODE = "bag_tools_test_publisher"
TYPES = {FLOAT_TOPIC: "std_msgs/msg/Float64", HIP_TOPIC: "huhr_msgs/msg/HipEfforts", THRUST_TOPIC: "huhr_msgs/msg/ThrusterCommand"}
STAMPED = (HIP_TOPIC, THRUST_TOPIC)

# metadata.yaml, version 9: the keys of yaml.hpp's encoders, in their order, with their YAML types
BAG_KEYS = {
    "version": int, "storage_identifier": str, "duration": dict, "starting_time": dict, "message_count": int,
    "topics_with_message_count": list, "compression_format": str, "compression_mode": str,
    "relative_file_paths": list, "files": list, "custom_data": (dict, type(None)), "ros_distro": str,
}
TOPIC_INFO_KEYS = ["topic_metadata", "message_count"]
TOPIC_KEYS = {"name": str, "type": str, "serialization_format": str, "offered_qos_profiles": list, "type_description_hash": str}
FILE_KEYS = {"path": str, "starting_time": dict, "duration": dict, "message_count": int}
QOS_KEYS = {
    "history": str, "depth": int, "reliability": str, "durability": str, "deadline": dict, "lifespan": dict,
    "liveliness": str, "liveliness_lease_duration": dict, "avoid_ros_namespace_conventions": bool,
}
# rmw_qos_*_policy_to_str, and "unknown" (qos.cpp)
POLICIES = {
    "history": {"system_default", "keep_last", "keep_all", "unknown"},
    "reliability": {"system_default", "reliable", "best_effort", "best_available", "unknown"},
    "durability": {"system_default", "transient_local", "volatile", "best_available", "unknown"},
    "liveliness": {"system_default", "automatic", "manual_by_topic", "best_available", "unknown"},
}
HASH_CHARS = set("0123456789abcdef")


def is_type_hash(text: str) -> bool:
    return text.startswith("RIHS01_") and len(text) == 7 + 64 and set(text[7:]) <= HASH_CHARS


@dataclass
class Recording:
    bag: Path
    source_ns: dict[str, list[int]] = field(default_factory=dict)
    """Per topic, the DDS source timestamp of each message, in publication order (the test's own subscription)."""
    endpoint_hash: dict[str, str] = field(default_factory=dict)
    """Per topic, rclpy's endpoint info of the test's publisher: str(topic_type_hash)."""


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Recording:
    """N_FLOAT Float64 and N_STAMPED of each stamped type, recorded with $ROS_DISTRO = DISTRO and split by size."""
    bag = tmp_path_factory.mktemp("spec") / "spec"
    rec = Recording(bag)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("ROS_DISTRO", DISTRO)
        b = Bench()
        try:
            qos = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
            for topic in TYPES:
                rec.source_ns[topic] = []
                cb = _WithInfo(lambda _data, info, t=topic: rec.source_ns[t].append(info["source_timestamp"]))
                b.node.create_subscription(b.types[topic], topic, cb, qos, raw=True)
            b.start_recorder(bag, f"max_bag_size:={MAX_BAG_SIZE}", "compression:=none")
            b.spin_until(lambda: all(p.get_subscription_count() >= 2 for p in b.pubs.values()), 30.0, "both subscriptions")
            for i in range(N_FLOAT):
                b.publish(FLOAT_TOPIC)
                if i < N_STAMPED:
                    b.publish(HIP_TOPIC)
                    b.publish(THRUST_TOPIC)
            b.wait_recorded()
            b.spin_until(lambda: all(len(v) == b.sent[t] for t, v in rec.source_ns.items()), 20.0, "the test's own subscription")
            for topic in TYPES:
                (mine,) = [i for i in b.node.get_publishers_info_by_topic(topic) if i.node_name == PUBLISHER_NODE]
                rec.endpoint_hash[topic] = str(mine.topic_type_hash)
            b.stop_recorder()
        finally:
            b.close()
    return rec


def metadata(bag: Path) -> dict[str, Any]:
    return yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def check_keys(d: dict[str, Any], spec: dict[str, Any], what: str) -> None:
    assert list(d) == list(spec), f"{what}: keys {list(d)}, rosbag2 writes {list(spec)}"
    for key, kind in spec.items():
        assert isinstance(d[key], kind) and not (kind is int and isinstance(d[key], bool)), f"{what}.{key} = {d[key]!r}"


def check_bag_metadata(info: dict[str, Any]) -> None:
    """The version 9 layout: keys, order and types of every level."""
    check_keys(info, BAG_KEYS, "metadata")
    assert list(info["duration"]) == ["nanoseconds"] and isinstance(info["duration"]["nanoseconds"], int)
    assert list(info["starting_time"]) == ["nanoseconds_since_epoch"] and isinstance(info["starting_time"]["nanoseconds_since_epoch"], int)
    for entry in info["topics_with_message_count"]:
        assert list(entry) == TOPIC_INFO_KEYS and isinstance(entry["message_count"], int)
        check_keys(entry["topic_metadata"], TOPIC_KEYS, "topic_metadata")
        for q in entry["topic_metadata"]["offered_qos_profiles"]:
            check_keys(q, QOS_KEYS, "offered_qos_profiles[]")
            for policy, allowed in POLICIES.items():
                assert q[policy] in allowed, (policy, q[policy])
            for d in ("deadline", "lifespan", "liveliness_lease_duration"):
                assert list(q[d]) == ["sec", "nsec"] and 0 <= q[d]["nsec"] < 1_000_000_000
    for f in info["files"]:
        check_keys(f, FILE_KEYS, "files[]")
    assert all(isinstance(p, str) for p in info["relative_file_paths"])


def read_file(path: Path) -> dict[str, Any]:
    """Header, summary, rosbag2 metadata records (in file order) and messages (channel topic, message) of one MCAP file."""
    from mcap.records import Metadata
    from mcap.stream_reader import StreamReader

    with path.open("rb") as f:
        reader = make_reader(f)
        header, summary = reader.get_header(), reader.get_summary()
        messages = [(channel.topic, message) for _s, channel, message in reader.iter_messages(log_time_order=False)]
    with path.open("rb") as f:
        records = [r for r in StreamReader(f).records if isinstance(r, Metadata)]
    return {"header": header, "summary": summary, "records": records, "messages": messages}


@pytest.fixture(scope="module")
def files(recording: Recording) -> list[dict[str, Any]]:
    return [read_file(recording.bag / name) for name in metadata(recording.bag)["relative_file_paths"]]


def test_metadata_yaml_is_rosbag2_version_9(recording: Recording, files: list[dict[str, Any]]) -> None:
    info = metadata(recording.bag)
    check_bag_metadata(info)
    names = info["relative_file_paths"]
    assert len(names) >= 3 and names == [f"spec_{k}.mcap" for k in range(len(names))]
    assert sorted(p.name for p in recording.bag.glob("*.mcap")) == sorted(names)
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["compression_format"] == "" and info["compression_mode"] == ""  # chunk compression is not bag compression
    assert info["custom_data"] is None  # yaml-cpp writes the empty map as ~
    assert info["ros_distro"] == DISTRO
    assert info["message_count"] == N_FLOAT + 2 * N_STAMPED
    logs = [m.log_time for f in files for _t, m in f["messages"]]
    assert info["starting_time"]["nanoseconds_since_epoch"] == min(logs)
    assert info["duration"]["nanoseconds"] == max(logs) - min(logs)
    for entry, f in zip(info["files"], files, strict=True):
        times = [m.log_time for _t, m in f["messages"]]
        assert entry["message_count"] == len(times) == f["summary"].statistics.message_count
        assert entry["starting_time"]["nanoseconds_since_epoch"] == min(times)
        assert entry["duration"]["nanoseconds"] == max(times) - min(times)
    topics = {e["topic_metadata"]["name"]: e for e in info["topics_with_message_count"]}
    assert set(topics) == set(TYPES)
    for topic, entry in topics.items():
        meta = entry["topic_metadata"]
        assert meta["type"] == TYPES[topic] and meta["serialization_format"] == "cdr"
        assert entry["message_count"] == (N_FLOAT if topic == FLOAT_TOPIC else N_STAMPED)
        assert is_type_hash(meta["type_description_hash"]) and meta["type_description_hash"] == recording.endpoint_hash[topic]
        (offered,) = meta["offered_qos_profiles"]  # the one publisher's
        assert offered["reliability"] == "reliable" and offered["durability"] == "volatile"


def test_mcap_header_schemas_and_channels(recording: Recording, files: list[dict[str, Any]]) -> None:
    info = metadata(recording.bag)
    by_topic = {e["topic_metadata"]["name"]: e["topic_metadata"] for e in info["topics_with_message_count"]}
    schemas = Schemas()
    for f in files:
        assert f["header"].profile == "ros2"
        assert f["header"].library == "huhr_recorder"
        summary = f["summary"]
        assert sorted(c.topic for c in summary.channels.values()) == sorted(TYPES)  # every topic in every file
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            assert schema.encoding == "ros2msg" and schema.name == TYPES[channel.topic]
            assert channel.message_encoding == "cdr"
            assert sorted(channel.metadata) == ["offered_qos_profiles", "topic_type_hash"]
            assert yaml.safe_load(channel.metadata["offered_qos_profiles"]) == by_topic[channel.topic]["offered_qos_profiles"]
            assert channel.metadata["topic_type_hash"] == recording.endpoint_hash[channel.topic]
    for topic, typename in TYPES.items():
        # the installed type description gives the same hash (the route for topics the recorder writes itself)
        assert schemas.type_hash(typename) == recording.endpoint_hash[topic]


def test_rosbag2_metadata_record_in_every_file(recording: Recording, files: list[dict[str, Any]]) -> None:
    info = metadata(recording.bag)
    names = info["relative_file_paths"]
    before = 0
    for k, f in enumerate(files):
        records = f["records"]
        assert [r.name for r in records] == ["rosbag2", "rosbag2"]  # written on opening and before closing the file
        assert all(list(r.metadata) == ["serialized_metadata"] for r in records)
        opened, closing = (yaml.safe_load(r.metadata["serialized_metadata"]) for r in records)
        for m in (opened, closing):
            check_bag_metadata(m)
            assert m["relative_file_paths"] == names[: k + 1] and m["ros_distro"] == DISTRO
        assert opened["message_count"] == before and opened["files"][k]["message_count"] == 0
        before += len(f["messages"])
        assert closing["message_count"] == before and closing["files"] == info["files"][: k + 1]
        indexed = [i.name for i in f["summary"].metadata_indexes]
        assert indexed == ["rosbag2", "rosbag2"]
    assert closing == info  # the last file's last record is metadata.yaml


def test_message_times_and_sequence(recording: Recording, files: list[dict[str, Any]]) -> None:
    from huhr_ros.msgs import cdr_stamp_ns

    per_topic: dict[str, list] = {t: [] for t in TYPES}
    for f in files:
        for topic, message in f["messages"]:
            per_topic[topic].append(message)
    for topic, messages in per_topic.items():
        publish = [m.publish_time for m in messages]
        assert publish == recording.source_ns[topic]  # the publisher's DDS source timestamp, message by message
        assert all(m.sequence == 0 for m in messages)
        lag = [m.log_time - m.publish_time for m in messages]
        assert all(0 < d < 5_000_000_000 for d in lag), (min(lag), max(lag))  # received after it was sent, within 5 s
        assert publish[0] > 1_600_000_000 * 10**9  # wall time
        if topic in STAMPED:  # not the header stamp (100 s + i * 20 ms)
            stamps = [cdr_stamp_ns(bytes(m.data)) for m in messages]
            assert stamps[0] == 100 * 10**9 and all(m.publish_time != s for m, s in zip(messages, stamps, strict=True))


def test_decodes_with_rosbags_and_mcap_ros2(recording: Recording) -> None:
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader

    with AnyReader([recording.bag]) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert {t: c.msgtype for t, c in conns.items()} == TYPES
        for conn in conns.values():
            (offered,) = conn.ext.offered_qos_profiles
            assert offered.reliability.name == "RELIABLE"
        got: dict[str, list] = {t: [] for t in TYPES}
        for conn, _t, raw in reader.messages():
            got[conn.topic].append(reader.deserialize(raw, conn.msgtype))
    assert [m.data for m in got[FLOAT_TOPIC]] == [float_value(i) for i in range(N_FLOAT)]
    assert [list(m.effort) for m in got[HIP_TOPIC]] == [efforts(i) for i in range(N_STAMPED)]
    assert [list(m.thrust) for m in got[THRUST_TOPIC]] == [thrusts(i) for i in range(N_STAMPED)]

    decoded: dict[str, list] = {t: [] for t in TYPES}
    for name in metadata(recording.bag)["relative_file_paths"]:
        with (recording.bag / name).open("rb") as f:
            for _s, channel, _m, msg in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(log_time_order=False):
                decoded[channel.topic].append(msg)
    assert [m.data for m in decoded[FLOAT_TOPIC]] == [float_value(i) for i in range(N_FLOAT)]
    assert [m.header.frame_id for m in decoded[HIP_TOPIC]] == [f"step{i}" for i in range(N_STAMPED)]
    assert [list(m.thrust) for m in decoded[THRUST_TOPIC]] == [thrusts(i) for i in range(N_STAMPED)]


def test_recover_keeps_hashes_times_and_distro(recording: Recording, files: list[dict[str, Any]], tmp_path: Path) -> None:
    out = tmp_path / "recovered"
    recover(recording.bag, out)
    info, again = metadata(recording.bag), metadata(out)
    check_bag_metadata(again)
    assert again["ros_distro"] == DISTRO
    def by_name(m: dict[str, Any]) -> dict[str, Any]:
        return {e["topic_metadata"]["name"]: e for e in m["topics_with_message_count"]}

    assert by_name(again) == by_name(info)  # hashes, QoS and counts (the order: as the topics come up in the files)
    recovered = [read_file(out / name) for name in again["relative_file_paths"]]
    assert [f["header"].library for f in recovered] == ["huhr bag recover"] * len(files)
    for old, new in zip(files, recovered, strict=True):
        assert [(t, m.log_time, m.publish_time, m.sequence) for t, m in old["messages"]] == [
            (t, m.log_time, m.publish_time, m.sequence) for t, m in new["messages"]
        ]
        for channel in new["summary"].channels.values():
            assert channel.metadata["topic_type_hash"] == recording.endpoint_hash[channel.topic]
    assert yaml.safe_load(recovered[-1]["records"][-1].metadata["serialized_metadata"]) == again


# --- without ROS: topics the recorder writes itself, the writer's defaults, recover of a killed file ---------------


HASH = "RIHS01_" + "0123456789abcdef" * 4


def test_a_derived_topic_with_its_type_hash(tmp_path: Path) -> None:
    typename = "std_msgs/msg/Float64"
    type_hash = Schemas().type_hash(typename)
    assert is_type_hash(type_hash)
    w = BagWriter(tmp_path / "derived", ros_distro="jazzy", custom_data={"run": "r1"})
    derived = w.add_topic("/derived", typename, _msgdef(typename), type_hash=type_hash)  # no publisher, no QoS
    plain = w.add_topic("/plain", typename, _msgdef(typename))
    for i in range(5):
        w.write(derived, 2 * 10**9 + i, _cdr_float(float(i)), publish_ns=10**9 + i)
        w.write(plain, 2 * 10**9 + i, _cdr_float(-float(i)))
    w.close()
    info = metadata(tmp_path / "derived")
    check_bag_metadata(info)
    assert info["custom_data"] == {"run": "r1"} and info["ros_distro"] == "jazzy"
    topics = {e["topic_metadata"]["name"]: e["topic_metadata"] for e in info["topics_with_message_count"]}
    assert topics["/derived"]["type_description_hash"] == type_hash and topics["/plain"]["type_description_hash"] == ""
    assert topics["/derived"]["offered_qos_profiles"] == []
    f = read_file(tmp_path / "derived" / "derived_0.mcap")
    channels = {c.topic: c for c in f["summary"].channels.values()}
    assert channels["/derived"].metadata == {"offered_qos_profiles": "[]\n", "topic_type_hash": type_hash}
    assert channels["/plain"].metadata["topic_type_hash"] == ""
    times = [(t, m.log_time - 2 * 10**9, m.publish_time, m.sequence) for t, m in f["messages"]]
    assert times[0::2] == [("/derived", i, 10**9 + i, 0) for i in range(5)]
    assert times[1::2] == [("/plain", i, 2 * 10**9 + i, 0) for i in range(5)]  # no publish time given: the log time
    with pytest.raises(ValueError, match="type hash"):
        w2 = BagWriter(tmp_path / "bad")
        w2.add_topic("/x", typename, _msgdef(typename), type_hash="RIHS01_xyz")


def test_writer_defaults_match_rosbag2_without_ros_distro(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ROS_DISTRO", raising=False)
    assert ros_distro() == ""  # what the recorder passes when $ROS_DISTRO is unset, as rosbag2 writes it
    monkeypatch.setenv("ROS_DISTRO", "jazzy")
    assert ros_distro() == "jazzy"
    w = BagWriter(tmp_path / "plain")
    w.close()
    info = metadata(tmp_path / "plain")
    check_bag_metadata(info)
    assert info["ros_distro"] == "" and info["custom_data"] is None and info["message_count"] == 0


def test_type_hash_text_as_rosbag2_stringifies_it() -> None:
    value = bytes(range(32))
    assert type_hash_text(TypeHash(version=1, value=value)) == "RIHS01_" + value.hex()
    assert type_hash_text(TypeHash()) == ""  # unset (version -1)
    assert type_hash_text(TypeHash(version=0, value=value)) == ""
    assert type_hash_text(TypeHash(version=2, value=value)) == ""  # a version rosbag2 cannot stringify

    @dataclass
    class Info:
        topic_type_hash: TypeHash

    one, other = Info(TypeHash(1, value)), Info(TypeHash(1, bytes(32)))
    assert topic_type_hash([one, Info(TypeHash()), one]) == "RIHS01_" + value.hex()  # publishers without a hash are skipped
    assert topic_type_hash([one, other]) == ""  # publishers that disagree: unknown
    assert topic_type_hash([]) == ""


def test_the_message_info_callback_takes_both_executors_calls() -> None:
    got: list = []
    cb = _WithInfo(lambda msg, info: got.append((msg, info["source_timestamp"])))
    cb(b"a", {"source_timestamp": 1})  # SingleThreadedExecutor: callback(msg, info)
    cb((b"b", {"source_timestamp": 2}))  # Jazzy EventsExecutor: callback((msg, info))
    assert got == [(b"a", 1), (b"b", 2)]


def test_recover_of_a_killed_file_keeps_its_distro_and_hashes(tmp_path: Path) -> None:
    """A file cut short (no summary, no metadata.yaml): the record written on opening still gives ros_distro."""
    bag = tmp_path / "cut"
    w = BagWriter(bag, ros_distro="jazzy", chunk_size=1024)
    a = w.add_topic("/a", "std_msgs/msg/Float64", _msgdef("std_msgs/msg/Float64"), QOS, HASH)
    for i in range(400):
        w.write(a, 10**9 + i * 10**6, _cdr_float(float(i)), publish_ns=10**9 + i * 10**6 - 1000)
    w.close()
    (bag / "metadata.yaml").unlink()
    path = bag / "cut_0.mcap"
    data = path.read_bytes()
    path.write_bytes(data[: len(data) * 2 // 3])
    out = tmp_path / "out"
    result = recover(bag, out)
    n = result.counts["/a"]
    assert 100 < n < 400
    info = metadata(out)
    assert info["ros_distro"] == "jazzy"
    assert info["topics_with_message_count"][0]["topic_metadata"]["type_description_hash"] == HASH
    f = read_file(out / "out_0.mcap")
    assert [(m.log_time - m.publish_time, m.sequence) for _t, m in f["messages"]] == [(1000, 0)] * n
