"""A driver with other joint names, zero offsets and directions and an upside-down IMU drives the
controllers to the same outputs as the default configuration (docs/driver-contract.md#joint-and-imu-mapping).

A golden bag's sensor messages are turned into what such a driver sends (huhr_ros.mapping's
driver_joints and mounted_imu, the joints renamed and shuffled, the IMU's frame_id changed), and
replayed in process to the four nodes given the matching mapping parameters: every output
matches the bag's within the portable bounds, the discrete fields exactly. Given the default
mapping instead, the same messages are all rejected by frame_id; given the names and frame but
not the signs and the rotation, the outputs are far off. A node counts an IMU of the wrong frame
on /diagnostics, naming both frames, and a bad mapping parameter stops a node with one line, exit 2.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("rclpy")

from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402

from huhr_bag.reader import OUTPUTS, RunBag, read_run  # noqa: E402
from huhr_eval.compare import PORTABLE  # noqa: E402
from huhr_eval.replay import parse_overrides, scenario_file  # noqa: E402
from huhr_eval.replay_inprocess import InProcessReplay  # noqa: E402
from huhr_eval.stepping import ReplayResult  # noqa: E402
from huhr_ros.mapping import DEFAULT_MAPPING, DriverMapping, driver_joints, mapping_parameters, mounted_imu  # noqa: E402
from huhr_ros.testing import ros_test_env  # noqa: E402

GOLDEN = Path(__file__).resolve().parents[1] / "bags" / "golden"
H = math.sqrt(0.5)
DRIVER = DriverMapping(
    joint_names=("leg_lf", "leg_rf", "leg_lm", "leg_rm", "leg_lr", "leg_rr"),
    joint_offsets=(math.pi, 0.0, 1.25, -2.5, math.pi / 2, 0.3),
    joint_signs=(-1.0, 1.0, -1.0, 1.0, 1.0, -1.0),
    imu_rotation=(H, H, 0.0, 0.0),  # 90 degrees of yaw, then 180 of roll: upside down, IMU x along base_link +y
    imu_frame_id="imu_link",
)
ORDER = (3, 0, 5, 1, 4, 2)
"""The order the driver sends its joints in (by hip index)."""


def _as_driver_imu(data: bytes, m: DriverMapping) -> bytes:
    msg = deserialize_message(data, Imu)
    o, w, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
    q, w_imu, a_imu = mounted_imu(m, [o.x, o.y, o.z, o.w], [w.x, w.y, w.z], [a.x, a.y, a.z])
    o.x, o.y, o.z, o.w = q.tolist()
    w.x, w.y, w.z = w_imu.tolist()
    a.x, a.y, a.z = a_imu.tolist()
    msg.header.frame_id = m.imu_frame_id
    return serialize_message(msg)


def _as_driver_joints(data: bytes, m: DriverMapping) -> bytes:
    msg = deserialize_message(data, JointState)
    index = {n: i for i, n in enumerate(msg.name)}
    hips = [index[n] for n in DEFAULT_MAPPING.joint_names]
    pick = lambda values: [values[i] for i in hips] if len(values) else []  # noqa: E731
    p, v, e = driver_joints(m, pick(msg.position), pick(msg.velocity), pick(msg.effort))
    msg.name = [m.joint_names[i] for i in ORDER]
    msg.position = [float(p[i]) for i in ORDER]
    msg.velocity = [float(v[i]) for i in ORDER] if v.size else []
    msg.effort = [float(e[i]) for i in ORDER] if e.size else []
    return serialize_message(msg)


def _as_driver(run: RunBag, m: DriverMapping) -> RunBag:
    """The bag with its imu and joint_states as the driver ``m`` sends them."""
    stepped = dict(run.stepped)
    stepped["imu"] = {t: _as_driver_imu(d, m) for t, d in run.stepped["imu"].items()}
    stepped["joint_states"] = {t: _as_driver_joints(d, m) for t, d in run.stepped["joint_states"].items()}
    return dataclasses.replace(run, stepped=stepped)


def _replay(run: RunBag, parameters: dict) -> ReplayResult:
    ros_test_env()
    _, used = parse_overrides([], None)
    return InProcessReplay(run, used.source, scenario_file(run, None), parameters, PORTABLE).run(progress=False)


@pytest.fixture(scope="module")
def floor() -> RunBag:
    return read_run(GOLDEN / "floor")


def test_the_driver_messages_differ_from_the_bags() -> None:
    """What the replay below is fed is not the bag's in disguise: the joints are renamed, shuffled
    and moved, and the IMU's gravity points down its own z axis."""
    run = read_run(GOLDEN / "floor")
    stamp = min(run.stepped["imu"])
    imu = deserialize_message(_as_driver_imu(run.stepped["imu"][stamp], DRIVER), Imu)
    before = deserialize_message(run.stepped["imu"][stamp], Imu)
    assert before.linear_acceleration.z > 9.0 and imu.linear_acceleration.z < -9.0  # standing on the floor, upside down
    assert imu.header.frame_id == "imu_link"
    joints = deserialize_message(_as_driver_joints(run.stepped["joint_states"][stamp], DRIVER), JointState)
    original = deserialize_message(run.stepped["joint_states"][stamp], JointState)
    assert list(joints.name) == [DRIVER.joint_names[i] for i in ORDER]
    assert joints.position[1] == pytest.approx(-(original.position[0] - math.pi), abs=1e-12)  # hip 1: sign -1, offset pi


@pytest.mark.parametrize("name", ["floor", "climb"])
def test_a_driver_with_other_names_offsets_signs_and_an_upside_down_imu_gives_the_default_outputs(name: str) -> None:
    run = read_run(GOLDEN / name)
    result = _replay(_as_driver(run, DRIVER), mapping_parameters(DRIVER))
    assert result.ok(), (result.problems, [(d.topic, [(f.name, f.max_abs, f.bound) for f in d.beyond()], len(d.missing))
                                           for d in result.diffs if not d.ok()])
    assert {d.topic for d in result.diffs} == set(OUTPUTS) and not result.timeouts
    for d in result.diffs:
        assert d.expected == d.actual == result.steps, d.topic  # every step, none lost
    fields = [f for d in result.diffs for f in d.fields]
    assert all(f.max_abs == 0.0 for f in fields if f.kind == "discrete")  # stance, modes, planes, saturation: exactly
    worst = max(f.max_abs / f.bound for f in fields if f.bound > 0)
    print(f"\n{name}: {result.steps} steps through the driver mapping; the largest difference is {worst:.2g} of its bound")
    assert worst < 1e-2  # a few roundings of the conversions: far inside the bounds


def test_without_the_mapping_the_same_driver_is_rejected_or_misread(floor: RunBag) -> None:
    driver = _as_driver(floor, DRIVER)
    default = _replay(driver, {})  # the default mapping: every imu has the wrong frame_id
    assert all(d.actual == 0 for d in default.diffs if d.topic in ("gait_mode", "cpg_state", "thrust")), [
        (d.topic, d.actual) for d in default.diffs]
    partial = dataclasses.replace(DRIVER, joint_offsets=DEFAULT_MAPPING.joint_offsets, joint_signs=DEFAULT_MAPPING.joint_signs,
                                  imu_rotation=DEFAULT_MAPPING.imu_rotation)
    misread = {d.topic: d for d in _replay(driver, mapping_parameters(partial)).diffs}
    assert "effort" in {f.name for f in misread["hip_efforts"].beyond()}  # the PD on the wrong angles
    assert misread["gait_mode"].beyond() or misread["gait_mode"].missing or misread["cpg_state"].beyond()  # upside down


def test_an_imu_of_another_frame_is_counted_naming_both_frames() -> None:
    import rclpy

    from huhr_cpg.mode_switcher_node import ModeSwitcherNode
    from huhr_ros.testing import imu_msg

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        node = ModeSwitcherNode(context=ctx, parameter_overrides=[rclpy.parameter.Parameter(k, value=v)
                                                                  for k, v in mapping_parameters(DRIVER).items()])
        node.start()
        callback = next(s.callback for s in node.subscriptions if s.topic_name.endswith("/imu"))
        q, _, _ = mounted_imu(DRIVER, [0.0, 0.0, 0.0, 1.0], None, None)
        callback(imu_msg([0.0, 0.0, 0.0, 1.0], 20_000_000))  # frame base_link, as the bridge's default
        assert node.diag.rejected["imu"] == 1
        assert node.diag.last_problem == ("rejected imu: imu: header.frame_id 'base_link' is not imu_frame_id 'imu_link' "
                                          "(the frame the mounting rotation is for)")
        good = imu_msg(q, 40_000_000)
        good.header.frame_id = "imu_link"
        callback(good)
        assert node.diag.rejected["imu"] == 1 and node.diag.steps == 1  # the driver's own frame: a step, on the level floor
        assert node._last is not None and (node._last.mode, node._last.wall_index) == (0, 0)  # climbing the floor, plane 0
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


def test_a_bad_mapping_parameter_stops_a_node_with_one_line_and_exit_2() -> None:
    proc = subprocess.run([sys.executable, "-m", "huhr_cpg.hip_pd_node", "--ros-args", "-p", "joint_signs:=[1, 1, 2, 1, 1, 1]"],
                          env=ros_test_env(), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr[-2000:]
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert lines[0].endswith("/huhr/hip_pd (ROS parameters): parameter 'joint_signs' must be 6 values, each 1 or -1, "
                             "got [1, 1, 2, 1, 1, 1] (exit 2)")
