"""huhr_msgs in the built workspace: the generated types load, and a ThrusterCommand
crosses from one process to another over Fast DDS unchanged.

Needs the colcon environment (`make test` sources it through tools/env.sh).
"""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
import time
import uuid
from pathlib import Path

HERE = Path(__file__).resolve().parent
PUBLISHER = HERE / "roundtrip_publisher.py"
RECEIVE_TIMEOUT_S = 20.0


def test_all_message_types_import_and_have_expected_fields():
    from huhr_msgs.msg import (
        CpgState,
        GaitMode,
        HipEfforts,
        HipTargets,
        LegContacts,
        ThrusterCommand,
    )

    cpg = CpgState()
    assert len(cpg.u) == 6 and len(cpg.v) == 6 and len(cpg.phase) == 6
    assert len(cpg.stance) == 6 and len(cpg.cycle) == 6

    targets = HipTargets()
    for field in ("position", "velocity", "support_angle", "swing_angle", "wall_pitch", "delta_theta"):
        assert len(getattr(targets, field)) == 6, field

    assert len(HipEfforts().effort) == 6

    thr = ThrusterCommand()
    assert len(thr.thrust) == 8 and len(thr.saturated) == 8
    assert thr.requested.force.x == 0.0 and thr.unallocated.torque.z == 0.0

    assert GaitMode.CLIMB == 0
    assert GaitMode.TRANSITION == 1
    mode = GaitMode()
    assert len(mode.leg_wall_pitch) == 6
    assert mode.c1 is False and mode.c2 is False

    contacts = LegContacts()
    assert len(contacts.in_contact) == 6 and len(contacts.normal_force) == 6

    # The interface definitions as rosidl generated them.
    assert ThrusterCommand.get_fields_and_field_types() == {
        "header": "std_msgs/Header",
        "thrust": "double[8]",
        "saturated": "boolean[8]",
        "requested": "geometry_msgs/Wrench",
        "unallocated": "geometry_msgs/Wrench",
    }
    assert CpgState.get_fields_and_field_types()["cycle"] == "uint32[6]"
    assert GaitMode.get_fields_and_field_types()["mode"] == "uint8"


def test_message_types_have_c_type_support():
    from rclpy.type_support import check_for_type_support

    import huhr_msgs.msg as m

    for name in ("CpgState", "HipTargets", "HipEfforts", "ThrusterCommand", "GaitMode", "LegContacts"):
        msg_type = getattr(m, name)
        check_for_type_support(msg_type)  # raises if the typesupport library does not load
        assert msg_type._TYPE_SUPPORT is not None, name


def _expected_spec() -> dict:
    return {
        "frame_id": "base_link",
        "stamp": [12, 345_000_000],
        "thrust": [-3.5, -2.25, -1.0, 0.0, 0.125, 1.5, 2.75, 4.0],
        "saturated": [True, False, False, False, False, False, False, True],
        "requested": [1.0, -2.0, 3.0, 0.1, -0.2, 0.3],
        "unallocated": [0.0, 0.5, -0.5, 0.0, 0.01, -0.01],
    }


def _wrench_list(w) -> list[float]:
    return [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z]


def test_thruster_command_round_trip_between_processes(monkeypatch):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from huhr_msgs.msg import ThrusterCommand

    # Loopback-only discovery in the run's own domain (`make test` picks a random one),
    # for this process and the publisher alike, so concurrent runs stay apart.
    domain = os.environ.get("ROS_DOMAIN_ID") or str(random.randint(1, 100))
    monkeypatch.setenv("ROS_DOMAIN_ID", domain)
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env = dict(os.environ)

    topic = f"/huhr_test/roundtrip_{uuid.uuid4().hex[:12]}"
    spec = _expected_spec()
    proc = subprocess.Popen(
        [sys.executable, str(PUBLISHER), topic, json.dumps(spec), str(RECEIVE_TIMEOUT_S + 20)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    received: list = []
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("huhr_roundtrip_subscriber", context=context)
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        node.create_subscription(ThrusterCommand, topic, received.append, qos)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        deadline = time.monotonic() + RECEIVE_TIMEOUT_S
        while not received and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
            if proc.poll() is not None:
                break
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
        proc.terminate()
        try:
            out, err = proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()

    assert received, (
        f"no ThrusterCommand on {topic} within {RECEIVE_TIMEOUT_S} s "
        f"(domain {domain}, publisher rc={proc.returncode})\nstdout:\n{out}\nstderr:\n{err}"
    )
    msg = received[0]
    assert msg.header.frame_id == spec["frame_id"]
    assert [msg.header.stamp.sec, msg.header.stamp.nanosec] == spec["stamp"]
    assert list(msg.thrust) == spec["thrust"]
    assert list(msg.saturated) == spec["saturated"]
    assert _wrench_list(msg.requested) == spec["requested"]
    assert _wrench_list(msg.unallocated) == spec["unallocated"]


def test_bare_venv_python_sees_the_workspace():
    """`.venv/bin/python`, with no sourced setup script, imports rclpy and every huhr_msgs type
    and serialises each one (the type support libraries load)."""
    venv_python = HERE.parent / ".venv" / "bin" / "python"
    code = (
        "import rclpy, huhr_msgs.msg as m\n"
        "from rclpy.serialization import serialize_message, deserialize_message\n"
        "names = ['CpgState', 'HipTargets', 'HipEfforts', 'ThrusterCommand', 'GaitMode', 'LegContacts']\n"
        "for n in names:\n"
        "    t = getattr(m, n)\n"
        "    assert type(deserialize_message(serialize_message(t()), t)) is t\n"
        "print(len(names))\n"
    )
    env = {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/tmp")}
    proc = subprocess.run([str(venv_python), "-c", code], env=env, capture_output=True, text=True, timeout=120, cwd="/")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "6"
