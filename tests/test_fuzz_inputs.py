"""Fuzzing the four controller nodes: at least 10,000 malformed and random messages on
every input topic. No node dies, no output is non-finite or out of limits, and each node's
``rejected_<topic>`` count on /diagnostics equals the malformed messages it was sent.

Malformed means breaking one documented rule of huhr_ros.msgs / huhr_ros.node: a non-finite
number, a wrong array length (JointState: the huhr_msgs arrays are fixed-size, so rclpy cannot even
serialise a wrong length), an unknown joint name, a non-unit quaternion, an absurd value (a hip
velocity of 1e6 rad/s, a negative range, a desired yaw of 1e9), a mode or plane index that does not
fit the scenario, or a stamp from the future (ahead of /clock by more than 1 s). Random messages
have the right shape and finite values; they are accepted and may complete steps.
"""

from __future__ import annotations

import math
import os
import random
from pathlib import Path

import numpy as np
import pytest

from huhr_core.params import load_params

PER_TOPIC = 10_000
RANDOM_EVERY = 10  # one random, well-formed message after every 10 malformed ones
BATCH = 100  # per topic, then wait for the counts: well inside the publishers' history (huhr_ros.qos.WRITER_DEPTH),
# so that a node that lags behind a whole batch still gets every message (its subscriptions keep all)
CLOCK_S = 1000.0
NODES = ("mode_switcher", "cpg", "hip_pd", "allocator")
SUBSCRIBERS = {  # input topic -> nodes that subscribe to it (README, "Nodes and topics"; tests/test_docs.py)
    "imu": ("mode_switcher", "cpg", "allocator"),
    "wall_distance": ("mode_switcher",),
    "gait_mode": ("cpg", "allocator"),
    "desired_yaw": ("cpg",),
    "joint_states": ("hip_pd", "allocator"),
    "hip_targets": ("hip_pd",),
    "cpg_state": ("allocator",),
    "hip_efforts": ("allocator",),
    "depth": ("allocator",),
}
JOINTS = [f"hip_{i}" for i in range(1, 7)]
FUZZ_FRAME = "fuzzer"


class Stamps:
    """Message i of every topic gets the same stamp, increasing with i and below the clock (so the
    random, well-formed messages of one round complete joins); or one from the future."""

    def __init__(self) -> None:
        self.k = 0

    def next(self, msg, future: bool = False):
        from huhr_ros.mapping import DEFAULT_MAPPING
        from huhr_ros.msgs import time_from_ns

        t = round((CLOCK_S + 100.0 if future else 1.0 + self.k * 1e-3) * 1e9)
        msg.header.stamp = time_from_ns(t)
        # gait_mode, cpg_state, hip_targets, hip_efforts are outputs too: tell ours apart. The IMU, an input only,
        # carries the frame the controllers expect (imu_frame_id), else every sample of it is rejected for that.
        msg.header.frame_id = DEFAULT_MAPPING.imu_frame_id if type(msg).__name__ == "Imu" else FUZZ_FRAME
        return msg


def _imu(rng: random.Random, stamps: Stamps, variant: int | None):
    from sensor_msgs.msg import Imu

    m = Imu()
    q = np.array([rng.gauss(0, 1) for _ in range(4)])
    q /= np.linalg.norm(q)
    m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = (float(v) for v in q)
    if variant == 0:
        m.orientation.x = math.nan
    elif variant == 1:
        m.orientation.w = math.inf
    elif variant == 2:
        m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = 3.0, 0.0, 0.0, 0.0  # not a unit quaternion
    elif variant == 3:
        m.orientation_covariance[0] = -1.0  # no orientation estimate (REP-145)
    return stamps.next(m, future=variant == 4)


def _joints(rng: random.Random, stamps: Stamps, variant: int | None):
    from sensor_msgs.msg import JointState

    m = JointState()
    m.name = list(JOINTS)
    m.position = [rng.uniform(0, 2 * math.pi) for _ in JOINTS]
    m.velocity = [rng.uniform(-10, 10) for _ in JOINTS]
    if variant == 0:
        m.position = m.position[:5]  # wrong length
    elif variant == 1:
        m.name = [*JOINTS[:5], "knee_7"]  # unknown joint name
    elif variant == 2:
        m.position[2] = math.nan
    elif variant == 3:
        m.velocity[4] = 1e6  # absurd
    return stamps.next(m, future=variant == 4)


def _range(rng: random.Random, stamps: Stamps, variant: int | None):
    from sensor_msgs.msg import Range

    m = Range()
    m.min_range, m.max_range = 0.05, 5.0
    m.range = rng.uniform(0.1, 5.0)
    if variant in (0, 3):
        m.range = math.nan
    elif variant in (1, 2):
        m.range = -rng.uniform(0.01, 10.0)  # below zero
    return stamps.next(m, future=variant == 4)


def _depth(rng: random.Random, stamps: Stamps, variant: int | None):
    from sensor_msgs.msg import FluidPressure

    from huhr_core.depth import DEPTH_FRAME

    m = stamps.next(FluidPressure(), future=variant == 4)
    m.header.frame_id = "base_link" if variant == 2 else DEPTH_FRAME  # the frame the sensor offset is for, or not
    m.fluid_pressure, m.variance = rng.uniform(1.0e5, 1.4e5), 400.0
    if variant == 0:
        m.fluid_pressure = math.nan
    elif variant == 1:
        m.fluid_pressure = -rng.uniform(1.0, 1.0e5)  # an absolute pressure below zero
    elif variant == 3:
        m.variance = math.inf
    return m


def _mode(rng: random.Random, stamps: Stamps, variant: int | None):
    from huhr_msgs.msg import GaitMode

    m = GaitMode()
    m.mode, m.wall_index, m.wall_pitch = 0, 0, 0.0
    m.leg_wall_pitch = [0.0] * 6
    if variant == 0:
        m.mode = 7
    elif variant == 1:
        m.wall_index = 9
    elif variant == 2:
        m.leg_wall_pitch = [0.0, math.nan, 0.0, 0.0, 0.0, 0.0]
    elif variant == 3:
        m.wall_pitch = 1.0  # not the scenario's plane 0
    return stamps.next(m, future=variant == 4)


def _yaw(rng: random.Random, stamps: Stamps, variant: int | None):
    from std_msgs.msg import Float64

    value = rng.uniform(-math.pi, math.pi)
    if variant is not None:
        value = (math.nan, math.inf, -math.inf, 1e9, -1e9)[variant]
    return Float64(data=value)


def _targets(rng: random.Random, stamps: Stamps, variant: int | None):
    from huhr_msgs.msg import HipTargets

    m = HipTargets()
    m.position = [rng.uniform(0, 100) for _ in range(6)]
    m.velocity = [rng.uniform(-5, 5) for _ in range(6)]
    if variant == 0:
        m.position[0] = -math.inf
    elif variant == 3:
        m.velocity[3] = math.nan
    elif variant == 1:
        m.velocity[1] = math.inf
    elif variant == 2:
        m.position[5] = math.nan
    return stamps.next(m, future=variant == 4)


def _poison(variant: int | None, nan_at: tuple, inf_at: tuple, neg_inf_at: tuple) -> None:
    """Variants 0 and 3: a NaN at ``nan_at`` (array, index); 1: +inf at ``inf_at``; 2: -inf at ``neg_inf_at``."""
    where = {0: (nan_at, math.nan), 3: (nan_at, math.nan), 1: (inf_at, math.inf), 2: (neg_inf_at, -math.inf)}.get(variant)
    if where is not None:
        (array, index), value = where
        array[index] = value


def _cpg(rng: random.Random, stamps: Stamps, variant: int | None):
    from huhr_msgs.msg import CpgState

    m = CpgState()
    m.u = [rng.uniform(-1, 1) for _ in range(6)]
    m.v = [rng.uniform(-1, 1) for _ in range(6)]
    m.stance = [v <= 0 for v in m.v]
    _poison(variant, (m.u, 0), (m.v, 2), (m.u, 5))
    return stamps.next(m, future=variant == 4)


def _efforts(rng: random.Random, stamps: Stamps, variant: int | None):
    from huhr_msgs.msg import HipEfforts

    m = HipEfforts()
    m.effort = [rng.uniform(-8, 8) for _ in range(6)]
    _poison(variant, (m.effort, 3), (m.effort, 1), (m.effort, 0))
    return stamps.next(m, future=variant == 4)


MAKERS = {"imu": _imu, "joint_states": _joints, "wall_distance": _range, "gait_mode": _mode, "desired_yaw": _yaw,
          "hip_targets": _targets, "cpg_state": _cpg, "hip_efforts": _efforts, "depth": _depth}


@pytest.fixture(scope="module")
def fuzzed(tmp_path_factory):
    from builtin_interfaces.msg import Time
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import FluidPressure, Imu, JointState, Range
    from std_msgs.msg import Float64

    from huhr_msgs.msg import CpgState, GaitMode, HipEfforts, HipTargets, ThrusterCommand
    from huhr_ros import qos
    from huhr_ros.processes import DiagnosticsWatch, Graph, start_controllers

    assert BATCH < qos.WRITER_DEPTH, "a batch must fit in the publishers' history"

    types = {"imu": Imu, "joint_states": JointState, "wall_distance": Range, "gait_mode": GaitMode, "desired_yaw": Float64,
             "hip_targets": HipTargets, "cpg_state": CpgState, "hip_efforts": HipEfforts, "depth": FluidPressure}
    ns = f"/fuzz_{os.getpid()}"
    logs = Path(tmp_path_factory.mktemp("fuzz_logs"))
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    graph = Graph("huhr_fuzzer")
    outputs: dict[str, list] = {name: [] for name in ("gait_mode", "cpg_state", "hip_targets", "hip_efforts", "thrust")}
    for name, t in (("gait_mode", GaitMode), ("cpg_state", CpgState), ("hip_targets", HipTargets), ("hip_efforts", HipEfforts),
                    ("thrust", ThrusterCommand)):
        graph.collect(t, f"{ns}/{name}", into=outputs[name])
    pubs = {name: graph.publisher(t, f"{ns}/{name}") for name, t in types.items()}
    clock = graph.publisher(Clock, "/clock")
    diags = {n: DiagnosticsWatch(graph, f"{ns}/{n}") for n in NODES}
    procs = start_controllers(logs, ns, {"diagnostics_period": 0.02}, env)
    sent: dict[str, int] = {}
    try:
        def connected() -> bool:
            return all(p.get_subscription_count() >= len(SUBSCRIBERS[n]) for n, p in pubs.items()) and all(
                d.latest for d in diags.values())

        assert graph.spin_until(lambda: connected() or any(not p.running() for p in procs.values()), 90.0), "nodes did not connect"
        for _ in range(20):  # the nodes' clocks start: from now on, a stamp 100 s ahead is from the future
            clock.publish(Clock(clock=Time(sec=int(CLOCK_S))))
            graph.spin_for(0.05)
        rng, stamps = random.Random(6), Stamps()
        sent = {topic: 0 for topic in MAKERS}
        total = 0
        while total < PER_TOPIC:
            for topic, make in MAKERS.items():  # every topic at once: each has its own queue
                for i in range(total, total + BATCH):
                    stamps.k = i
                    random_one = i % (RANDOM_EVERY + 1) == RANDOM_EVERY
                    pubs[topic].publish(make(rng, stamps, None if random_one else i % 5))
                    sent[topic] += 0 if random_one else 1
            total += BATCH

            def caught_up() -> bool:
                return all(diags[n].count(f"rejected_{t}") >= sent[t] for t in MAKERS for n in SUBSCRIBERS[t])

            assert graph.spin_until(lambda: caught_up() or any(not p.running() for p in procs.values()), 60.0), (
                total, {(t, n): (diags[n].count(f"rejected_{t}"), sent[t]) for t in MAKERS for n in SUBSCRIBERS[t]
                        if diags[n].count(f"rejected_{t}") != sent[t]})
        graph.spin_for(0.5)
        alive = {name: p.running() for name, p in procs.items()}
        rejected = {t: {n: diags[n].count(f"rejected_{t}") for n in SUBSCRIBERS[t]} for t in MAKERS}
        yield {"sent": sent, "alive": alive, "rejected": rejected, "outputs": outputs, "logs": logs}
    finally:
        for p in procs.values():
            p.stop()
        graph.close()


def test_no_node_dies(fuzzed) -> None:
    assert all(fuzzed["alive"].values()), fuzzed["alive"]


def test_every_malformed_message_is_counted_by_every_node_that_receives_it(fuzzed) -> None:
    for topic, n in fuzzed["sent"].items():
        assert n >= PER_TOPIC * RANDOM_EVERY // (RANDOM_EVERY + 1)
        for node, count in fuzzed["rejected"][topic].items():
            assert count == n, (topic, node, count, n)


def test_no_output_is_non_finite_or_out_of_limits(fuzzed) -> None:
    p = load_params()
    out = {topic: [m for m in msgs if m.header.frame_id != FUZZ_FRAME] for topic, msgs in fuzzed["outputs"].items()}
    assert all(out[topic] for topic in ("gait_mode", "cpg_state", "hip_targets", "hip_efforts")), {t: len(m) for t, m in out.items()}
    for msg in out["hip_efforts"]:
        e = np.asarray(msg.effort)
        assert np.all(np.isfinite(e)) and np.all(np.abs(e) <= p.hip_motor.effort_limit), e
    for msg in out["thrust"]:
        t = np.asarray(msg.thrust)
        assert np.all(np.isfinite(t)) and np.all(np.abs(t) <= p.thrusters.limit), t
    for msg in out["hip_targets"]:
        assert np.all(np.isfinite(msg.position)) and np.all(np.isfinite(msg.velocity)), (msg.position, msg.velocity)
    for msg in out["cpg_state"]:
        assert np.all(np.isfinite(msg.u)) and np.all(np.isfinite(msg.v)), (msg.u, msg.v)
    for msg in out["gait_mode"]:
        assert np.all(np.isfinite(msg.leg_wall_pitch))
