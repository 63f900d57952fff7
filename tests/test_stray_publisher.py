"""A stray publisher cannot break a run.

While ``huhr run`` runs, a second process floods the robot's inputs with garbage, 1,000 messages
a second in all: NaN and inf, wrong array lengths, missing joints, non-unit quaternions, absurd
yaw commands, stamped with the step in flight, the next step, the one before, and 0, on ``imu``,
``joint_states``, ``desired_yaw``, ``thrust`` and ``hip_efforts``. It floods from sim time
FLOOD_FROM_S to FLOOD_TO_S, whatever wall time that takes on a loaded machine.

The run must come out as if the flood had not been there: every garbage message is rejected and
counted by each node that takes the topic, by the bridge and by the supervisor, none is lost to a
keep-last queue (each count is exact), no step is dropped or timed out, every step is evaluated,
the bag holds every real message beside the garbage, and kpis.json is identical, byte for byte, to
that of the same run without the flood (the nodes compute only from stamped inputs, so a run that
lost nothing repeats exactly, on one machine). Before, the allocator dropped steps, the bridge
waited 60 s for one step's thrust, and ``huhr run`` died in its evaluation on a JointState of the
wrong length.

This module is also the flooding process: ``python tests/test_stray_publisher.py NS FROM TO RATE
EXPECT OUT`` (EXPECT: JSON of topic -> subscriptions to wait for; OUT: where to write the counts).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path

FLOOD_FROM_S, FLOOD_TO_S = 1.0, 5.0
"""Sim time: the flood's window (after the run's reset), over most of the transition onto the wall."""
RATE = 1000.0
"""Garbage messages a second, the five topics together (the reported flood)."""
MIN_RATE = 800.0
"""The flood's rate must come out at least this (it is paced by wall time and catches up when late)."""
FLOOD_WALL_CAP_S = 60.0
"""Wall seconds after which the flooder stops even if sim time has not reached FLOOD_TO_S."""
TOPICS = ("imu", "joint_states", "desired_yaw", "thrust", "hip_efforts")
CONSUMERS = {  # topic -> (process, its rejection counter) that must have counted every garbage message
    "imu": (("cpg", "rejected_imu"), ("mode_switcher", "rejected_imu"), ("allocator", "rejected_imu")),
    "joint_states": (("hip_pd", "rejected_joint_states"), ("allocator", "rejected_joint_states"),
                     ("supervisor", "joint_states")),
    "desired_yaw": (("cpg", "rejected_desired_yaw"),),
    "thrust": (("sim_bridge", "rejected_thrust"), ("supervisor", "thrust")),
    "hip_efforts": (("sim_bridge", "rejected_hip_efforts"), ("allocator", "rejected_hip_efforts")),
}
SCENARIO = """\
name: stray_publisher
planes:
  - {pitch_deg: 0, mu: 0.6}
  - {pitch_deg: 90, distance: 0.55, mu: 0.6}
start: {yaw: 0.0}
desired_yaw: 0.0
duration: 10.0
expect: {transition_duration_s: 10.0, climb_height_m: 0.5}
"""
DURATION_S = 10.0


# --- the flooding process ---

def _garbage(k: int) -> dict[str, object]:
    """Message k of each topic: malformed in one of the ways the nodes' checks name."""
    from sensor_msgs.msg import Imu, JointState
    from std_msgs.msg import Float64

    from huhr_msgs.msg import HipEfforts, ThrusterCommand
    from huhr_ros.msgs import JOINT_NAMES

    imu = Imu()
    imu.orientation.w = 1.0
    variant = k % 4
    if variant == 0:
        imu.orientation.x = math.nan
    elif variant == 1:
        imu.orientation.w = math.inf
    elif variant == 2:
        imu.orientation.x, imu.orientation.w = 3.0, 0.0  # not a unit quaternion
    else:
        imu.orientation_covariance[0] = -1.0  # no orientation estimate (REP-145)
    joints = JointState(name=list(JOINT_NAMES), position=[3.0] * 6, velocity=[0.0] * 6)
    if variant == 0:
        joints.position = [3.0] * 5  # wrong length
    elif variant == 1:
        joints.name, joints.position, joints.velocity = list(JOINT_NAMES[:5]), [3.0] * 5, [0.0] * 5  # hip_6 missing
    elif variant == 2:
        joints.position[2] = math.nan
    else:
        joints.velocity[4] = math.inf
    efforts, thrust = HipEfforts(), ThrusterCommand()
    efforts.effort[k % 6] = (math.nan, math.inf, -math.inf)[k % 3]
    thrust.thrust[k % 8] = (math.nan, math.inf, -math.inf)[k % 3]
    yaw = Float64(data=(math.nan, math.inf, -math.inf, 1e9)[variant])
    return {"imu": imu, "joint_states": joints, "desired_yaw": yaw, "thrust": thrust, "hip_efforts": efforts}


def flood(ns: str, start_s: float, stop_s: float, rate: float, expect: dict[str, int], out: Path) -> int:
    import rclpy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState
    from std_msgs.msg import Float64

    from huhr_msgs.msg import HipEfforts, ThrusterCommand
    from huhr_ros import qos
    from huhr_ros.executors import make_executor
    from huhr_ros.msgs import cdr_stamp_ns, set_stamp
    from huhr_ros.testing import PERIOD_NS

    rclpy.init()
    node = rclpy.create_node("stray_publisher", namespace=ns)
    executor = make_executor()  # its spin_once runs every callback that is ready: the newest /clock
    executor.add_node(node)
    clock: list[int] = [-1]
    node.create_subscription(Clock, "/clock", lambda b: clock.__setitem__(0, cdr_stamp_ns(b)), qos.INPUT, raw=True)
    types = {"imu": Imu, "joint_states": JointState, "desired_yaw": Float64, "thrust": ThrusterCommand, "hip_efforts": HipEfforts}
    pubs = {t: node.create_publisher(types[t], t, qos.CONTROL) for t in TOPICS}  # as `ros2 topic pub` would

    def spin_until(pred, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not pred() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
        return pred()

    # every consumer matched before the first message (volatile: what goes out before is lost), then the window
    if not spin_until(lambda: all(pubs[t].get_subscription_count() >= n for t, n in expect.items()), 120.0):
        print("stray publisher: the consumers never matched", {t: p.get_subscription_count() for t, p in pubs.items()}, flush=True)
        return 1
    if not spin_until(lambda: clock[0] >= start_s * 1e9, 300.0):
        print("stray publisher: sim time never reached the flood", flush=True)
        return 1
    sent = dict.fromkeys(TOPICS, 0)
    interval = len(TOPICS) / rate  # one message of each topic a round
    t0 = time.monotonic()
    due, k = t0, 0
    while clock[0] < stop_s * 1e9 and time.monotonic() - t0 < FLOOD_WALL_CAP_S:
        executor.spin_once(timeout_sec=0.0)
        now = clock[0]
        stamp = (now, now + PERIOD_NS, 0, now - PERIOD_NS)[k % 4]  # the step in flight, the next, 0, the last
        for topic, msg in _garbage(k).items():
            if topic != "desired_yaw":
                set_stamp(msg, stamp)
            pubs[topic].publish(msg)
            sent[topic] += 1
        k += 1
        due += interval
        wait = due - time.monotonic()
        if wait > 0:  # late: no wait, so that the rate catches up
            time.sleep(wait)
    wall = time.monotonic() - t0
    out.write_text(json.dumps({"sent": sent, "wall_s": wall, "until_ns": clock[0]}))
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown()
    return 0


# --- the test ---

def _huhr(args: list[str], env: dict[str, str], timeout: float) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "huhr_bringup.cli", *args], capture_output=True, text=True, timeout=timeout,
                          env=env)


def test_a_flood_of_garbage_on_the_inputs_changes_nothing_in_the_run(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    from huhr_bringup.run import expected_subscriptions
    from huhr_ros.testing import PERIOD_NS, ros_test_env, unique_namespace

    env = ros_test_env()
    ns = unique_namespace("stray")
    scenario = tmp_path / "stray_publisher.yaml"
    scenario.write_text(SCENARIO)
    steps = round(DURATION_S * 1e9 / PERIOD_NS) + 1

    base = _huhr(["run", "--scenario", str(scenario), "--out", str(tmp_path / "base"), "--namespace", ns, "--no-record",
                  "--no-report"], env, timeout=240)
    assert base.returncode == 0, base.stdout[-3000:] + base.stderr[-3000:]

    expect = expected_subscriptions(("imu", "joint_states", "thrust", "hip_efforts"), recording=True)
    expect["desired_yaw"] = 2  # the cpg node and the recorder
    counts = tmp_path / "flood.json"
    flooder = subprocess.Popen([sys.executable, __file__, ns, str(FLOOD_FROM_S), str(FLOOD_TO_S), str(RATE), json.dumps(expect),
                                str(counts)], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        run = _huhr(["run", "--scenario", str(scenario), "--out", str(tmp_path / "flood"), "--namespace", ns, "--no-report"],
                    env, timeout=300)
        flooder_out, _ = flooder.communicate(timeout=60)
    finally:
        if flooder.poll() is None:
            flooder.kill()
    text = run.stdout + run.stderr
    assert run.returncode == 0 and "Traceback" not in text, text[-4000:]
    assert flooder.returncode == 0, flooder_out
    flood_doc = json.loads(counts.read_text())
    sent = flood_doc["sent"]
    assert flood_doc["until_ns"] >= FLOOD_TO_S * 1e9 and len(set(sent.values())) == 1, flood_doc  # the whole window, all topics
    assert sum(sent.values()) / flood_doc["wall_s"] >= MIN_RATE, flood_doc

    out = tmp_path / "flood"
    # the KPIs, byte for byte those of the run without the flood, over every step
    assert (out / "kpis.json").read_text() == (tmp_path / "base" / "kpis.json").read_text()
    kpis = json.loads((out / "kpis.json").read_text())
    assert kpis["steps_evaluated"] == steps and kpis["success"] is True, kpis  # on the wall, at least 0.5 m up (its expect)

    # every garbage message rejected and counted, by every consumer: none lost, none let through
    rejections = json.loads((out / "rejections.json").read_text())
    counted = {**rejections["nodes"], "sim_bridge": rejections["sim_bridge"],
               "supervisor": {t: c["rejected"] for t, c in rejections["supervisor"].items()}}
    for topic, consumers in CONSUMERS.items():
        for process, key in consumers:
            assert counted[process][key] == sent[topic], (topic, process, key, counted[process], sent)
    assert all(c["duplicates"] == 0 for c in rejections["supervisor"].values()), rejections["supervisor"]
    assert all(c["rejected"] == 0 for t, c in rejections["supervisor"].items() if t not in ("joint_states", "thrust"))

    # nothing dropped, waited out or reset
    bridge = rejections["sim_bridge"]
    assert bridge["lockstep_timeouts"] == 0 and bridge["steps"] == steps - 1, bridge
    assert bridge["stale_thrust"] == bridge["stale_hip_efforts"] == bridge["duplicate_thrust"] == bridge["duplicate_hip_efforts"] == 0
    for name, values in rejections["nodes"].items():
        assert values["steps_dropped"] == values["time_resets"] == values["out_of_order"] == values["join_timeouts"] == 0, (name, values)
        assert values["steps"] >= steps - 1, (name, values)  # the last one may come after the final report

    # the bag: every real message of every step, and the garbage beside it (the recorder keeps all)
    with AnyReader([out / "bag"]) as reader:
        recorded = {c.topic: c.msgcount for c in reader.connections}
    for topic in TOPICS:
        real = 0 if topic == "desired_yaw" else steps
        assert recorded.get(f"{ns}/{topic}", 0) == real + sent[topic], (topic, recorded.get(f"{ns}/{topic}"), real, sent[topic])


if __name__ == "__main__":
    ns_arg, start_arg, stop_arg, rate_arg, expect_arg, out_arg = sys.argv[1:7]
    sys.exit(flood(ns_arg, float(start_arg), float(stop_arg), float(rate_arg), json.loads(expect_arg), Path(out_arg)))
