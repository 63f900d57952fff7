"""The MCAP recorder over DDS: lossless, readable by rosbags and by mcap from the embedded schemas alone."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

rclpy = pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

from huhr_msgs.msg import HipEfforts  # noqa: E402

N_FLOAT = 200
N_HIP = 50
FLOAT_TOPIC = "/recorder_test/value"
HIP_TOPIC = "/recorder_test/hip_efforts"
QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)


def float_value(i: int) -> float:
    return 0.25 * i - 7.0


def efforts(i: int) -> list[float]:
    return [i + k / 8.0 for k in range(6)]


def stamp_ns(i: int) -> int:
    return 1000 * 1_000_000_000 + i * 20_000_000  # t = 1000 s + 20 ms steps


def env() -> dict[str, str]:
    e = dict(os.environ)
    e["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return e


def start_recorder(*params: str) -> subprocess.Popen:
    args = [sys.executable, "-m", "huhr_bag.recorder", "--ros-args"]
    for p in params:
        args += ["-p", p]
    return subprocess.Popen(args, env=env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def recorder_diagnostics(node) -> dict[str, int]:
    """The recorder's latest /diagnostics values (per-topic counts, flushed_messages, held_messages),
    kept up to date by a subscription on ``node``."""
    values: dict[str, int] = {}

    def on_diag(msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name == "/huhr/recorder":
                values.update({kv.key: int(kv.value) for kv in status.values})

    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
    return values


def spin_until(executor, cond, timeout: float, what: str, proc: subprocess.Popen) -> None:
    deadline = time.monotonic() + timeout
    while not cond():
        if proc.poll() is not None:
            pytest.fail(f"recorder exited early ({proc.returncode}) while waiting for {what}:\n{proc.stdout.read()}")
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail(f"timed out waiting for {what}:\n{proc.communicate()[0]}")
        executor.spin_once(timeout_sec=0.05)


def record(tmp_path: Path, discovery: bool, compression: str) -> tuple[Path, str]:
    """Run a recorder, publish the two streams, stop it with SIGINT; returns the bag directory and its log."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    bag = tmp_path / "bag"
    params = [f"output:={bag}", f"compression:={compression}"]
    if not discovery:
        params.append(f"topics:=[{FLOAT_TOPIC},{HIP_TOPIC}]")
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = Node("recorder_test_publisher", context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    proc = None
    try:
        pub_f = node.create_publisher(Float64, FLOAT_TOPIC, QOS)
        pub_h = node.create_publisher(HipEfforts, HIP_TOPIC, QOS)
        counts = recorder_diagnostics(node)
        proc = start_recorder(*params)
        spin_until(
            executor, lambda: pub_f.get_subscription_count() and pub_h.get_subscription_count(), 20.0,
            "the recorder's subscriptions", proc,
        )
        for i in range(N_FLOAT):
            pub_f.publish(Float64(data=float_value(i)))
            if i < N_HIP:
                msg = HipEfforts()
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns(i), 1_000_000_000)
                msg.header.frame_id = f"step{i}"
                msg.effort = efforts(i)
                pub_h.publish(msg)
        # The recorder's own /diagnostics says when everything has arrived.
        spin_until(
            executor, lambda: counts.get(FLOAT_TOPIC) == N_FLOAT and counts.get(HIP_TOPIC) == N_HIP, 15.0,
            "the recorder's diagnostics to reach the published counts", proc,
        )
        proc.send_signal(signal.SIGINT)
        log, _ = proc.communicate(timeout=15)
        assert proc.returncode == 0, log
        return bag, log
    finally:
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait()
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)


def check_rosbags(bag: Path) -> None:
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert conns[FLOAT_TOPIC].msgtype == "std_msgs/msg/Float64"
        assert conns[HIP_TOPIC].msgtype == "huhr_msgs/msg/HipEfforts"
        assert conns[FLOAT_TOPIC].msgcount == N_FLOAT and conns[HIP_TOPIC].msgcount == N_HIP
        for conn in (conns[FLOAT_TOPIC], conns[HIP_TOPIC]):  # the publisher's offered QoS, per channel
            (offered,) = conn.ext.offered_qos_profiles
            assert offered.reliability.name == "RELIABLE" and offered.durability.name == "VOLATILE"
        floats, hips = [], []
        for conn, _t, raw in reader.messages(connections=[conns[FLOAT_TOPIC], conns[HIP_TOPIC]]):
            msg = reader.deserialize(raw, conn.msgtype)
            (floats if conn.topic == FLOAT_TOPIC else hips).append(msg)
    assert [m.data for m in floats] == [float_value(i) for i in range(N_FLOAT)]
    assert len(hips) == N_HIP
    for i, m in enumerate(hips):
        assert list(m.effort) == efforts(i)
        assert m.header.frame_id == f"step{i}"
        assert m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec == stamp_ns(i)


def check_mcap(bag: Path) -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    files = list(bag.glob("*.mcap"))
    assert [f.name for f in files] == ["bag_0.mcap"]
    with files[0].open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        hips = []
        n_float = 0
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            if channel.topic == HIP_TOPIC:
                assert "MSG: builtin_interfaces/Time" in schema.data.decode()
                hips.append((message, decoded))
            elif channel.topic == FLOAT_TOPIC:
                n_float += 1
                assert 0 < message.log_time - message.publish_time < 5_000_000_000  # the DDS source time, before reception
    assert n_float == N_FLOAT and len(hips) == N_HIP
    for i, (message, decoded) in enumerate(hips):
        assert list(decoded.effort) == efforts(i)
        assert message.publish_time != stamp_ns(i)  # the DDS source time, not the header stamp
        assert 0 < message.log_time - message.publish_time < 5_000_000_000
        assert message.log_time > 1_600_000_000 * 1_000_000_000  # wall (ROS) time of reception


@pytest.mark.parametrize(("discovery", "compression"), [(False, "zstd"), (True, "lz4")])
def test_records_every_message(tmp_path: Path, discovery: bool, compression: str) -> None:
    bag, log = record(tmp_path, discovery, compression)
    assert f"{FLOAT_TOPIC}: {N_FLOAT}, {HIP_TOPIC}: {N_HIP}" in log or f"{HIP_TOPIC}: {N_HIP}, {FLOAT_TOPIC}: {N_FLOAT}" in log, log
    assert (bag / "metadata.yaml").is_file()
    check_rosbags(bag)
    check_mcap(bag)


@pytest.mark.parametrize(
    ("params", "expect"),
    [
        (("output:=/tmp/never_made_by_the_test", "scene:=true", "params_file:=/no/such/params.yaml"), "scene: /no/such/params.yaml"),
        (("output:=/tmp/never_made_by_the_test", "scene:=true", "scenario:=no_such_scenario"), "scene: "),
        (("output:=/tmp/never_made_by_the_test", "compression:=bz2"), "compression must be"),
        (("output:=/tmp/never_made_by_the_test", "max_bag_size:=100"), "'max_bag_size' must be 0 or >= 4096 bytes"),
        (("output:=/tmp/never_made_by_the_test", "max_bag_duration:=-1.0"), "'max_bag_duration' must be >= 0"),
    ],
)
def test_bad_parameters_are_one_line_and_exit_2(params, expect: str) -> None:
    proc = start_recorder(*params)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 2, out
    assert expect in out and "Traceback" not in out
    assert len(out.strip().splitlines()) == 1, out


def test_with_sim_time_messages_before_the_first_clock_get_its_time_not_zero(tmp_path: Path) -> None:
    """A recorder that starts before /clock (one restarted mid-run) holds what comes first and writes
    it at the first /clock time; without any /clock, shutdown writes it at 0: log times never jump
    back, and nothing is lost."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rosbags.highlevel import AnyReader
    from rosgraph_msgs.msg import Clock

    first_clock = stamp_ns(10)
    cases = {"clock": tmp_path / "clock", "no_clock": tmp_path / "no_clock"}
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = Node("recorder_clock_test", context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    try:
        pub = node.create_publisher(HipEfforts, HIP_TOPIC, QOS)
        clock = node.create_publisher(Clock, "/clock", QOS)
        diag = recorder_diagnostics(node)

        def send(i: int) -> None:
            msg = HipEfforts()
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns(i), 1_000_000_000)
            msg.effort = efforts(i)
            pub.publish(msg)

        for case, bag in cases.items():
            diag.clear()
            proc = start_recorder(f"output:={bag}", f"topics:=[{HIP_TOPIC}]", "use_sim_time:=true")
            try:
                spin_until(executor, lambda: pub.get_subscription_count() and clock.get_subscription_count() >= 1, 20.0,
                           "the recorder's subscriptions", proc)
                for i in range(5):
                    send(i)
                spin_until(executor, lambda: diag.get("held_messages") == 5 and diag.get(HIP_TOPIC) == 0, 15.0,
                           "the recorder to hold the 5 messages", proc)
                if case == "clock":
                    msg = Clock()
                    msg.clock.sec, msg.clock.nanosec = divmod(first_clock, 1_000_000_000)
                    clock.publish(msg)
                    spin_until(executor, lambda: diag.get(HIP_TOPIC) == 5 and diag.get("held_messages") == 0, 15.0,
                               "the held messages to be written", proc)
                    for i in range(5, 8):
                        send(i)
                    spin_until(executor, lambda: diag.get(HIP_TOPIC) == 8, 15.0, "the later messages", proc)
                proc.send_signal(signal.SIGINT)
                log, _ = proc.communicate(timeout=15)
                assert proc.returncode == 0, log
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)

    def log_times(bag: Path) -> list[tuple[int, int]]:
        with AnyReader([bag]) as reader:
            (conn,) = [c for c in reader.connections if c.topic == HIP_TOPIC]
            return [(t, int(reader.deserialize(raw, conn.msgtype).effort[0])) for _c, t, raw in reader.messages(connections=[conn])]

    got = log_times(cases["clock"])
    assert [i for _t, i in got] == list(range(8))  # every message, in order
    assert [t for t, _i in got[:5]] == [first_clock] * 5  # held, then written at the first /clock
    assert all(t >= first_clock for t, _i in got[5:])  # the node's sim clock from then on: never back to 0
    assert log_times(cases["no_clock"]) == [(0, i) for i in range(5)]  # never a /clock: at 0, not lost
