"""The thrust allocation node ``allocator``: (3)-(8), (16)-(17) and C_T^+ with desaturation.

    ros2 run huhr_allocator allocator_node --ros-args -p scenario:=paper
    python -m huhr_allocator.allocator_node --ros-args -r __ns:=/robot2

For each step t_k it joins ``imu``, ``joint_states``, ``gait_mode``, ``cpg_state`` and
``hip_efforts`` stamped t_k and runs huhr_core.allocation.ThrustPlanner.update(tau, q, a_i,
attitude, theta_bar_i, transition, heading error): the no-slip pressing force of each stance leg
from its hip torque, the restoring wrench g(t) of (8), the roll moment -k_phi phi and the basic
thrust on T3, T4 in the transition, outside it the yaw moment -allocation.yaw_gain times
``cpg_state.heading_error`` (beyond the paper; 0 turns it off), allocated by the pseudo-inverse of C_T with prioritised,
direction-preserving desaturation. It publishes ``thrust`` stamped t_k, frame base_link:
T1..T8 within +-thrusters.limit, the saturated flags, and the requested and unallocated wrenches
converted from the paper's body frame to base_link (huhr_core.frames.wrench_to_ros).

The attitude (pitch, and the roll in the reference plane) is that of the CPG node: the plane
being left in a transition is not in GaitMode, so this node reads the scenario's planes too.

Safe state (huhr_ros.watchdog, ``safety.watchdog_timeout``): when any input is silent (a sensor
dropped out, a node upstream died) each step, also from a watchdog tick (/clock, or the robot time on wall time), publishes the last thrust
command again: the adhesion that keeps the stance legs pressed to their wall (the cpg node
freezes the gait meanwhile). /diagnostics is ERROR until every input is back.

Depth (optional, huhr_core.graph): it also subscribes to ``depth`` (sensor_msgs/FluidPressure, the
depth sensor's absolute pressure, Pa, frame ``depth_sensor``) with the QoS of the other sensors
(``depth_reliability``); while it has a publisher the step joins it by stamp, a bad reading is
counted as ``rejected_depth`` (huhr_ros.msgs.depth_pressure), and a silent one is not waited for
(the watchdog's optional inputs). A driver without it runs the node as before, swimming aside. In a
scenario that swims it joins ``wall_distance`` the same way and, in mode SWIM, runs the swim
controller (huhr_core.swim) on the IMU (with its gyro), the height from the depth sensor
(huhr_core.depth) and the range, instead of (3)-(8); without a gyro its attitude law has no rate
damping.

Topics (relative; default namespace /huhr); QoS and time: huhr_ros.qos, huhr_ros.node (docs/nodes.md):
  subscribes  imu (sensor_msgs/Imu), joint_states (sensor_msgs/JointState), gait_mode
              (huhr_msgs/GaitMode), cpg_state (huhr_msgs/CpgState), hip_efforts (huhr_msgs/HipEfforts),
              depth (sensor_msgs/FluidPressure, optional), wall_distance (sensor_msgs/Range, in a
              scenario that swims), /clock when use_sim_time
  publishes   thrust (huhr_msgs/ThrusterCommand), /diagnostics

The IMU and the joints are read through the driver mapping (huhr_ros.mapping): the IMU's
frame_id must be ``imu_frame_id`` (another is rejected), its orientation is turned into
base_link's by ``imu_rotation``, and the joints named ``joint_names`` into the paper's q_i by
``joint_offsets`` and ``joint_signs``.

Parameters:
  scenario (string, read-only, default "paper"): scenario name or file (plane pitches).
  joint_names, joint_offsets, joint_signs, imu_rotation, imu_frame_id: the driver mapping
              (docs/driver-contract.md#joint-and-imu-mapping; default hip_1..hip_6, 0, +1, identity, base_link).
"""

from __future__ import annotations

import math
import sys

import numpy as np
from sensor_msgs.msg import FluidPressure, Imu, JointState, Range

from huhr_core.allocation import AllocationResult, ThrustPlanner
from huhr_core.attitude import BodyAttitude, attitude_from_matrix, body_attitude
from huhr_core.depth import DepthModel
from huhr_core.mode import SWIM, TRANSITION, ModeOutput
from huhr_core.params import Params
from huhr_core.scenario import load_scenario
from huhr_core.swim import SwimController, phase_and_target
from huhr_msgs.msg import CpgState, GaitMode, HipEfforts, ThrusterCommand
from huhr_ros import msgs, qos
from huhr_ros.mapping import declare_driver_mapping, describe
from huhr_ros.node import ControllerNode, run
from huhr_ros.params import declare_node_parameter
from huhr_ros.sync import Joined

INPUTS = ("imu", "joint_states", "gait_mode", "cpg_state", "hip_efforts")
OPTIONAL = ("depth", "wall_distance")
"""Joined while a driver publishes them (huhr_core.graph: the allocator's optional inputs); the range only
in a scenario that swims."""


class AllocatorNode(ControllerNode):
    node_name = "allocator"
    safe_text = "adhesion thrust held (the last command)"

    def start(self) -> None:
        self.setup_common((*INPUTS, *OPTIONAL), on_params=self._on_params)
        name = declare_node_parameter(self, "scenario", "paper", "scenario name or file: the plane pitches")
        self.scenario = load_scenario(name)
        self.pitches = self.scenario.pitches
        self.mapping = declare_driver_mapping(self)
        self.planner = ThrustPlanner(self.params)
        self.pub = self.advertise(ThrusterCommand, "thrust", qos.CONTROL)
        self._msg = ThrusterCommand()  # filled and published each step (publish serialises it at once)
        swims = self.scenario.swim is not None  # the swim controller needs the gyro too
        self.subscribe(Imu, "imu", self.input("imu", lambda m: msgs.imu_motion(m, self.mapping) if swims
                                              else msgs.imu_orientation(m, self.mapping)), qos.CONTROL)
        self.subscribe(JointState, "joint_states", self.input("joint_states", self._joints), qos.CONTROL)
        self.subscribe(GaitMode, "gait_mode", self.input("gait_mode", self._mode), qos.CONTROL)
        self.subscribe(CpgState, "cpg_state", self.input("cpg_state", msgs.stance_and_heading_error), qos.CONTROL)
        self.subscribe(HipEfforts, "hip_efforts", self.input("hip_efforts", msgs.efforts), qos.CONTROL)
        self.sub_depth = self.subscribe(FluidPressure, "depth", self.input("depth", msgs.depth_pressure), qos.CONTROL)
        others, optional = [*INPUTS[1:], "depth"], {"depth": lambda _t: self.sub_depth.get_publisher_count() > 0}
        self.swimmer = SwimController(self.params) if self.scenario.swim is not None else None
        self.depth_model = DepthModel.from_params(self.params)
        if self.swimmer is not None:
            self.sub_range = self.subscribe(Range, "wall_distance", self.input("wall_distance", msgs.range_distance), qos.CONTROL)
            others.append("wall_distance")
            optional["wall_distance"] = lambda _t: self.sub_range.get_publisher_count() > 0
        self.join = self.make_join("imu", others, optional=optional, on_time_reset=self._on_time_reset)
        self.setup_watchdog(INPUTS, optional=list(optional))
        self._last: ThrusterCommand | None = None
        t = self.params.thrusters
        mapped = describe(self.mapping)
        self.get_logger().info(f"thrust limit {t.limit:g} N, scenario {self.scenario.name!r}; params {self.robot.file}"
                               + (f"; driver mapping: {mapped}" if mapped else ""))

    def _on_time_reset(self) -> None:
        """Sim time went back: the yaw integral and the swim controller start again, as in a fresh run."""
        self.planner = ThrustPlanner(self.params)
        if self.swimmer is not None:
            self.swimmer.reset()

    def _joints(self, msg: JointState) -> tuple[object, str]:
        """(q, dq) in the paper's convention (msgs.joint_reading), with the absurd-velocity bound of the parameter file."""
        return msgs.joint_reading(msg, self.mapping, msgs.ABSURD_VELOCITY_FACTOR * self.params.hip_motor.velocity_limit)

    def _on_params(self, params: Params) -> None:
        self.planner = ThrustPlanner(params)  # stateless: rebuilt with the new C_T and limits
        self.depth_model = DepthModel.from_params(params)
        if self.swimmer is not None:
            self.swimmer.set_params(params)  # its observers and integrals go on

    def _mode(self, msg: GaitMode):
        return msgs.mode_output(msg, msgs.seconds(msgs.stamp_ns(msg.header.stamp)), self.pitches)

    def safe_step(self, t_ns: int, joined: Joined | None) -> bool:
        """The last thrust command again, stamped t (nothing before the first), within the
        thrust limit in force now (it may have been lowered meanwhile)."""
        if self._last is not None:
            limit = self.params.thrusters.limit
            self._last.thrust = np.clip(np.asarray(self._last.thrust), -limit, limit)
        return self.republish_last(self.pub, self._last, t_ns)

    def _step(self, joined: Joined) -> bool:
        v = joined.values
        (q, _dq), mode, (stance, heading_error), tau = v["joint_states"], v["gait_mode"], v["cpg_state"], v["hip_efforts"]
        quat, gyro = v["imu"] if self.swimmer is not None else (v["imu"], None)
        level = body_attitude(quat, 0.0, self.scenario.turn, mode.past_vertical)  # the pitch does not depend on the reference plane
        if mode.mode == SWIM and self.swimmer is not None:
            result = self._swim(joined, level, gyro, mode)
        else:
            ref = mode.reference_pitch(level.pitch)
            att = level if ref == 0.0 else attitude_from_matrix(level.matrix, ref, mode.past_vertical)
            result = self.planner.update(tau, q, stance, att, mode.leg_wall_pitch, mode.mode == TRANSITION, heading_error,
                                         mode.wall_pitch - mode.from_pitch)
        limit = self.params.thrusters.limit
        if not (msgs.all_finite(result.thrust, result.requested, result.unallocated) and np.all(np.abs(result.thrust) <= limit)):
            self.diag.nonfinite(f"thrust {result.thrust}")
            return False
        msg = msgs.set_stamp(msgs.fill_thruster_command(self._msg, result), joined.stamp_ns)
        self.pub.publish(msg)
        self._last = msg
        return True


    def _swim(self, joined: Joined, level: BodyAttitude, gyro: np.ndarray | None, mode: ModeOutput) -> AllocationResult:
        """Mode SWIM: the swim controller (huhr_core.swim) on the IMU, the depth sensor's height and the
        range of this step (a missing one is NaN: the controller's observers go on without it), on the
        scenario's heading (the operator's desired_yaw steers the gait, not the swim)."""
        assert self.swimmer is not None
        v = joined.values
        pressure, distance = v.get("depth"), v.get("wall_distance")
        z = math.nan if pressure is None else self.depth_model.base_z(pressure, v["imu"][0])
        phase, target = phase_and_target(mode.c1, mode.wall_pitch)
        t = msgs.seconds(joined.stamp_ns)
        return self.swimmer.update(t, phase, level, np.zeros(3) if gyro is None else gyro, z,
                                   math.nan if distance is None else distance, target, self.scenario.desired_yaw_at(t),
                                   v["joint_states"][0])


def main(args: list[str] | None = None) -> int:
    return run(AllocatorNode, args, __doc__)


if __name__ == "__main__":
    sys.exit(main())
