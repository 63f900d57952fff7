"""The mode switcher node ``mode_switcher``: c1/c2 of (21) and the plane each leg stands on.

    ros2 run huhr_cpg mode_switcher_node --ros-args -p scenario:=paper
    python -m huhr_cpg.mode_switcher_node --ros-args -r __ns:=/robot2

For each ``imu`` stamped t_k it computes huhr_core.mode.ModeSwitcher.update(t_k, theta, d) and
publishes ``gait_mode`` stamped t_k: theta is the body pitch of the IMU orientation, d the
``wall_distance`` stamped t_k. When no range sensor is present (no publisher on wall_distance,
``use_range`` false, or the parameter file's ``switching.use_range`` 0) d is None and c1 falls back to the pitch-rise detector of Sec. IV; a
rejected (NaN) range also gives None for that step. The planes come from the scenario.

Safe state (huhr_ros.watchdog, ``safety.watchdog_timeout``): while ``imu`` is silent each step,
also from a watchdog tick (/clock, or the robot time on wall time), publishes the last gait mode again (the plane assignment holds; c1/c2
are not evaluated). /diagnostics is ERROR meanwhile. A silent ``wall_distance`` (publisher
there, no samples for the timeout) is treated as no range sensor: c1 falls back to the pitch
rise, and the step does not wait for it.

Topics (relative; default namespace /huhr); QoS and time: huhr_ros.qos, huhr_ros.node (docs/nodes.md):
  subscribes  imu (sensor_msgs/Imu), wall_distance (sensor_msgs/Range, +inf: nothing ahead),
              /clock when use_sim_time
  publishes   gait_mode (huhr_msgs/GaitMode), /diagnostics (diagnostic_msgs/DiagnosticArray)

Parameters:
  scenario (string, read-only, default "paper"): scenario name or file; its plane pitches.
  resume_from (string, read-only, default ""): a resume file (huhr_core.resume.write_mode, the last
              GaitMode) to start from: ``huhr run`` gives one to a restarted mode switcher.
  use_range (bool, read-only, default true): subscribe to wall_distance and use it when it has a publisher.
              The robot parameter ``switching.use_range`` 0 (settable at runtime) leaves the samples unused
              (huhr_core.mode.ModeSwitcher.update): a params file or overlay alone selects the pitch rise.
  imu_rotation, imu_frame_id: the IMU's mounting (huhr_ros.mapping, docs/driver-contract.md#joint-and-imu-mapping;
              default identity, base_link): an imu of another frame_id is rejected, and the orientation
              is turned into base_link's before the pitch is taken.
"""

from __future__ import annotations

import sys

from sensor_msgs.msg import Imu, Range

from huhr_core import resume
from huhr_core.attitude import body_attitude
from huhr_core.errors import ParameterError, ResumeError
from huhr_core.mode import ModeSwitcher
from huhr_core.params import Params
from huhr_core.scenario import load_scenario
from huhr_msgs.msg import GaitMode
from huhr_ros import msgs, qos
from huhr_ros.mapping import declare_driver_mapping, describe
from huhr_ros.node import ControllerNode, run
from huhr_ros.params import declare_node_parameter
from huhr_ros.sync import Joined


class ModeSwitcherNode(ControllerNode):
    node_name = "mode_switcher"
    safe_text = "gait mode held"

    def start(self) -> None:
        self.setup_common(["imu", "wall_distance"], on_params=self._on_params)
        name = declare_node_parameter(self, "scenario", "paper", "scenario name or file: the planes the robot meets")
        self.scenario = load_scenario(name)
        self.use_range = bool(declare_node_parameter(
            self, "use_range", True, "use wall_distance for c1 when it has a publisher; else the pitch-rise fallback"))
        self.mapping = declare_driver_mapping(self, joints=False)
        if self.scenario.swim is not None and not self.use_range:
            raise ParameterError(f"{self.get_fully_qualified_name()} (ROS parameters)", "use_range",
                                 f"must be true: scenario {self.scenario.name!r} swims, and its landing starts on the range (c1 in SWIM)")
        self.switcher = ModeSwitcher(self.params, self.scenario.pitches, self.scenario.swim)
        resume_file = declare_node_parameter(self, "resume_from", "", "resume file (huhr_core.resume.write_mode) to start from",
                                             allow_empty=True)
        if resume_file:
            mode, wall_index, legs = resume.load_mode(resume_file)
            try:
                self.switcher.resume(mode, wall_index, legs)
            except ValueError as exc:
                raise ResumeError(resume_file, "mode", str(exc)) from None
            self.get_logger().info(f"resumed from {resume_file}: mode {mode} on plane {wall_index}")
        self.pub = self.advertise(GaitMode, "gait_mode", qos.CONTROL)
        self._msg = GaitMode()  # filled and published each step (publish serialises it at once)
        self.subscribe(Imu, "imu", self.input("imu", lambda m: msgs.imu_orientation(m, self.mapping)), qos.CONTROL)
        others, optional = [], {}
        if self.use_range:
            self.sub_range = self.subscribe(Range, "wall_distance", self.input("wall_distance", msgs.range_distance), qos.CONTROL)
            others, optional = ["wall_distance"], {"wall_distance": lambda _t: self.sub_range.get_publisher_count() > 0}
        self.join = self.make_join("imu", others, optional=optional, on_time_reset=self._on_time_reset)
        self.setup_watchdog(["imu"], optional=["wall_distance"] if self.use_range else [])  # a silent range: the fallback
        self._last: GaitMode | None = None
        self.get_logger().info(
            f"scenario {self.scenario.name!r} ({len(self.scenario.planes)} planes), "
            f"c1 from {'wall_distance, else ' if self.use_range and self.params.switching.use_range else ''}the pitch rise; "
            f"params {self.robot.file}"
            + (f"; driver mapping: {mapped}" if (mapped := describe(self.mapping, joints=False)) else ""))

    def _on_params(self, params: Params) -> None:
        self.switcher.set_params(params)  # thresholds sized again; the detector keeps its samples

    def _on_time_reset(self) -> None:
        self.get_logger().warning("sim time went back: the mode switcher starts again on the floor")
        self.switcher = ModeSwitcher(self.params, self.scenario.pitches, self.scenario.swim)

    def safe_step(self, t_ns: int, joined: Joined | None) -> bool:
        """The last gait mode again, stamped t (nothing before the first)."""
        return self.republish_last(self.pub, self._last, t_ns)

    def _step(self, joined: Joined) -> bool:
        t = msgs.seconds(joined.stamp_ns)
        pitch = body_attitude(joined.values["imu"], 0.0, past_vertical=self.switcher.past_vertical).pitch  # no turn: pitch is its own
        out = self.switcher.update(t, pitch, joined.values.get("wall_distance"))
        if not msgs.all_finite(out.wall_pitch, out.leg_wall_pitch):
            self.diag.nonfinite("gait_mode")
            return False
        msg = msgs.set_stamp(msgs.fill_gait_mode(self._msg, out), joined.stamp_ns)
        self.pub.publish(msg)
        self._last = msg
        return True


def main(args: list[str] | None = None) -> int:
    return run(ModeSwitcherNode, args, __doc__)


if __name__ == "__main__":
    sys.exit(main())
