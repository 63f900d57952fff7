"""Bag tools and recorder hardening: kill -9, doctor, recover, splitting, embedded-schema decoding.

The recorder runs as a process (``python -m huhr_bag.recorder``) recording publishers this
test controls; the damage tests without ROS write their bags with huhr_bag.writer and
CDR from rosbags' typestore.
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import signal
import subprocess
import sys
import sysconfig
import time
from pathlib import Path

import pytest
import yaml

from huhr_bag.cli import add_parser
from huhr_bag.doctor import doctor, recover
from huhr_bag.scan import NotABagError, diagnose
from huhr_bag.writer import BagWriter
from huhr_core.command import main_with


def main(argv: list[str]) -> int:
    """``huhr ARGV`` with huhr_bag's subcommands (huhr_core.command: one line and exit 2 on a mistake)."""
    return main_with([add_parser], argv)

FLOAT_TOPIC = "/bag_tools_test/value"
HIP_TOPIC = "/bag_tools_test/hip_efforts"
THRUST_TOPIC = "/bag_tools_test/thrust"
FLOAT_RECORD = 9 + 2 + 4 + 8 + 8 + 12  # bytes of a std_msgs/Float64 message record in a chunk


# --- ROS side: a recorder process and the test's own publishers ---------------------------------


def float_value(i: int) -> float:
    return 0.5 * i - 3.0


def efforts(i: int) -> list[float]:
    return [i + k / 8.0 for k in range(6)]


def thrusts(i: int) -> list[float]:
    return [((i * 7 + j * 3) % 41) - 20.0 + j / 16.0 for j in range(8)]


def _env() -> dict[str, str]:
    return dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")


class Bench:
    """An rclpy context with publishers on the test topics and a view of the recorder's /diagnostics."""

    def __init__(self) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from std_msgs.msg import Float64

        from huhr_msgs.msg import HipEfforts, ThrusterCommand

        self.rclpy = rclpy
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx)
        self.node = Node("bag_tools_test_publisher", context=self.ctx)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
        self.types = {FLOAT_TOPIC: Float64, HIP_TOPIC: HipEfforts, THRUST_TOPIC: ThrusterCommand}
        self.pubs = {t: self.node.create_publisher(cls, t, qos) for t, cls in self.types.items()}
        self.sent = dict.fromkeys(self.types, 0)
        self.diag: dict[str, int] = {}
        self.diag_messages = 0

        def on_diag(msg: DiagnosticArray) -> None:
            for status in msg.status:
                if status.name == "/huhr/recorder":
                    self.diag = {kv.key: int(kv.value) for kv in status.values}
                    self.diag_messages += 1

        self.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
        self.proc: subprocess.Popen | None = None

    def start_recorder(self, bag: Path, *params: str) -> None:
        args = [sys.executable, "-m", "huhr_bag.recorder", "--ros-args", "-p", f"output:={bag}"]
        args += ["-p", f"topics:=[{','.join(self.types)}]"]
        for p in params:
            args += ["-p", p]
        self.proc = subprocess.Popen(args, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.spin_until(lambda: all(p.get_subscription_count() for p in self.pubs.values()), 30.0, "the recorder's subscriptions")

    def spin_until(self, cond, timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not cond():
            assert self.proc is not None
            if self.proc.poll() is not None:
                pytest.fail(f"recorder exited ({self.proc.returncode}) while waiting for {what}:\n{self.proc.stdout.read()}")
            if time.monotonic() > deadline:
                self.proc.kill()
                pytest.fail(f"timed out waiting for {what}:\n{self.proc.communicate()[0]}")
            self.executor.spin_once(timeout_sec=0.02)

    def publish(self, topic: str) -> None:
        i = self.sent[topic]
        msg = self.types[topic]()
        if topic == FLOAT_TOPIC:
            msg.data = float_value(i)
        else:
            msg.header.stamp.sec, msg.header.stamp.nanosec = 100 + i // 50, (i % 50) * 20_000_000
            msg.header.frame_id = f"step{i}"
            if topic == HIP_TOPIC:
                msg.effort = efforts(i)
            else:
                msg.thrust = thrusts(i)
                msg.saturated = [abs(x) >= 20.0 for x in thrusts(i)]
                msg.requested.force.x = float(i)
                msg.unallocated.torque.z = -float(i)
        self.pubs[topic].publish(msg)
        self.sent[topic] += 1

    def wait_recorded(self, timeout: float = 20.0) -> dict[str, int]:
        """Until a /diagnostics message of the recorder shows every sent message received; returns it."""
        self.spin_until(lambda: all(self.diag.get(t, -1) == n for t, n in self.sent.items()), timeout,
                        f"counts {self.sent} (last diagnostics: {self.diag}, {self.diag_messages} received)")
        return dict(self.diag)

    def stop_recorder(self, sig: int = signal.SIGINT) -> str:
        assert self.proc is not None
        self.proc.send_signal(sig)
        log, _ = self.proc.communicate(timeout=20)
        assert self.proc.returncode == 0, log
        return log

    def close(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.shutdown(context=self.ctx)


@pytest.fixture
def bench():
    b = Bench()
    try:
        yield b
    finally:
        b.close()


def read_rosbags(bag: Path) -> dict[str, list]:
    """Every message of the bag through rosbags' AnyReader, decoded, per topic."""
    from rosbags.highlevel import AnyReader

    out: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        for conn, _t, raw in reader.messages():
            out.setdefault(conn.topic, []).append(reader.deserialize(raw, conn.msgtype))
    return out


def read_mcap(bag: Path) -> dict[str, list]:
    """Every message of every .mcap file of the bag through mcap's reader and mcap_ros2's decoder."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out: dict[str, list] = {}
    files = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]["relative_file_paths"]
    for name in files:
        with (bag / name).open("rb") as f:
            for _s, channel, _m, decoded in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
                out.setdefault(channel.topic, []).append(decoded)
    return out


# --- kill -9 ---------------------------------------------------------------------------------------


def test_kill_9_loses_at_most_the_last_chunk_and_recover_rewrites_the_rest(bench: Bench, tmp_path: Path, capsys) -> None:
    bag = tmp_path / "killed"
    chunk = 4096
    bench.start_recorder(bag, f"chunk_size:={chunk}", "flush_period:=0.0", "compression:=zstd")
    for i in range(1500):
        bench.publish(FLOAT_TOPIC)
        if i % 5 == 0:
            bench.publish(HIP_TOPIC)
    diag = bench.wait_recorded()
    sent = sum(bench.sent.values())
    assert 0 < diag["flushed_messages"] <= sent
    bench.proc.kill()  # SIGKILL: no summary, no footer, no metadata.yaml
    bench.proc.wait(timeout=10)

    status, lines = doctor(bag)
    report = "\n".join(lines)
    assert status == 1, report
    assert "killed_0.mcap: not finalized" in report and "metadata.yaml: missing" in report
    assert main(["bag", "doctor", str(bag)]) == 1

    out = tmp_path / "recovered"
    capsys.readouterr()
    assert main(["bag", "recover", str(bag), "--out", str(out)]) == 0
    assert f"{out}: healthy" in capsys.readouterr().out
    assert doctor(out)[0] == 0

    got = read_rosbags(out)
    floats, hips = got.get(FLOAT_TOPIC, []), got.get(HIP_TOPIC, [])
    assert [m.data for m in floats] == [float_value(i) for i in range(len(floats))]  # a prefix, in order
    assert [list(m.effort) for m in hips] == [efforts(i) for i in range(len(hips))]
    recovered = len(floats) + len(hips)
    assert recovered >= diag["flushed_messages"]  # everything the recorder had written
    assert sent - recovered <= chunk // FLOAT_RECORD + 1  # at most one chunk lost
    assert len(floats) >= 1500 - (chunk // FLOAT_RECORD + 1)
    by_mcap = read_mcap(out)
    assert len(by_mcap[FLOAT_TOPIC]) == len(floats) and len(by_mcap.get(HIP_TOPIC, [])) == len(hips)
    meta = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["message_count"] == recovered
    qos = {e["topic_metadata"]["name"]: e["topic_metadata"]["offered_qos_profiles"] for e in meta["topics_with_message_count"]}
    assert qos[FLOAT_TOPIC][0]["reliability"] == "reliable" and qos[FLOAT_TOPIC][0]["durability"] == "volatile"


# --- splitting and embedded schemas ----------------------------------------------------------------


N_THRUST, N_HIP = 1000, 400
MAX_BAG_SIZE = 20000


@pytest.fixture(scope="module")
def size_split_bag(tmp_path_factory) -> Path:
    """A recording split by size (no compression, so that the sizes are the data's)."""
    bag = tmp_path_factory.mktemp("split") / "by_size"
    b = Bench()
    try:
        b.start_recorder(bag, f"max_bag_size:={MAX_BAG_SIZE}", "compression:=none")
        for i in range(N_THRUST):
            b.publish(THRUST_TOPIC)
            if i % 5 < 2:
                b.publish(HIP_TOPIC)
        b.wait_recorded()
        log = b.stop_recorder()
    finally:
        b.close()
    assert f"{N_THRUST + N_HIP} messages" in log, log
    return bag


def test_split_by_size(size_split_bag: Path) -> None:
    bag = size_split_bag
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    files = meta["relative_file_paths"]
    assert files == [f"by_size_{k}.mcap" for k in range(len(files))]
    assert len(files) >= 8  # about 230 kB of records at 20 kB a file
    sizes = [(bag / f).stat().st_size for f in files]
    assert all(MAX_BAG_SIZE <= s < MAX_BAG_SIZE + MAX_BAG_SIZE // 4 + 8192 for s in sizes[:-1]), sizes
    assert sum(f["message_count"] for f in meta["files"]) == meta["message_count"] == N_THRUST + N_HIP
    counts = {e["topic_metadata"]["name"]: e["message_count"] for e in meta["topics_with_message_count"]}
    assert counts == {THRUST_TOPIC: N_THRUST, HIP_TOPIC: N_HIP, FLOAT_TOPIC: 0}  # /value: subscribed, never published
    assert doctor(bag)[0] == 0
    got = read_rosbags(bag)
    assert [list(m.thrust) for m in got[THRUST_TOPIC]] == [thrusts(i) for i in range(N_THRUST)]
    assert [list(m.effort) for m in got[HIP_TOPIC]] == [efforts(i) for i in range(N_HIP)]
    by_mcap = read_mcap(bag)
    assert len(by_mcap[THRUST_TOPIC]) == N_THRUST and len(by_mcap[HIP_TOPIC]) == N_HIP
    # every file carries the schemas and the offered QoS of every topic (as rosbag2 writes them)
    from mcap.reader import make_reader

    for name in files:
        with (bag / name).open("rb") as f:
            summary = make_reader(f).get_summary()
        assert sorted(c.topic for c in summary.channels.values()) == sorted([FLOAT_TOPIC, HIP_TOPIC, THRUST_TOPIC])
        for c in summary.channels.values():
            assert yaml.safe_load(c.metadata["offered_qos_profiles"])[0]["reliability"] == "reliable"


def test_split_by_duration(bench: Bench, tmp_path: Path) -> None:
    bag = tmp_path / "by_duration"
    max_duration = 0.5
    bench.start_recorder(bag, f"max_bag_duration:={max_duration}")
    n = 90
    for _ in range(n):
        bench.publish(FLOAT_TOPIC)
        time.sleep(0.02)  # >= 1.8 s of log time in all
    bench.wait_recorded()
    bench.stop_recorder(signal.SIGTERM)  # finalized on SIGTERM as on SIGINT
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert len(meta["relative_file_paths"]) >= 4
    assert all(f["duration"]["nanoseconds"] < max_duration * 1e9 for f in meta["files"])
    assert sum(f["message_count"] for f in meta["files"]) == meta["message_count"] == n
    d = diagnose(bag)
    assert d.healthy, d.problems
    assert [f.message_count for f in d.files] == [f["message_count"] for f in meta["files"]]
    assert [m.data for m in read_rosbags(bag)[FLOAT_TOPIC]] == [float_value(i) for i in range(n)]
    assert len(read_mcap(bag)[FLOAT_TOPIC]) == n


DECODE_ALONE = r"""
import importlib.util, json, sys
sys.path.append(sys.argv[1])
assert importlib.util.find_spec("huhr_msgs") is None, "huhr_msgs must not be importable here"
from pathlib import Path
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader


bag = Path(sys.argv[2])
out = {"rosbags": [], "mcap": [], "schema": ""}
with AnyReader([bag]) as reader:
    for conn, _t, raw in reader.messages():
        if conn.topic == sys.argv[3]:
            m = reader.deserialize(raw, conn.msgtype)
            out["rosbags"].append([list(map(float, m.thrust)), list(map(bool, m.saturated)), m.requested.force.x,
                                   m.unallocated.torque.z, m.header.frame_id])
for path in sorted(bag.glob("*.mcap"), key=lambda p: int(p.stem.rsplit("_", 1)[1])):
    with path.open("rb") as f:
        for schema, channel, _m, m in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            if channel.topic == sys.argv[3]:
                out["schema"] = schema.data.decode()
                out["mcap"].append([list(m.thrust), list(m.saturated), m.requested.force.x, m.unallocated.torque.z,
                                    m.header.frame_id])
out["modules"] = sorted(k for k in sys.modules if k.startswith(("huhr", "rclpy")))
print(json.dumps(out))
"""


def test_a_huhr_type_decodes_from_its_embedded_schema_alone(size_split_bag: Path) -> None:
    """As Foxglove would: only mcap, mcap_ros2 and rosbags, no huhr_msgs, no ROS environment."""
    site = sysconfig.get_paths()["purelib"]
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": os.environ.get("HOME", "/tmp")}
    proc = subprocess.run(
        [sys.executable, "-I", "-S", "-c", DECODE_ALONE, site, str(size_split_bag), THRUST_TOPIC],
        capture_output=True, text=True, timeout=120, env=env,
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["modules"] == []
    assert "MSG: geometry_msgs/Wrench" in out["schema"] and "MSG: std_msgs/Header" in out["schema"]
    expected = [[thrusts(i), [abs(x) >= 20.0 for x in thrusts(i)], float(i), -float(i), f"step{i}"] for i in range(N_THRUST)]
    assert out["rosbags"] == expected
    assert out["mcap"] == expected


# --- damage without ROS ----------------------------------------------------------------------------


@functools.cache
def _store():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def _cdr_float(value: float) -> bytes:
    Float64 = _store().types["std_msgs/msg/Float64"]
    return bytes(_store().serialize_cdr(Float64(data=value), "std_msgs/msg/Float64"))


def _msgdef(typename: str) -> str:
    return _store().generate_msgdef(typename, ros_version=2)[0]


N_A, N_B = 600, 300
QOS = [{"history": "unknown", "depth": 0, "reliability": "reliable", "durability": "volatile",
        "deadline": {"sec": 0, "nsec": 0}, "lifespan": {"sec": 0, "nsec": 0}, "liveliness": "automatic",
        "liveliness_lease_duration": {"sec": 0, "nsec": 0}, "avoid_ros_namespace_conventions": False}]


def write_bag(out: Path, chunk_size: int = 2048) -> None:
    """/a: N_A Float64 at 1 ms; /b: N_B at 2 ms; log times strictly increasing."""
    w = BagWriter(out, compression="zstd", chunk_size=chunk_size)
    a = w.add_topic("/a", "std_msgs/msg/Float64", _msgdef("std_msgs/msg/Float64"), QOS)
    b = w.add_topic("/b", "std_msgs/msg/Float64", _msgdef("std_msgs/msg/Float64"), QOS)
    for i in range(N_A):
        w.write(a, 10**9 + i * 10**6, _cdr_float(float(i)))
        if i % 2:
            w.write(b, 10**9 + i * 10**6 + 1, _cdr_float(-float(i)))
    w.close()


def _chunks(path: Path) -> list:
    from mcap.reader import make_reader

    with path.open("rb") as f:
        return sorted(make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset)


def _messages_until(t_ns: int) -> int:
    """How many messages of write_bag have a log time <= t_ns."""
    return sum(1 for i in range(N_A) if 10**9 + i * 10**6 <= t_ns) + sum(
        1 for i in range(1, N_A, 2) if 10**9 + i * 10**6 + 1 <= t_ns)


def test_a_healthy_bag_is_healthy_and_info_lists_it(tmp_path: Path, capsys) -> None:
    write_bag(tmp_path / "ok")
    status, lines = doctor(tmp_path / "ok")
    assert status == 0 and lines == [f"{tmp_path / 'ok'}: healthy ({N_A + N_B} messages on 2 topics in 1 file)"]
    assert main(["bag", "info", str(tmp_path / "ok")]) == 0
    out = capsys.readouterr().out
    assert f"messages:  {N_A + N_B}" in out and "std_msgs/msg/Float64" in out and "reliable/volatile" in out
    assert "duration:  0.599 s" in out


def test_doctor_finds_a_truncated_chunk_and_recover_keeps_the_chunks_before(tmp_path: Path) -> None:
    bag = tmp_path / "t"
    write_bag(bag)
    path = bag / "t_0.mcap"
    chunks = _chunks(path)
    assert len(chunks) >= 5
    cut = chunks[-2]
    os.truncate(path, cut.chunk_start_offset + cut.chunk_length // 2)  # half of the last but one chunk
    status, lines = doctor(bag)
    report = "\n".join(lines)
    assert status == 1
    assert f"t_0.mcap: truncated or corrupt chunk at byte {cut.chunk_start_offset}" in report
    assert "the file ends inside it" in report
    kept = _messages_until(chunks[-3].message_end_time)
    assert f"metadata.yaml: message_count is {N_A + N_B}, the files hold {kept}" in report
    result = recover(bag, tmp_path / "r")
    assert sum(result.counts.values()) == kept
    assert doctor(tmp_path / "r")[0] == 0
    got = read_rosbags(tmp_path / "r")
    assert [m.data for m in got["/a"]] == [float(i) for i in range(len(got["/a"]))]


def test_doctor_finds_a_corrupt_chunk_and_recover_skips_only_it(tmp_path: Path) -> None:
    bag = tmp_path / "c"
    write_bag(bag)
    path = bag / "c_0.mcap"
    chunks = _chunks(path)
    bad = chunks[2]
    with path.open("r+b") as f:  # scramble the compressed data, keep the framing
        f.seek(bad.chunk_start_offset + bad.chunk_length - 40)
        f.write(b"\x00" * 32)
    status, lines = doctor(bag)
    report = "\n".join(lines)
    assert status == 1 and f"chunk at byte {bad.chunk_start_offset} is corrupt" in report
    lost = _messages_until(bad.message_end_time) - _messages_until(chunks[1].message_end_time)
    assert f"the files hold {N_A + N_B - lost}" in report
    result = recover(bag, tmp_path / "r")
    assert sum(result.counts.values()) == N_A + N_B - lost
    assert len(read_mcap(tmp_path / "r")["/a"]) == result.counts["/a"]


def test_doctor_finds_metadata_damage(tmp_path: Path) -> None:
    bag = tmp_path / "m"
    write_bag(bag)
    meta_path = bag / "metadata.yaml"
    good = meta_path.read_text()
    doc = yaml.safe_load(good)
    doc["rosbag2_bagfile_information"]["topics_with_message_count"][0]["message_count"] = 5
    meta_path.write_text(yaml.safe_dump(doc))
    status, lines = doctor(bag)
    assert status == 1 and f"  metadata.yaml: count mismatch on /a: it says 5 messages, the files hold {N_A}" in lines

    meta_path.unlink()
    status, lines = doctor(bag)
    assert status == 1 and any(line.startswith("  metadata.yaml: missing") for line in lines)

    meta_path.write_text(good)
    shutil.copyfile(bag / "m_0.mcap", bag / "m_1.mcap")
    status, lines = doctor(bag)
    assert status == 1 and "  metadata.yaml: does not list m_1.mcap, which is in the bag" in lines
    (bag / "m_1.mcap").unlink()
    (bag / "m_0.mcap").rename(bag / "elsewhere.mcap")
    status, lines = doctor(bag)
    assert "  metadata.yaml: lists m_0.mcap, which is missing" in lines


def test_not_a_bag_exits_2_with_one_line(tmp_path: Path, capsys) -> None:
    (tmp_path / "empty").mkdir()
    (tmp_path / "notes.txt").write_text("hello\n")
    for path, rule in ((tmp_path / "empty", "holds neither metadata.yaml nor .mcap files"),
                       (tmp_path / "notes.txt", "is not an MCAP file"),
                       (tmp_path / "missing", "no such file or directory")):
        with pytest.raises(NotABagError):
            doctor(path)
        assert main(["bag", "doctor", str(path)]) == 2
        err = capsys.readouterr().err
        assert rule in err and str(path) in err and "Traceback" not in err
        assert len(err.strip().splitlines()) == 1
    write_bag(tmp_path / "ok")
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "x").write_text("")
    assert main(["bag", "recover", str(tmp_path / "ok"), "--out", str(tmp_path / "taken")]) == 2
    assert "exists and is not an empty directory" in capsys.readouterr().err
