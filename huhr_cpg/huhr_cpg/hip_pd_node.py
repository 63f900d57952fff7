"""The hip PD node ``hip_pd``: tau of (15) from the hip targets and the encoders.

    ros2 run huhr_cpg hip_pd_node
    python -m huhr_cpg.hip_pd_node --ros-args -r __ns:=/robot2

For each step t_k it joins ``joint_states`` (q_i modulo 2 pi, the joints named ``joint_names``,
through ``joint_offsets`` and ``joint_signs``: huhr_ros.mapping) and ``hip_targets`` (unwrapped
q_i^d) stamped t_k and publishes ``hip_efforts`` stamped t_k, in the paper's convention:
huhr_core.pd.pd_torque with the wrapped position error, k_p = hip_motor.kp, k_d = hip_motor.kd,
clamped to +-hip_motor.effort_limit. A non-finite input is rejected (that step gets no command;
the driver holds the last one). An empty joint_states.velocity reads as zeros.

Safe state (huhr_ros.watchdog, ``safety.watchdog_timeout``): when ``hip_targets`` is silent (the
cpg node died), the PD holds the last targets it had, with target velocity 0, on the fresh
encoders. When ``joint_states`` is silent it cannot close the loop and publishes nothing: the
driver's command-silence rule then holds the legs (huhr_sim_bridge.hold, docs/driver-contract.md). Either way
/diagnostics is ERROR.

Topics (relative; default namespace /huhr); QoS and time: huhr_ros.qos, huhr_ros.node (docs/nodes.md):
  subscribes  joint_states (sensor_msgs/JointState), hip_targets (huhr_msgs/HipTargets),
              /clock when use_sim_time
  publishes   hip_efforts (huhr_msgs/HipEfforts), /diagnostics

hip_motor.kp, hip_motor.kd and hip_motor.effort_limit may be set while running.

Parameters (huhr_ros.mapping; docs/driver-contract.md#joint-and-imu-mapping):
  joint_names, joint_offsets, joint_signs: the driver's joints (default hip_1..hip_6, 0, +1).
"""

from __future__ import annotations

import sys

import numpy as np
from sensor_msgs.msg import JointState

from huhr_core.pd import pd_torque
from huhr_msgs.msg import HipEfforts, HipTargets
from huhr_ros import msgs, qos
from huhr_ros.mapping import declare_driver_mapping, describe
from huhr_ros.node import ControllerNode, run
from huhr_ros.sync import Joined


class HipPdNode(ControllerNode):
    node_name = "hip_pd"
    safe_on_tick = False  # without joint_states there is no PD to run
    safe_text = "hip targets held (PD on the last targets)"

    def start(self) -> None:
        self.setup_common(["joint_states", "hip_targets"])
        self.mapping = declare_driver_mapping(self, imu=False)
        self.pub = self.advertise(HipEfforts, "hip_efforts", qos.CONTROL)
        self._msg = HipEfforts()  # filled and published each step (publish serialises it at once)
        self.subscribe(JointState, "joint_states", self.input("joint_states", self._joints), qos.CONTROL)
        self.subscribe(HipTargets, "hip_targets", self.input("hip_targets", msgs.hip_targets), qos.CONTROL)
        self.join = self.make_join("joint_states", ["hip_targets"])
        self.setup_watchdog(["joint_states", "hip_targets"])
        self._held_targets: tuple[np.ndarray, np.ndarray] | None = None
        self._zeros = np.zeros(msgs.N_LEGS)
        m = self.params.hip_motor
        mapped = describe(self.mapping, imu=False)
        self.get_logger().info(f"kp {m.kp:g} N m/rad, kd {m.kd:g} N m s/rad, effort limit {m.effort_limit:g} N m; params {self.robot.file}"
                               + (f"; driver mapping: {mapped}" if mapped else ""))

    def _joints(self, msg: JointState) -> tuple[object, str]:
        """(q, dq) in the paper's convention (msgs.joint_reading), with the absurd-velocity bound of the parameter file."""
        return msgs.joint_reading(msg, self.mapping, msgs.ABSURD_VELOCITY_FACTOR * self.params.hip_motor.velocity_limit)

    def safe_step(self, t_ns: int, joined: Joined | None) -> bool:
        """The PD on the last targets (target velocity 0), while hip_targets is silent."""
        if joined is None or self._held_targets is None:
            return False
        return self._pd(joined, self._held_targets)

    def _step(self, joined: Joined) -> bool:
        qd, dqd = joined.values["hip_targets"]
        self._held_targets = (qd, self._zeros)  # for the safe state: these targets, at rest
        return self._pd(joined, (qd, dqd))

    def _pd(self, joined: Joined, targets: tuple) -> bool:
        (q, dq), (qd, dqd) = joined.values["joint_states"], targets
        m = self.params.hip_motor
        tau = pd_torque(qd, dqd, q, dq, m.kp, m.kd, m.effort_limit)
        if not (msgs.all_finite(tau) and np.all(np.abs(tau) <= m.effort_limit)):
            self.diag.nonfinite(f"hip_efforts {tau}")
            return False
        msg = msgs.set_stamp(self._msg, joined.stamp_ns)
        msg.effort = tau
        self.pub.publish(msg)
        return True


def main(args: list[str] | None = None) -> int:
    return run(HipPdNode, args, __doc__)


if __name__ == "__main__":
    sys.exit(main())
