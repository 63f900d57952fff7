"""Helper process for tests/test_msgs_roundtrip.py (not a test module itself).

Publishes one huhr_msgs/ThrusterCommand, described by a JSON argument, again
and again on a given topic until it is killed or its lifetime runs out:

    python tests/roundtrip_publisher.py TOPIC JSON [LIFETIME_S]

Publishing repeatedly sidesteps the race between DDS discovery and the first
message. It prints "READY" once its publisher exists.
"""

from __future__ import annotations

import json
import sys
import time


def build_message(spec: dict):
    from geometry_msgs.msg import Vector3, Wrench

    from huhr_msgs.msg import ThrusterCommand

    msg = ThrusterCommand()
    msg.header.frame_id = spec["frame_id"]
    msg.header.stamp.sec = spec["stamp"][0]
    msg.header.stamp.nanosec = spec["stamp"][1]
    msg.thrust = [float(x) for x in spec["thrust"]]
    msg.saturated = [bool(x) for x in spec["saturated"]]

    def wrench(w):
        return Wrench(force=Vector3(x=w[0], y=w[1], z=w[2]), torque=Vector3(x=w[3], y=w[4], z=w[5]))

    msg.requested = wrench(spec["requested"])
    msg.unallocated = wrench(spec["unallocated"])
    return msg


def main(argv: list[str]) -> int:
    topic, spec_json = argv[1], argv[2]
    lifetime = float(argv[3]) if len(argv) > 3 else 60.0
    spec = json.loads(spec_json)

    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from huhr_msgs.msg import ThrusterCommand

    rclpy.init()
    node = rclpy.create_node("huhr_roundtrip_publisher")
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    pub = node.create_publisher(ThrusterCommand, topic, qos)
    msg = build_message(spec)
    print("READY", flush=True)
    deadline = time.monotonic() + lifetime
    # rclpy's signal handlers turn SIGINT/SIGTERM into a context shutdown: stop quietly then.
    try:
        while rclpy.ok() and time.monotonic() < deadline:
            pub.publish(msg)
            time.sleep(0.05)
    except Exception:
        if rclpy.ok():
            raise
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
