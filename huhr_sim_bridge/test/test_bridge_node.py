"""The sim bridge node as a process, with this test acting as the controller over ROS 2.

Each bridge runs as ``python -m huhr_sim_bridge.bridge_node`` in its own namespace, in the run's
ROS domain (``make test`` picks a random one) with loopback-only discovery. For every
joint_states message the controller here publishes HipEfforts and a ThrusterCommand stamped
with the same stamp, which is what the bridge waits for in lockstep mode.

Needs the colcon environment (``make test`` sources it through tools/env.sh).
"""

from __future__ import annotations

import math
import os
import random
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path
from typing import Callable

import numpy as np
import pytest

from huhr_ros.testing import PERIOD_NS

LOCKSTEP_TIMEOUT = 0.25
DIAG_PERIOD = 0.2
START_TIMEOUT = 30.0


@pytest.fixture(scope="module")
def ros_env():
    """This run's domain and loopback-only discovery, for this process and the bridges alike."""
    saved = {k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")}
    os.environ["ROS_DOMAIN_ID"] = os.environ.get("ROS_DOMAIN_ID") or str(random.randint(1, 100))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    yield dict(os.environ)
    for k, v in saved.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


def unique_ns(tag: str) -> str:
    return f"/huhr_test_{tag}_{uuid.uuid4().hex[:8]}"


def stamp_ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Bridge:
    """One bridge process; its output goes to a log file (read back on failure)."""

    def __init__(self, env: dict, log: Path, ns: str, *params: str) -> None:
        self.ns, self.log = ns, log
        args = ["-r", f"__ns:={ns}", "-p", f"lockstep_timeout:={LOCKSTEP_TIMEOUT}", "-p", f"diagnostics_period:={DIAG_PERIOD}"]
        for p in params:
            args += ["-p", p]
        self._out = open(log, "w")  # noqa: SIM115 (closed in stop)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "huhr_sim_bridge.bridge_node", "--ros-args", *args],
            env=env, stdout=self._out, stderr=subprocess.STDOUT, text=True,
        )

    def output(self) -> str:
        self._out.flush()
        return self.log.read_text()

    def wait(self, timeout: float) -> int:
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            pytest.fail(f"bridge {self.ns} still running after {timeout} s\n{self.output()}")

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._out.close()


class Graph:
    """One rclpy context and executor in this process, holding the controllers."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)

    def spin_until(self, pred: Callable[[], bool], timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if pred():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return pred()

    def spin_for(self, seconds: float) -> None:
        self.spin_until(lambda: False, seconds)

    def close(self) -> None:
        self.executor.shutdown()
        self.rclpy.try_shutdown(context=self.context)


class Controller:
    """Answers each sensor step of one bridge with zero efforts and the given thrust."""

    def __init__(self, graph: Graph, ns: str, thrust=None) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from nav_msgs.msg import Odometry
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import FluidPressure, Imu, JointState
        from std_srvs.srv import Trigger

        from huhr_msgs.msg import HipEfforts, ThrusterCommand

        self.graph, self.ns = graph, ns
        self.HipEfforts, self.ThrusterCommand = HipEfforts, ThrusterCommand
        self.node = graph.rclpy.create_node("test_controller", namespace=ns, context=graph.context)
        # keep all: on a loaded machine this process may lag more than 10 samples behind a bridge
        qos = QoSProfile(depth=10, history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
        self.thrust = np.zeros(8) if thrust is None else np.asarray(thrust, dtype=float)
        self.answer = True
        self.poison_next = False  # send a NaN HipEfforts and a NaN ThrusterCommand before the next answer
        self.joint_stamps: list[int] = []
        self.joint_wall: list[float] = []  # arrival, time.monotonic()
        self.imu_stamps: list[int] = []
        self.depth: dict[int, tuple[str, float]] = {}  # stamp -> (frame_id, absolute pressure in Pa)
        self.clock_stamps: list[int] = []
        self.truth: list[tuple[int, np.ndarray]] = []
        self.orientation: dict[int, np.ndarray] = {}  # stamp -> base_link's true orientation (x, y, z, w)
        self.diagnostics: list = []
        self.pub_efforts = self.node.create_publisher(HipEfforts, "hip_efforts", qos)
        self.pub_thrust = self.node.create_publisher(ThrusterCommand, "thrust", qos)
        self.node.create_subscription(JointState, "joint_states", self._on_joints, qos)
        self.node.create_subscription(Imu, "imu", lambda m: self.imu_stamps.append(stamp_ns(m.header.stamp)), qos)
        self.node.create_subscription(FluidPressure, "depth", lambda m: self.depth.__setitem__(
            stamp_ns(m.header.stamp), (m.header.frame_id, m.fluid_pressure)), qos)
        self.node.create_subscription(Odometry, "sim/ground_truth", self._on_truth, qos)
        self.node.create_subscription(Clock, "/clock", lambda m: self.clock_stamps.append(stamp_ns(m.clock)), qos)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, qos)
        self.clients = {name: self.node.create_client(Trigger, name) for name in ("reset", "pause", "resume")}
        self.Trigger = Trigger
        graph.executor.add_node(self.node)

    def _on_joints(self, msg) -> None:
        self.joint_stamps.append(stamp_ns(msg.header.stamp))
        self.joint_wall.append(time.monotonic())
        if not self.answer:
            return
        if self.poison_next:
            self.poison_next = False
            self.publish(msg.header.stamp, effort=[0.0, math.nan, 0.0, 0.0, 0.0, 0.0], thrust=[math.nan] * 8)
        self.publish(msg.header.stamp, effort=np.zeros(6), thrust=self.thrust)

    def publish(self, stamp, effort, thrust) -> None:
        e = self.HipEfforts()
        e.header.stamp = stamp
        e.effort = np.asarray(effort, dtype=float)
        t = self.ThrusterCommand()
        t.header.stamp = stamp
        t.header.frame_id = "base_link"
        t.thrust = np.asarray(thrust, dtype=float)
        self.pub_efforts.publish(e)
        self.pub_thrust.publish(t)

    def _on_truth(self, msg) -> None:
        p, o = msg.pose.pose.position, msg.pose.pose.orientation
        self.truth.append((stamp_ns(msg.header.stamp), np.array([p.x, p.y, p.z])))
        self.orientation[stamp_ns(msg.header.stamp)] = np.array([o.x, o.y, o.z, o.w])

    def _on_diag(self, msg) -> None:
        for status in msg.status:
            if status.name == f"{self.ns}/sim_bridge":
                self.diagnostics.append(status)

    def diag(self) -> dict[str, str]:
        """The latest diagnostic values of this bridge ({} before the first report)."""
        return {kv.key: kv.value for kv in self.diagnostics[-1].values} if self.diagnostics else {}

    def count(self, key: str) -> int:
        return int(self.diag().get(key, "0"))

    def call(self, service: str, timeout: float = 10.0):
        client = self.clients[service]
        assert self.graph.spin_until(client.service_is_ready, timeout), f"service {self.ns}/{service} not available"
        future = client.call_async(self.Trigger.Request())
        assert self.graph.spin_until(future.done, timeout), f"no answer from {self.ns}/{service}"
        return future.result()

    def wait_steps(self, n: int, timeout: float = 15.0) -> bool:
        target = len(self.joint_stamps) + n
        return self.graph.spin_until(lambda: len(self.joint_stamps) >= target, timeout)


def assert_one_period_per_step(stamps: list[int]) -> None:
    diffs = np.diff(np.asarray(stamps, dtype=np.int64))
    assert diffs.size > 0
    assert np.all(diffs == PERIOD_NS), f"stamp steps {sorted(set(diffs.tolist()))} ns, expected exactly {PERIOD_NS}"


# --- one lockstep bridge, shared by the tests below (they run in file order) ------------------

@pytest.fixture(scope="module")
def lockstep(ros_env, tmp_path_factory):
    graph = Graph()
    ns = unique_ns("lock")
    ctl = Controller(graph, ns)
    bridge = Bridge(ros_env, tmp_path_factory.mktemp("bridge") / "lockstep.log", ns, "duration:=120.0")
    try:
        if not graph.spin_until(lambda: len(ctl.joint_stamps) >= 5 or bridge.proc.poll() is not None, START_TIMEOUT) or bridge.proc.poll():
            pytest.fail(f"no sensor steps from the bridge within {START_TIMEOUT} s\n{bridge.output()}")
        yield ctl, bridge
    finally:
        bridge.stop()
        graph.close()


def test_a_b_sim_time_advances_one_period_per_step_and_the_robot_rises(lockstep) -> None:
    ctl, bridge = lockstep
    i0, t0 = len(ctl.joint_stamps), len(ctl.truth)
    assert ctl.wait_steps(60), bridge.output()
    stamps = ctl.joint_stamps[i0:]
    assert_one_period_per_step(stamps)
    # every sensor of a step carries the step's stamp, and /clock announced it
    assert set(stamps[:-5]) <= set(ctl.imu_stamps) and set(stamps[:-5]) <= set(ctl.clock_stamps)
    truth = ctl.truth[t0:]
    assert_one_period_per_step([s for s, _ in truth])
    # zero thrust: buoyancy exceeds weight (B = 1.02 G), so it rises off the floor
    z = np.array([p[2] for _, p in truth])
    assert z[-1] - z[0] > 0.01, f"z went from {z[0]:.4f} to {z[-1]:.4f} m"
    assert np.all(np.diff(z[len(z) // 2:]) > 0)
    # the depth sensor: each step's pressure, in its frame, gives base_link's height within its noise (huhr_core.depth)
    from huhr_core.depth import DEPTH_FRAME, DepthModel
    from huhr_core.params import load_params

    params = load_params()
    model, sigma = DepthModel.from_params(params), params.sensors.depth_noise
    err = np.array([model.base_z(ctl.depth[s][1], ctl.orientation[s]) - p[2] for s, p in truth if s in ctl.depth])
    assert err.size >= len(truth) - 5 and {ctl.depth[s][0] for s, _ in truth if s in ctl.depth} == {DEPTH_FRAME}
    assert np.all(np.abs(err) < 5 * model.base_z_std(sigma)), err
    assert ctl.graph.spin_until(lambda: ctl.count("steps") > 0, 5.0)
    assert ctl.count("rejected_total") == 0
    # a stale (late) answer only follows a lockstep timeout, which only discovery at start may cause
    assert ctl.count("stale_hip_efforts") <= ctl.count("lockstep_timeouts") <= 1, ctl.diag()
    assert ctl.count("stale_thrust") <= ctl.count("lockstep_timeouts"), ctl.diag()


def test_c_nan_command_is_rejected_counted_and_never_reaches_the_sim(lockstep) -> None:
    ctl, bridge = lockstep
    before_e, before_t = ctl.count("rejected_hip_efforts"), ctl.count("rejected_thrust")
    timeouts = ctl.count("lockstep_timeouts")
    ctl.poison_next = True
    ok = ctl.graph.spin_until(
        lambda: ctl.count("rejected_hip_efforts") > before_e and ctl.count("rejected_thrust") > before_t, 5.0)
    assert ok, f"rejections not reported: {ctl.diag()}\n{bridge.output()}"
    assert "not finite" in ctl.diag()["last_rejection"]
    assert any(s.level == s.WARN and "rejected" in s.message for s in ctl.diagnostics)
    i0 = len(ctl.truth)
    assert ctl.wait_steps(10)
    assert np.all(np.isfinite(np.array([p for _, p in ctl.truth[i0:]])))
    assert_one_period_per_step([s for s, _ in ctl.truth[i0:]])
    # the valid command sent right after the NaN one was taken: no timeout for that step
    assert ctl.count("lockstep_timeouts") == timeouts, ctl.diag()


def test_disturbance_in_world_acts_and_one_in_another_frame_is_rejected(lockstep) -> None:
    from geometry_msgs.msg import WrenchStamped
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    ctl, bridge = lockstep
    pub = ctl.node.create_publisher(WrenchStamped, "disturbance", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    assert ctl.graph.spin_until(lambda: pub.get_subscription_count() > 0, 5.0)
    msg = WrenchStamped()
    msg.header.frame_id = "base_link"
    msg.wrench.force.z = -30.0
    before = ctl.count("rejected_disturbance")
    pub.publish(msg)
    assert ctl.graph.spin_until(lambda: ctl.count("rejected_disturbance") == before + 1, 5.0), ctl.diag()
    assert "frame_id 'base_link'" in ctl.diag()["last_rejection"]
    # 30 N down in world, against a net buoyancy of about 2.3 N: it stops rising and sinks
    msg.header.frame_id = "world"
    pub.publish(msg)
    i0 = len(ctl.truth)
    assert ctl.wait_steps(30)
    z = np.array([p[2] for _, p in ctl.truth[i0:]])
    msg.wrench.force.z = 0.0
    pub.publish(msg)
    assert z[-1] < z[5] - 0.01, f"z {z[5]:.4f} -> {z[-1]:.4f} m under a 30 N downward disturbance"
    ctl.node.destroy_publisher(pub)


def test_d_lockstep_timeout_keeps_stepping_and_is_reported(lockstep) -> None:
    ctl, bridge = lockstep
    before = ctl.count("lockstep_timeouts")
    i0 = len(ctl.joint_stamps)
    ctl.answer = False
    start = time.monotonic()
    ok = ctl.graph.spin_until(lambda: ctl.count("lockstep_timeouts") >= before + 3, 10.0)
    assert ok, f"timeouts not reported: {ctl.diag()}\n{bridge.output()}"
    silent = ctl.joint_stamps[i0:]
    assert len(silent) >= 3, "the bridge stopped stepping while the controller was silent"
    assert_one_period_per_step(silent)
    # about one step per lockstep_timeout of wall time
    assert time.monotonic() - start >= 2 * LOCKSTEP_TIMEOUT
    warn = [s for s in ctl.diagnostics if s.level == s.WARN and "lockstep timeout" in s.message]
    assert warn and "no hip_efforts and no thrust" in warn[-1].message
    ctl.answer = True
    t = time.monotonic()
    assert ctl.wait_steps(20, timeout=10.0)
    assert time.monotonic() - t < 20 * LOCKSTEP_TIMEOUT, "lockstep did not pick up the controller again"
    assert_one_period_per_step(ctl.joint_stamps[i0:])


def test_pause_holds_the_sim_and_resume_continues(lockstep) -> None:
    ctl, bridge = lockstep
    res = ctl.call("pause")
    assert res.success and res.message.startswith("paused")
    ctl.graph.spin_for(0.1)  # what was in flight
    n = len(ctl.joint_stamps)
    ctl.graph.spin_for(3 * LOCKSTEP_TIMEOUT)
    assert len(ctl.joint_stamps) == n, "stepped while paused"
    assert ctl.graph.spin_until(lambda: ctl.diag().get("paused") == "true", 5.0)
    timeouts = ctl.count("lockstep_timeouts")
    assert ctl.call("resume").success
    assert ctl.wait_steps(10)
    assert_one_period_per_step(ctl.joint_stamps[n - 1:])
    assert ctl.count("lockstep_timeouts") == timeouts, "a pause was counted as a lockstep timeout"


def _set(ctl, **values):
    """SetParameters on the bridge; the list of results."""
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    client = ctl.node.create_client(SetParameters, "sim_bridge/set_parameters")
    assert ctl.graph.spin_until(client.service_is_ready, 10.0)
    request = SetParameters.Request(parameters=[
        Parameter(name=k, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=float(v))) for k, v in values.items()])
    future = client.call_async(request)
    assert ctl.graph.spin_until(future.done, 10.0)
    ctl.node.destroy_client(client)
    return future.result().results


def test_pause_at_pauses_at_the_last_step_before_it_and_pacing_holds_each_step(lockstep) -> None:
    ctl, bridge = lockstep
    assert ctl.call("pause").success  # hold still while pause_at is set: the bridge outruns a service call
    ctl.graph.spin_for(0.2)
    now = ctl.joint_stamps[-1]
    target = now + 15 * PERIOD_NS + PERIOD_NS // 2  # between two steps
    [r] = _set(ctl, pause_at=target / 1e9)
    assert r.successful, r.reason
    try:
        assert ctl.call("resume").success
        assert ctl.graph.spin_until(lambda: ctl.joint_stamps[-1] >= target - PERIOD_NS, 10.0), bridge.output()
        ctl.graph.spin_for(3 * LOCKSTEP_TIMEOUT)
        last = ctl.joint_stamps[-1]
        assert last < target <= last + PERIOD_NS, (last, target)  # exactly the last step before pause_at
        assert ctl.graph.spin_until(lambda: ctl.diag().get("paused") == "true", 10.0)
    finally:
        assert ctl.call("resume").success
    assert ctl.wait_steps(5)
    # out of range: refused with the reason, and nothing scheduled
    [r] = _set(ctl, pause_at=1e12)
    assert not r.successful and "pause_at" in r.reason
    assert not _set(ctl, min_step_wall=-1.0)[0].successful and not _set(ctl, lockstep_timeout=0.0)[0].successful
    assert ctl.wait_steps(10) and ctl.graph.spin_until(lambda: ctl.diag().get("paused") == "false", 5.0)
    assert ctl.wait_steps(10) and ctl.diag().get("paused") == "false", "paused by a refused pause_at"
    assert float(ctl.diag()["lockstep_timeout"]) == LOCKSTEP_TIMEOUT
    # min_step_wall: each step takes at least that long even when its commands are in
    [r] = _set(ctl, min_step_wall=0.1)
    assert r.successful
    n, t0 = len(ctl.joint_stamps), time.monotonic()
    assert ctl.wait_steps(10, timeout=10.0)
    assert time.monotonic() - t0 >= 0.9
    assert _set(ctl, min_step_wall=0.0)[0].successful
    assert_one_period_per_step(ctl.joint_stamps[n - 1:])


def test_e_reset_returns_time_to_zero(lockstep) -> None:
    ctl, bridge = lockstep
    first = ctl.truth[0]
    i0 = len(ctl.joint_stamps)
    res = ctl.call("reset")
    assert res.success and "t = 0" in res.message
    assert ctl.wait_steps(10)
    after = ctl.joint_stamps[i0:]
    k = after.index(0)  # the steps before: those that ran while the call was in flight (its reply and step 0 may come together)
    assert after[:k] == sorted(after[:k]) and 0 not in after[:k], after
    assert after[k:] == [j * PERIOD_NS for j in range(len(after) - k)]
    # back to the initial state: the ground truth at t = 0 is the one at the start of the run
    truth0 = [p for s, p in ctl.truth if s == 0]
    if first[0] == 0:
        np.testing.assert_array_equal(truth0[-1], first[1])
    assert ctl.graph.spin_until(lambda: ctl.count("resets") == 1, 5.0)


# --- bridges of their own ---------------------------------------------------------------------

def test_f_two_bridges_in_two_namespaces_run_side_by_side_without_crosstalk(ros_env, tmp_path) -> None:
    graph = Graph()
    ns_a, ns_b = unique_ns("a"), unique_ns("b")
    # B's controller presses it onto the floor with 10 N on each vertical thruster (T1..T4 push
    # toward the plane); A's has zero thrust and rises. Crossed topics would mix the two.
    ctl_a = Controller(graph, ns_a)
    ctl_b = Controller(graph, ns_b, thrust=[10.0, 10.0, 10.0, 10.0, 0.0, 0.0, 0.0, 0.0])
    a = Bridge(ros_env, tmp_path / "a.log", ns_a, "duration:=1.2")
    b = Bridge(ros_env, tmp_path / "b.log", ns_b, "duration:=1.2", "publish_clock:=false")
    clock_publishers: set[str] = set()  # the namespaces of the nodes that publish /clock, while both run

    def finished() -> bool:
        clock_publishers.update(i.node_namespace for i in ctl_a.node.get_publishers_info_by_topic("/clock"))
        return a.proc.poll() is not None and b.proc.poll() is not None

    try:
        done = graph.spin_until(finished, 40.0)
        assert done, f"bridges did not finish\n{a.output()}\n{b.output()}"
        graph.spin_for(0.2)
        assert a.proc.returncode == 0 and b.proc.returncode == 0, f"{a.output()}\n{b.output()}"
    finally:
        a.stop()
        b.stop()
        graph.close()
    for ctl, br in ((ctl_a, a), (ctl_b, b)):
        assert len(ctl.joint_stamps) >= 50, br.output()
        assert ctl.joint_stamps[-1] == 60 * PERIOD_NS
        assert_one_period_per_step(ctl.joint_stamps)
        # a stale (late) answer only follows a lockstep timeout, which only discovery at start may cause
        assert ctl.count("lockstep_timeouts") <= 2, ctl.diag()
        assert ctl.count("stale_hip_efforts") <= ctl.count("lockstep_timeouts"), ctl.diag()
        assert ctl.count("stale_thrust") <= ctl.count("lockstep_timeouts"), ctl.diag()
        assert ctl.count("rejected_total") == 0, ctl.diag()
    rise_a = ctl_a.truth[-1][1][2] - ctl_a.truth[0][1][2]
    rise_b = ctl_b.truth[-1][1][2] - ctl_b.truth[0][1][2]
    assert rise_a > 0.02, rise_a
    assert rise_b < 0.005, rise_b
    # only A publishes /clock. /clock is one global topic: a bridge of another test still shutting
    # down on this domain may add stamps to it, so the test asks the graph who publishes it
    assert ctl_a.clock_stamps and set(ctl_a.joint_stamps) <= set(ctl_a.clock_stamps) | {0}
    assert ns_a in clock_publishers and ns_b not in clock_publishers, clock_publishers


def test_realtime_mode_runs_at_the_real_time_factor_with_the_latest_commands(ros_env, tmp_path) -> None:
    graph = Graph()
    ns = unique_ns("rt")
    ctl = Controller(graph, ns)
    ctl.answer = False  # realtime does not wait: it steps with whatever came last (here nothing)
    bridge = Bridge(ros_env, tmp_path / "rt.log", ns, "mode:=realtime", "real_time_factor:=2.0", "duration:=1.0")
    try:
        assert graph.spin_until(lambda: len(ctl.joint_stamps) > 0 or bridge.proc.poll() is not None, START_TIMEOUT)
        assert ctl.joint_stamps, bridge.output()
        assert graph.spin_until(lambda: bridge.proc.poll() is not None, 20.0), bridge.output()
        graph.spin_for(0.2)
        assert bridge.proc.returncode == 0, bridge.output()
    finally:
        bridge.stop()
        graph.close()
    assert_one_period_per_step(ctl.joint_stamps)
    assert ctl.joint_stamps[-1] == 50 * PERIOD_NS
    sim = (ctl.joint_stamps[-1] - ctl.joint_stamps[0]) / 1e9
    wall = ctl.joint_wall[-1] - ctl.joint_wall[0]
    # Paced: never ahead of real_time_factor (unpaced it would run many times faster; the physics alone
    # runs at about 60x). Whether it keeps up on a loaded machine is a benchmark figure (huhr bench,
    # realtime), not a test: on 2 busy cores this test once measured 1.2x against the 2x asked for.
    assert sim / wall <= 2.0 * 1.35, f"{sim:.3f} sim s in {wall:.3f} wall s"
    assert ctl.count("lockstep_timeouts") == 0 and ctl.diag()["mode"] == "realtime"


# --- a bridge that acts as a real driver (huhr_sim_bridge.emulation, huhr_ros.mapping) -------------

HALF = math.sqrt(0.5)
DRIVER_MAPPING = {  # another driver's names, zeros and directions, and its IMU turned 90 deg about x
    "joint_names": ["lf", "lm", "lr", "rf", "rm", "rr"], "joint_offsets": [math.pi, 0.0, 0.5, -0.5, 1.0, 0.0],
    "joint_signs": [-1, 1, -1, 1, -1, 1], "imu_rotation": [HALF, 0.0, 0.0, HALF], "imu_frame_id": "imu_link"}
JITTER = {"joint_stamp_offset_min": 0.002, "joint_stamp_offset_max": 0.008}


def _param(name: str, value) -> str:
    text = "[" + ", ".join(str(v) for v in value) + "]" if isinstance(value, list) else str(value)
    return f"{name}:={text}"


class Sensors:
    """Best-effort readers of one bridge's sensors (rclpy's sensor-data QoS, a deep history):
    each message with its arrival on the system clock."""

    def __init__(self, ctl: Controller) -> None:
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import FluidPressure, Imu, JointState, Range

        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.msgs: dict[str, list] = {"imu": [], "joint_states": [], "wall_distance": [], "depth": []}
        for topic, msg_type in (("imu", Imu), ("joint_states", JointState), ("wall_distance", Range), ("depth", FluidPressure)):
            ctl.node.create_subscription(msg_type, topic, lambda m, t=topic: self.msgs[t].append((time.time_ns(), m)), qos)

    def stamps(self, topic: str) -> list[int]:
        return [stamp_ns(m.header.stamp) for _, m in self.msgs[topic]]


def _angle(a, b) -> float:
    """Degrees between two orientations (quaternions x, y, z, w)."""
    return math.degrees(2 * math.acos(min(1.0, abs(float(np.dot(a, b))))))


def test_a_bridge_acts_as_a_real_driver_best_effort_jittered_dropping_and_mapped(ros_env, tmp_path) -> None:
    """Two bridges in realtime mode, both best effort, joint_states 2-8 ms after the imu: A on sim
    stamps, with 10 % drops and another driver's mapping; B on the system clock. What they send is
    checked against the emulation's seeded draws (A) and against this process's clock (B)."""
    from huhr_ros.mapping import DriverMapping, base_imu, paper_joints
    from huhr_sim_bridge.emulation import SENSOR_TOPICS, Emulation, SensorDraws

    graph = Graph()
    ns_a, ns_b = unique_ns("drv_a"), unique_ns("drv_b")
    ctl_a, ctl_b = Controller(graph, ns_a), Controller(graph, ns_b)
    sensors_a, sensors_b = Sensors(ctl_a), Sensors(ctl_b)
    common = ["mode:=realtime", "duration:=1.0", "publish_clock:=false", "sensor_reliability:=best_effort",
              *(_param(k, v) for k, v in JITTER.items())]
    a = Bridge(ros_env, tmp_path / "a.log", ns_a, *common, "seed:=3", "drop_rate:=0.1",
               *(_param(k, v) for k, v in DRIVER_MAPPING.items()))
    b = Bridge(ros_env, tmp_path / "b.log", ns_b, *common, "stamp_clock:=wall")
    try:
        done = graph.spin_until(lambda: a.proc.poll() is not None and b.proc.poll() is not None, 40.0)
        assert done, f"bridges did not finish\n{a.output()}\n{b.output()}"
        graph.spin_for(0.3)
        assert a.proc.returncode == 0 and b.proc.returncode == 0, f"{a.output()}\n{b.output()}"
    finally:
        a.stop()
        b.stop()
        graph.close()
    steps = 50  # 1 s of 20 ms steps: step 0 .. 50 published
    # QoS: a reliable reader does not match a best-effort writer (the controllers' imu_reliability is for this)
    assert ctl_a.joint_stamps == [] and ctl_a.imu_stamps == [] and ctl_b.imu_stamps == []
    for ctl in (ctl_a, ctl_b):
        assert int(ctl.diag()["steps"]) == steps and float(ctl.diag()["sim_time"]) == 1.0, ctl.diag()
        assert ctl.diag()["sensor_reliability"] == "best_effort"

    # A: every message is where the seeded draws put it, and nothing else is missing
    e = Emulation(sensor_reliability="best_effort", joint_stamp_offset_min=0.002, joint_stamp_offset_max=0.008, drop_rate=0.1)
    draws = SensorDraws(e, 3)
    plan = [draws.next() for _ in range(steps + 1)]
    for topic in SENSOR_TOPICS:
        kept = {k for k, d in enumerate(plan) if topic not in d.dropped}
        got = [s // PERIOD_NS for s in sensors_a.stamps(topic)]
        assert set(got) <= kept and len(got) >= 0.9 * len(kept), (topic, sorted(kept - set(got)), got)
        assert int(ctl_a.diag()[f"emulated_drops_{topic}"]) == steps + 1 - len(kept) > 0, (topic, ctl_a.diag())
    for s in sensors_a.stamps("imu") + sensors_a.stamps("wall_distance") + sensors_a.stamps("depth"):
        assert s % PERIOD_NS == 0  # sim stamps: t_k exactly
    offsets = [(s % PERIOD_NS, plan[s // PERIOD_NS].joint_offset_ns) for s in sensors_a.stamps("joint_states")]
    assert all(got == want for got, want in offsets), offsets
    assert all(2_000_000 <= o <= 8_000_000 for o, _ in offsets) and np.std([o for o, _ in offsets]) > 1e6  # jittered
    # ... and published that much later: joint_states of step k arrives after the imu of step k
    imu_at = {stamp_ns(m.header.stamp): t for t, m in sensors_a.msgs["imu"]}
    delays = [t - imu_at[stamp_ns(m.header.stamp) // PERIOD_NS * PERIOD_NS] for t, m in sensors_a.msgs["joint_states"]
              if stamp_ns(m.header.stamp) // PERIOD_NS * PERIOD_NS in imu_at]
    assert delays and np.median(delays) > 1_000_000, delays

    # A's mapping: the driver's names and frame; mapped back as the controllers do, the paper's hips and base_link
    m = DriverMapping(joint_names=tuple(DRIVER_MAPPING["joint_names"]), joint_offsets=tuple(DRIVER_MAPPING["joint_offsets"]),
                      joint_signs=tuple(float(v) for v in DRIVER_MAPPING["joint_signs"]),
                      imu_rotation=tuple(DRIVER_MAPPING["imu_rotation"]), imu_frame_id="imu_link")
    _, first = min(sensors_a.msgs["joint_states"], key=lambda tm: stamp_ns(tm[1].header.stamp))
    assert list(first.name) == DRIVER_MAPPING["joint_names"]
    q, _, _ = paper_joints(m, first.position, first.velocity, first.effort)
    start = np.array([math.pi, 0.0, 0.0, math.pi, math.pi, 0.0])  # tripod {1, 4, 5} at mid-stance, {2, 3, 6} at mid-swing
    assert np.all(np.abs((q - start + math.pi) % (2 * math.pi) - math.pi) < 0.1), q
    assert not np.allclose(first.position, q)  # the driver's own readings differ from the paper's
    for _, msg in sensors_a.msgs["imu"]:
        assert msg.header.frame_id == "imu_link"
        raw = np.array([msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w])
        acc = [msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z]
        base_q, _, base_a = base_imu(m, raw, [0.0, 0.0, 0.0], acc)
        truth = ctl_a.orientation.get(stamp_ns(msg.header.stamp))
        if truth is not None:  # within the IMU's noise (1 deg RMS in yaw) of the truth; the IMU's own frame 90 deg off
            assert _angle(base_q, truth) < 5.0 and abs(_angle(raw, truth) - 90.0) < 5.0
        # nearly level and nearly at rest: the specific force is g up base_link's z, along the IMU's y
        assert abs(base_a[2] - 9.81) < 0.5 and abs(acc[1] - 9.81) < 0.5, (acc, base_a)

    # B: stamped with the system clock when taken, one period apart, joint_states 2-8 ms after its imu
    imu_b = sensors_b.msgs["imu"]
    assert len(imu_b) >= 0.9 * (steps + 1)
    for arrived, msg in imu_b:
        assert 0 <= arrived - stamp_ns(msg.header.stamp) < 500_000_000, (arrived, stamp_ns(msg.header.stamp))
    stamps = np.array(sensors_b.stamps("imu"))
    assert np.all(np.diff(stamps) > 0) and 0.75 * PERIOD_NS < np.median(np.diff(stamps)) < 1.25 * PERIOD_NS
    pairs = [j - stamps[stamps <= j].max() for j in sensors_b.stamps("joint_states") if (stamps <= j).any()]
    pairs = [p for p in pairs if p < PERIOD_NS]  # joint_states whose imu came
    assert len(pairs) >= 0.9 * (steps + 1) and all(2_000_000 <= p <= 8_000_000 for p in pairs), pairs


@pytest.mark.parametrize(
    "param, words",
    [
        ("mode:=fast", ["parameter 'mode'", "'lockstep' or 'realtime'", "'fast'"]),
        ("params_file:=/nonexistent/huhr.params.yaml", ["/nonexistent/huhr.params.yaml", "no such file"]),
        ("stamp_clock:=wall", ["parameter 'stamp_clock'", "needs mode 'realtime'"]),
        ("drop_rate:=1.5", ["parameter 'drop_rate'", "[0, 1]", "1.5"]),
        ("joint_signs:=[1, 1, 1, 1, 1, 2]", ["parameter 'joint_signs'", "each 1 or -1"]),
    ],
)
def test_bad_parameter_is_one_line_and_exit_2(ros_env, tmp_path, param: str, words: list[str]) -> None:
    bridge = Bridge(ros_env, tmp_path / "bad.log", unique_ns("bad"), param)
    try:
        rc = bridge.wait(30.0)
    finally:
        bridge.stop()
    out = bridge.log.read_text()
    lines = [line for line in out.splitlines() if line.strip()]
    assert rc == 2, out
    assert "Traceback" not in out
    assert len(lines) == 1 and "[ERROR]" in lines[0], out
    for w in words:
        assert w in lines[0], out
