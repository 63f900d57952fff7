"""Helper process for tests/test_driver_check.py (not a test module itself): a deliberately bad driver.

    python tests/fake_driver.py NAMESPACE [LIFETIME_S]

It publishes ``imu``, ``joint_states`` and ``wall_distance`` every 20 ms of wall time and
``/diagnostics`` every 200 ms, and subscribes to ``hip_efforts`` and ``thrust``, breaking the
driver contract (docs/driver-contract.md) on purpose:

- joint names ``leg_1``..``leg_6`` (the controllers expect ``hip_1``..``hip_6``);
- ``joint_states.velocity[2]`` is NaN in every 7th sample;
- stamps jitter by up to +-6 ms around k x 20 ms, and every 25th goes 30 ms back;
- ``orientation_covariance`` has a negative diagonal entry, and the quaternion's norm is 1.1;
- ``wall_distance`` is published best effort (rclpy's qos_profile_sensor_data);
- under command silence it keeps applying the last hip command and the last thrust forever: the
  effort in joint_states stays the last command, and ``thrust_scale`` on /diagnostics stays 1.

It prints "READY" once its publishers exist.
"""

from __future__ import annotations

import math
import random
import sys
import time

PERIOD_NS = 20_000_000
JITTER_NS = 6_000_000
BACK_EVERY = 25
BACK_NS = 30_000_000
NAMES = [f"leg_{i}" for i in range(1, 7)]


def main(argv: list[str]) -> int:
    namespace = argv[1]
    lifetime = float(argv[2]) if len(argv) > 2 else 120.0

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rclpy.executors import ExternalShutdownException
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Imu, JointState, Range

    from huhr_msgs.msg import HipEfforts, ThrusterCommand
    from huhr_ros import qos
    from huhr_ros.msgs import time_from_ns

    rclpy.init()
    node = rclpy.create_node("fake_driver", namespace=namespace)
    pub_imu = node.create_publisher(Imu, "imu", qos.CONTROL)
    pub_joints = node.create_publisher(JointState, "joint_states", qos.CONTROL)
    pub_range = node.create_publisher(Range, "wall_distance", qos_profile_sensor_data)
    pub_diag = node.create_publisher(DiagnosticArray, "/diagnostics", qos.DIAGNOSTICS)
    state = {"k": 0, "effort": [0.0] * 6, "thrust": [0.0] * 8, "stamp": 0}
    rng = random.Random(7)

    def on_efforts(msg: HipEfforts) -> None:
        state["effort"] = [float(v) for v in msg.effort]

    def on_thrust(msg: ThrusterCommand) -> None:
        state["thrust"] = [float(v) for v in msg.thrust]

    node.create_subscription(HipEfforts, "hip_efforts", on_efforts, qos.INPUT)
    node.create_subscription(ThrusterCommand, "thrust", on_thrust, qos.INPUT)

    def tick() -> None:
        k = state["k"] = state["k"] + 1
        stamp = k * PERIOD_NS + rng.randint(-JITTER_NS, JITTER_NS)
        if k % BACK_EVERY == 0:
            stamp = state["stamp"] - BACK_NS
        state["stamp"] = stamp
        t = time_from_ns(max(stamp, 0))
        imu = Imu()
        imu.header.stamp, imu.header.frame_id = t, "base_link"
        imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w = 0.0, 0.0, 0.0, 1.1
        imu.linear_acceleration.z = 9.81
        imu.orientation_covariance = [-1e-4 if i == 4 else (1e-4 if i in (0, 8) else 0.0) for i in range(9)]
        imu.angular_velocity_covariance = [4e-6 if i in (0, 4, 8) else 0.0 for i in range(9)]
        imu.linear_acceleration_covariance = [4e-4 if i in (0, 4, 8) else 0.0 for i in range(9)]
        pub_imu.publish(imu)
        js = JointState()
        js.header.stamp = t
        js.name = NAMES
        js.position = [math.pi] * 6
        js.velocity = [0.0, 0.0, math.nan if k % 7 == 0 else 0.0, 0.0, 0.0, 0.0]
        js.effort = list(state["effort"])  # the last command, forever
        pub_joints.publish(js)
        r = Range()
        r.header.stamp, r.header.frame_id = t, "range_sensor"
        r.radiation_type, r.field_of_view, r.min_range, r.max_range, r.range = Range.ULTRASOUND, 0.3, 0.02, 5.0, math.inf
        pub_range.publish(r)
        if k % 10 == 0:
            d = DiagnosticArray()
            d.header.stamp = t
            status = DiagnosticStatus(name=f"{node.get_namespace()}/fake_driver", message="running", hardware_id="fake")
            status.values = [KeyValue(key="thrust_scale", value="1.0"), KeyValue(key="legs_held", value="False")]
            d.status = [status]
            pub_diag.publish(d)

    node.create_timer(PERIOD_NS / 1e9, tick)
    print("READY", flush=True)
    end = time.monotonic() + lifetime
    try:
        while rclpy.ok() and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
    except (KeyboardInterrupt, ExternalShutdownException):  # SIGINT, SIGTERM
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
