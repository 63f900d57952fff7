"""The CPG node ``cpg``: the Hopf network (12)-(13) and the gait mapping (14)/(18)-(20).

    ros2 run huhr_cpg cpg_node --ros-args -p scenario:=paper
    python -m huhr_cpg.cpg_node --ros-args -r __ns:=/robot2

For each step t_k it joins ``imu`` and ``gait_mode`` stamped t_k and runs
huhr_core.planner.GaitPlanner.update: the network advances by the difference of input stamps
(never by wall or node time), so the same stamped inputs give the same targets. Pitch, roll and
the in-plane heading come from huhr_core.attitude.body_attitude, measured in the plane that
``GaitMode`` and the scenario give (ModeOutput.reference_pitch); the heading's rate, for the
filter of (19) (``gait.heading_gyro``), from the IMU's angular_velocity (attitude.heading_rate),
unless its angular_velocity_covariance[0] is -1 (no gyro: the filter is a low-pass). It publishes ``cpg_state`` and
``hip_targets`` (continuous, unwrapped angles) stamped t_k. In mode SWIM there is no gait: it
publishes the swim controller's leg targets (huhr_core.swim: stowed, or pointing at the plane once
the landing begins) and no leg in stance; the network starts afresh once the robot has landed
(huhr_core.planner.GaitPlanner.swim).

``desired_yaw`` (std_msgs/Float64, rad, the heading in the plane: on the floor the yaw from +x,
on a wall 0 = straight up) is accepted at any time and used from the next step on; it is wrapped
to (-pi, pi]. A non-finite value, or one beyond ``gait.max_desired_yaw``, is rejected and counted
on /diagnostics. The planner slews toward a new value at ``gait.desired_yaw_rate``. Default: the scenario's desired_yaw. The value in
use is on /diagnostics (``desired_yaw``). The message has no stamp: for a run that repeats bit
for bit, send it while no step is in flight (e.g. with the bridge paused).

Safe state (huhr_ros.node, huhr_ros.watchdog): when ``imu``, ``gait_mode``, ``joint_states`` or
``thrust`` has been silent for more than ``safety.watchdog_timeout`` of sim (or robot) time, the gait
freezes: each step (also from a watchdog tick (/clock, or the robot time on wall time)) publishes the last targets again, with target
velocity 0, and the oscillators stand still. When the inputs are back the network goes on from
where it stood, one period later: the targets continue with no jump. (Without thrust the stance
legs are not pressed to their wall, so the gait must not go on; joint_states and thrust are
watched only.)

Re-synchronisation after a restart: with ``resume_from`` set to a file written by
huhr_core.resume (``huhr run`` writes the last ``cpg_state`` and ``hip_targets`` it saw before it
restarts a crashed cpg node), the network starts from that state (u, v, cycles, stance), the
heading filter and slew of (19) from its heading_error and desired_heading, the held support
angles from its targets, and the first step repeats those targets exactly. It goes
on repeating them (the network frozen) until ``hip_targets`` and ``cpg_state`` have the
subscriptions ``resume_wait_hip_targets`` / ``resume_wait_cpg_state`` ask for (``huhr run`` passes
the number of consumers its stack has) and, with ``resume_go``, a message on ``~/resume_go`` says
so, at most RESUME_WAIT_MAX_S of sim time: a consumer that discovers the new publisher late would
otherwise miss the held step and see the gait jump ahead. The subscription count is the writer's
side of the discovery, which may come before the reader's, and a reader takes nothing from a
writer it has not matched; ``huhr run`` sends ``resume_go`` (std_msgs/Int64, latched: reliable,
transient local) once it has received a held step, with that step's stamp: the hold ends only when
a consumer has shown, on its own side, that it takes the held targets. A message whose stamp is not
after the resumed state's (one latched for an earlier restart) does not count. The step that ends
the hold repeats the targets once more.

Topics (relative; default namespace /huhr); QoS and time: huhr_ros.qos, huhr_ros.node (docs/nodes.md):
  subscribes  imu (sensor_msgs/Imu), gait_mode (huhr_msgs/GaitMode), desired_yaw (std_msgs/Float64),
              joint_states (sensor_msgs/JointState) and thrust (huhr_msgs/ThrusterCommand) for the
              watchdog only, /clock when use_sim_time; after a restart with resume_go, ~/resume_go (std_msgs/Int64, latched)
  publishes   cpg_state (huhr_msgs/CpgState), hip_targets (huhr_msgs/HipTargets), /diagnostics

Parameters:
  scenario (string, read-only, default "paper"): scenario name or file (plane pitches, desired yaw).
  resume_from (string, read-only, default ""): a resume file (huhr_core.resume); empty: start fresh.
  resume_wait_hip_targets, resume_wait_cpg_state (int, read-only, default 0): see above.
  resume_go (bool, read-only, default false): with resume_from, hold until ~/resume_go says so (see above).
  imu_rotation, imu_frame_id: the IMU's mounting (huhr_ros.mapping, docs/driver-contract.md#joint-and-imu-mapping;
              default identity, base_link): an imu of another frame_id is rejected; the orientation and
              the angular velocity are turned into base_link's. (joint_states is watched for its
              stamps only: its names and convention do not matter here.)
"""

from __future__ import annotations

import math
import sys
from dataclasses import replace

import numpy as np
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64, Int64

from huhr_core import resume
from huhr_core.angles import wrap_heading
from huhr_core.attitude import attitude_from_matrix, body_attitude, heading_rate
from huhr_core.mode import SWIM, TRANSITION
from huhr_core.params import Params
from huhr_core.planner import GaitPlanner
from huhr_core.scenario import load_scenario
from huhr_core.swim import phase_and_target, swim_hip_targets
from huhr_msgs.msg import CpgState, GaitMode, HipTargets, ThrusterCommand
from huhr_ros import msgs, qos
from huhr_ros.mapping import declare_driver_mapping, describe
from huhr_ros.node import ControllerNode, run
from huhr_ros.params import declare_node_parameter
from huhr_ros.sync import Joined

RESUME_WAIT_MAX_S = 5.0
"""Sim seconds a resumed cpg node holds its targets at most while its consumers connect."""
RESUME_GO_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""``~/resume_go``: latched, so that a node that subscribes after it was sent gets it (huhr run sends with the same QoS)."""


class CpgNode(ControllerNode):
    node_name = "cpg"
    safe_text = "gait frozen, hip targets held"

    def start(self) -> None:
        self.setup_common(["imu", "gait_mode", "desired_yaw"], on_params=self._on_params)
        name = declare_node_parameter(self, "scenario", "paper", "scenario name or file: plane pitches and the default desired yaw")
        self.scenario = load_scenario(name)
        self.pitches = self.scenario.pitches
        self.mapping = declare_driver_mapping(self, joints=False)
        self.desired_yaw = wrap_heading(self.scenario.desired_yaw)
        self.planner = GaitPlanner(self.params)
        self._held: object | None = None  # the last CpgOutput published: the safe output, with its velocity zeroed
        resume_file = declare_node_parameter(self, "resume_from", "", "resume file (huhr_core.resume) to start the network from",
                                             allow_empty=True)
        self._resume_pending = bool(resume_file)
        self._resume_wait = {
            topic: int(declare_node_parameter(
                self, f"resume_wait_{topic}", 0,
                f"after a restart, hold the resumed targets until {topic} has this many subscriptions (every consumer then "
                "sees the held step, so none sees a jump); at most RESUME_WAIT_MAX_S of sim time", lo=0, hi=100))
            for topic in ("hip_targets", "cpg_state")
        }
        self._resume_since: int | None = None
        wait_go = bool(declare_node_parameter(
            self, "resume_go", False, "after a restart, also hold the resumed targets until ~/resume_go carries a stamp after "
            "the resumed state's (huhr run sends it once it has received a held step)"))
        self._go = not (resume_file and wait_go)
        if resume_file:
            saved = resume.load(resume_file)
            self._held = resume.apply(saved, self.planner)
            self.desired_yaw = wrap_heading(saved.desired_yaw)
            if not self._go:
                self.create_subscription(Int64, "~/resume_go", lambda m, after=saved.stamp_ns: self._on_go(m, after), RESUME_GO_QOS)
            self.get_logger().info(f"re-synchronised from {resume_file}: the state of t = {self.planner.last_t:.9g} s, "
                                   f"desired yaw {self.desired_yaw:g} rad")
        self.pub_state = self.advertise(CpgState, "cpg_state", qos.CONTROL)
        self.pub_targets = self.advertise(HipTargets, "hip_targets", qos.CONTROL)
        self._state_msg, self._targets_msg = CpgState(), HipTargets()  # filled and published each step
        self.subscribe(Imu, "imu", self.input("imu", lambda m: msgs.imu_motion(m, self.mapping)), qos.CONTROL)
        self.subscribe(GaitMode, "gait_mode", self.input("gait_mode", self._mode), qos.CONTROL)
        self.subscribe(Float64, "desired_yaw", self._on_desired_yaw, qos.OPERATOR)
        self.join = self.make_join("imu", ["gait_mode"], on_time_reset=self._on_time_reset)
        self.watch_only(JointState, "joint_states", qos.CONTROL)
        self.watch_only(ThrusterCommand, "thrust", qos.CONTROL)
        self.setup_watchdog(["imu", "gait_mode", "joint_states", "thrust"])
        self.diag.extra["desired_yaw"] = self.desired_yaw
        self.get_logger().info(
            f"scenario {self.scenario.name!r}, desired yaw {self.desired_yaw:g} rad, omega {self.params.cpg.omega:g} Hz; "
            f"params {self.robot.file}" + (f"; driver mapping: {mapped}" if (mapped := describe(self.mapping, joints=False)) else ""))

    def _on_go(self, msg: Int64, after_ns: int) -> None:
        if msg.data > after_ns:
            self._go = True

    def _consumers_back(self, t_ns: int) -> bool:
        """Whether the resumed targets may give way to the gait: the outputs have the subscriptions
        ``resume_wait_*`` asks for (a consumer not matched yet would miss the held step and see the
        gait jump ahead) and, with ``resume_go``, huhr run has received a held step; or
        RESUME_WAIT_MAX_S of sim time have passed."""
        self._resume_since = t_ns if self._resume_since is None else self._resume_since
        counts = {"hip_targets": self.pub_targets.get_subscription_count(), "cpg_state": self.pub_state.get_subscription_count()}
        if all(counts[t] >= n for t, n in self._resume_wait.items()) and self._go:
            return True
        if t_ns - self._resume_since >= RESUME_WAIT_MAX_S * 1e9:
            self.get_logger().warning(f"resumed: after {RESUME_WAIT_MAX_S:g} s the outputs have {counts} subscriptions (waiting for "
                                      f"{self._resume_wait}" + ("" if self._go else ", and no resume_go") + "); the gait goes on")
            return True
        return False

    def _on_params(self, params: Params) -> None:
        c = params.cpg
        self.planner.network.configure(c.omega, c.radius, c.sigma, c.coupling)
        self.planner.params = params

    def _on_time_reset(self) -> None:
        self.get_logger().warning("sim time went back: the CPG network starts again from its initial state")
        self.planner = GaitPlanner(self.params)
        self._held = None
        self._resume_pending = False

    def _on_desired_yaw(self, msg: Float64) -> None:
        value = float(msg.data)
        if not math.isfinite(value):
            self.diag.reject("desired_yaw", f"desired_yaw = {value!r} is not finite; keeping {self.desired_yaw:g} rad")
            return
        bound = self.params.gait.max_desired_yaw
        if abs(value) > bound:
            self.diag.reject("desired_yaw", f"desired_yaw = {value:g} rad is beyond gait.max_desired_yaw = {bound:g}; "
                                            f"keeping {self.desired_yaw:g} rad")
            return
        self.desired_yaw = wrap_heading(value)
        self.diag.extra["desired_yaw"] = self.desired_yaw

    def _mode(self, msg: GaitMode):
        return msgs.mode_output(msg, msgs.seconds(msgs.stamp_ns(msg.header.stamp)), self.pitches)

    def safe_step(self, t_ns: int, joined: Joined | None) -> bool:
        """The frozen gait: the last targets again, target velocity 0, stamped t; the network does
        not move, and its clock is set to t so that it goes on from here one period later."""
        if self._held is None:
            return False
        self.planner.last_t = msgs.seconds(t_ns)
        self._publish(t_ns, replace(self._held, velocity=np.zeros_like(self._held.velocity)))
        return True

    def _step(self, joined: Joined) -> bool:
        if self._resume_pending:  # the first steps after a restart: the saved targets, then on from there
            self._resume_pending = not self._consumers_back(joined.stamp_ns)
            return self.safe_step(joined.stamp_ns, joined)
        t = msgs.seconds(joined.stamp_ns)
        (q, omega), mode = joined.values["imu"], joined.values["gait_mode"]
        level = body_attitude(q, 0.0, self.scenario.turn, mode.past_vertical)  # the pitch does not depend on the reference plane
        ref = mode.reference_pitch(level.pitch)
        att = level if ref == 0.0 else attitude_from_matrix(level.matrix, ref, mode.past_vertical)
        if mode.mode == SWIM:  # no gait: the swim controller's leg targets (huhr_core.swim, .planner)
            out = self.planner.swim(t, swim_hip_targets(self.params, phase_and_target(mode.c1, mode.wall_pitch)[0]),
                                    mode.leg_wall_pitch)
        else:
            rate = None if omega is None else heading_rate(att.matrix, omega, ref)  # no gyro: the low-pass alone
            out = self.planner.update(t, att.pitch, att.heading, self.desired_yaw, mode.mode == TRANSITION, mode.leg_wall_pitch,
                                      mode.from_pitch, rate)
        if not msgs.all_finite(out.u, out.v, out.phase, out.position, out.velocity, out.support_angle, out.swing_angle,
                               out.wall_pitch, out.delta_theta, out.heading_error, out.desired_heading):
            self.diag.nonfinite(f"cpg_state/hip_targets at t = {t:.9g} s")
            return False
        self._publish(joined.stamp_ns, out)
        self._held = out  # zeroed only when the safe output needs it (rare; a copy costs 20 us a step)
        return True

    def _publish(self, t_ns: int, out) -> None:
        state = msgs.set_stamp(msgs.fill_cpg_state(self._state_msg, out), t_ns)
        targets = msgs.set_stamp(msgs.fill_hip_targets(self._targets_msg, out), t_ns)
        self.pub_targets.publish(targets)  # first: the PD, then the allocator, wait on it
        self.pub_state.publish(state)


def main(args: list[str] | None = None) -> int:
    return run(CpgNode, args, __doc__)


if __name__ == "__main__":
    sys.exit(main())
