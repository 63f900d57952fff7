"""The sim bridge node ``sim_bridge``: HUHR's MuJoCo model on the ROS 2 graph.

It stands where a real HUHR driver would: it publishes the IMU, the hip encoders, the forward
range and the depth sensor's pressure, takes hip torques and thrusts, and is the clock of the run (``/clock``, sim time). All
physics lives in :mod:`huhr_sim_bridge.sim`; all message building and command validation in
:mod:`huhr_sim_bridge.convert`. This module only wires them to topics and runs the step loop.

    ros2 run huhr_sim_bridge bridge_node --ros-args -p mode:=lockstep -p duration:=10.0
    python -m huhr_sim_bridge.bridge_node --ros-args -r __ns:=/robot2

Topic names are relative (default namespace ``/huhr``), except ``/clock`` and ``/diagnostics``.

Loop, with one single-threaded executor and no locks. For step k (sim time t_k = k * period,
counted in integer nanoseconds so stamps are exact):

1. apply the commands, step the physics one control period (after k = 0);
2. publish ``/clock`` = t_k, then the sensors and the evaluation topics, all stamped t_k;
3. lockstep: spin until a valid HipEfforts AND a valid ThrusterCommand stamped exactly t_k have
   arrived (the first of each: a stray publisher's second one is counted, never taken), or
   ``lockstep_timeout`` wall seconds pass since step k went out (with the value in force now, so
   that setting it while a step waits never makes that step wait longer); on a timeout, report on ``/diagnostics``
   (WARN), apply the command-silence rule (:mod:`huhr_sim_bridge.hold`: the last command, then,
   after ``safety.command_timeout`` of sim time, the legs held in place and the thrust held, then
   ramped down; ERROR on /diagnostics while it lasts) for what did not come, and step anyway.
   realtime: spin until the next wall tick (period / real_time_factor) and step with the latest
   valid commands.

Parameters, topics and services are listed in docs/nodes.md, "The sim bridge node".
``pause_at`` (sim s, may be set while running; negative: none) pauses the bridge by itself at
the last step before that time, exactly, as the ``pause`` service would (``resume`` goes on):
``huhr run`` uses it to send an operator command so that it is in force from the first step at
or after its time. ``lockstep_timeout`` and ``min_step_wall`` may be set while running: while ``huhr run``
restarts a crashed node it sets both to 0.2 s, so that sim time goes on at a steady 0.1x real
time under the command-silence rule and the other nodes' safe outputs.

Fault injection: a scenario's ``faults: - {drop: imu, at: S, duration: S}`` silences that sensor
topic (imu, joint_states, wall_distance or depth) over [at, at + duration) of sim time. In lockstep the
bridge then waits at most ``fault_lockstep_timeout`` for a step's commands: until the
controllers' watchdogs trip (``safety.watchdog_timeout``) none can come, and sim time must go on.
When a dropped sensor comes back, its first sample decides whether the controllers judge it back
at the next step (huhr_core.silence): in lockstep the bridge waits, at most ``ACK_WAIT_S``, until
every reader has acknowledged that sample before it sends the next ``/clock`` tick, so that the
outcome does not depend on how DDS orders two topics.

Driver emulation (:mod:`huhr_sim_bridge.emulation`, all off by default): ``sensor_reliability``
best_effort publishes the sensors with rclpy's sensor-data QoS; in realtime mode, ``stamp_clock``
wall stamps them with the system clock (no ``/clock``), ``joint_stamp_offset_min``/``_max`` stamp
and publish joint_states a few ms after the imu, and ``drop_rate`` drops sensor messages. The
driver mapping parameters (huhr_ros.mapping: ``joint_names``, ``joint_offsets``, ``joint_signs``,
``imu_rotation``, ``imu_frame_id``) make it publish joint_states and imu as a driver with other
names, zeros, directions and IMU mounting would; the default mapping is the sim's own. The
commands stay in the paper's convention: ``hip_efforts`` is applied as it comes (a real driver with
signs other than +1 turns it into its motors' convention: effort_i = joint_signs[i] * tau_i).

Latency. For each step the bridge notes the wall time (``time.monotonic_ns``) just before it
publishes ``imu`` (then ``joint_states``), and the time its callback receives the first valid
``hip_efforts`` and ``thrust`` stamped t_k: the sensor-to-command latency of the controller,
on /diagnostics as ``sensor_to_hip_efforts_*``, ``sensor_to_thrust_*`` and ``sensor_to_command_*``
(both commands in) p50/p99 in µs, and, with ``latency_log`` set, every step as a CSV line
``epoch,stamp_ns,published_ns,hip_efforts_ns,thrust_ns`` written at exit (epoch counts resets;
an empty field: that command never came).
"""

from __future__ import annotations

import math
import sys
import time
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from rclpy.duration import Duration
from rclpy.exceptions import InvalidParameterValueException, ParameterException
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState, Range
from std_srvs.srv import Trigger

from huhr_core.errors import HuhrError, ParameterError
from huhr_core.silence import ends_silence
from huhr_msgs.msg import HipEfforts, LegContacts, ThrusterCommand
from huhr_ros import qos
from huhr_ros.executors import make_executor
from huhr_ros.mapping import DEFAULT_MAPPING, declare_driver_mapping
from huhr_ros.mapping import describe as describe_mapping
from huhr_sim_bridge import convert
from huhr_sim_bridge.emulation import NOTHING, SENSOR_TOPICS, Emulation, SensorDraws, StepDraw
from huhr_sim_bridge.emulation import check as check_emulation
from huhr_sim_bridge.hold import CommandHold

NODE_NAME = "sim_bridge"
DEFAULT_NAMESPACE = "/huhr"
MODES = ("lockstep", "realtime")
SETTLE_S = 0.3
"""Wall seconds of extra discovery after the controller is first seen (lockstep start)."""
EXIT_LINGER_S = 0.3
"""Wall seconds spent spinning after the last message, so that it is delivered before exit."""
ACK_WAIT_S = 5.0
"""Wall seconds to wait for the readers' acknowledgement of a sensor sample that ends a silence."""
TIMING_WINDOW = 2000
"""Steps kept for the step-time and latency percentiles on /diagnostics."""
LATENCY_PENDING = 256
"""Published steps whose commands are still matched to their publish time (older ones are dropped)."""
COMMAND_TOPICS = ("hip_efforts", "thrust")
RUNTIME_PARAMETERS = ("lockstep_timeout", "min_step_wall", "pause_at")
"""The parameters that may be set while running (their ranges: the parameter table's descriptors)."""

QOS_PUBLISH = qos.CONTROL
"""Sensors, evaluation topics, /clock and /diagnostics: reliable, volatile, keep last
huhr_ros.qos.WRITER_DEPTH (a reader that lags, such as the supervisor on a loaded machine, loses
nothing)."""
QOS_SENSOR_DATA = qos_profile_sensor_data
"""The sensors with ``sensor_reliability`` best_effort: rclpy's sensor-data profile (best effort,
volatile, keep last 5), what a driver usually publishes with."""
QOS_COMMANDS = qos.INPUT
"""The subscriptions to the commands: the same, keep all. A keep-last history is shared by every
publisher of a topic: a second process flooding ``thrust`` can push the allocator's command for
a step out of it, and the bridge would wait ``lockstep_timeout`` for a command that came
(huhr_ros.qos)."""


# --- parameters --------------------------------------------------------------------------------

@dataclass(frozen=True)
class BridgeConfig:
    params_file: str
    scenario: str
    seed: int
    mode: str
    real_time_factor: float
    lockstep_timeout: float
    duration: float
    current: tuple[float, float, float]
    wait_for_controller: float
    publish_clock: bool
    diagnostics_period: float
    latency_log: str = ""
    fault_lockstep_timeout: float = 0.2
    min_step_wall: float = 0.0
    pause_at: float = -1.0
    plant: str = "nominal"
    emulation: Emulation = Emulation()


def _float_range(lo: float, hi: float) -> list[FloatingPointRange]:
    return [FloatingPointRange(from_value=lo, to_value=hi, step=0.0)]


def _parameter_table() -> dict[str, tuple[Any, ParameterDescriptor, str, str]]:
    """name -> (default, descriptor, type rule, range rule), the rules as the error message words them."""
    from huhr_core.params import default_params_file

    def d(ptype: int, text: str, **kw: Any) -> ParameterDescriptor:
        return ParameterDescriptor(type=ptype, description=text, read_only=True, **kw)

    table = {
        "params_file": (
            str(default_params_file()),
            d(ParameterType.PARAMETER_STRING, "robot parameter file (ROS 2 params-file format) the MuJoCo model is built from"),
            "must be a path (string)", "",
        ),
        "scenario": (
            "paper",
            d(ParameterType.PARAMETER_STRING, "scenario name (paper, slope45, ...) or file: the planes of the world"),
            "must be a scenario name or file (string)", "",
        ),
        "plant": (
            "nominal",
            d(ParameterType.PARAMETER_STRING, "the simulated plant: 'nominal' (the params file as it is), a shipped profile "
              "('realistic') or a plant file: how the simulated robot differs from what the controllers assume"),
            "must be a plant name or file (string)", "",
        ),
        "seed": (
            0,
            d(ParameterType.PARAMETER_INTEGER, "seed of the sensor noise; reset restarts from it",
              integer_range=[IntegerRange(from_value=0, to_value=2**31 - 1, step=1)]),
            "must be an integer", "must lie in [0, 2147483647]",
        ),
        "mode": (
            "lockstep",
            d(ParameterType.PARAMETER_STRING, "lockstep: wait for the commands stamped for each step; realtime: run on a wall clock",
              additional_constraints="one of: lockstep, realtime"),
            "must be a string, 'lockstep' or 'realtime'", "",
        ),
        "real_time_factor": (
            1.0,
            d(ParameterType.PARAMETER_DOUBLE, "realtime mode: sim seconds per wall second", floating_point_range=_float_range(0.01, 100.0)),
            "must be a float (write 2.0, not 2)", "must lie in [0.01, 100]",
        ),
        "lockstep_timeout": (
            1.0,
            d(ParameterType.PARAMETER_DOUBLE, "lockstep mode: wall seconds to wait for the commands of a step before stepping without them "
              "(may be set while running)", floating_point_range=_float_range(0.001, 600.0)),
            "must be a float in s (write 1.0, not 1)", "must lie in [0.001, 600] s",
        ),
        "fault_lockstep_timeout": (
            0.2,
            d(ParameterType.PARAMETER_DOUBLE, "lockstep mode: wall seconds to wait for a step's commands while a scenario fault "
              "silences a sensor", floating_point_range=_float_range(0.001, 600.0)),
            "must be a float in s (write 0.2, not 1)", "must lie in [0.001, 600] s",
        ),
        "min_step_wall": (
            0.0,
            d(ParameterType.PARAMETER_DOUBLE, "lockstep mode: wall seconds each step takes at least, even when its commands are in; "
              "0: none (may be set while running)", floating_point_range=_float_range(0.0, 600.0)),
            "must be a float in s (write 0.2, not 1)", "must lie in [0, 600] s",
        ),
        "pause_at": (
            -1.0,
            d(ParameterType.PARAMETER_DOUBLE, "sim seconds: pause by itself at the last step before this time (as the pause "
              "service; resume goes on); negative: none (may be set while running)", floating_point_range=_float_range(-1.0, 1.0e9)),
            "must be a float in s (write 10.0, not 10)", "must lie in [-1, 1e9] s",
        ),
        "duration": (
            0.0,
            d(ParameterType.PARAMETER_DOUBLE, "sim seconds to run, then exit 0; 0 runs until shut down",
              floating_point_range=_float_range(0.0, 1.0e9)),
            "must be a float in s (write 2.0, not 2)", "must be >= 0 s",
        ),
        "current": (
            [0.0, 0.0, 0.0],
            d(ParameterType.PARAMETER_DOUBLE_ARRAY, "water current velocity in world (ENU), m/s", additional_constraints="3 finite floats"),
            "must be an array of 3 floats, e.g. [0.1, 0.0, 0.0]", "",
        ),
        "wait_for_controller": (
            10.0,
            d(ParameterType.PARAMETER_DOUBLE, "wall seconds to wait at start for publishers on hip_efforts and thrust "
              "and a subscriber on imu or joint_states (both modes: the physics does not run ahead of its controller); "
              "0 starts at once", floating_point_range=_float_range(0.0, 3600.0)),
            "must be a float in s (write 5.0, not 5)", "must lie in [0, 3600] s",
        ),
        "diagnostics_period": (
            1.0,
            d(ParameterType.PARAMETER_DOUBLE, "wall seconds between /diagnostics reports (a lockstep timeout also reports at once)",
              floating_point_range=_float_range(0.05, 60.0)),
            "must be a float in s (write 1.0, not 1)", "must lie in [0.05, 60] s",
        ),
        "latency_log": (
            "",
            d(ParameterType.PARAMETER_STRING, "file to write, at exit, one CSV line per step: the wall times (monotonic ns) of the sensor "
              "publish and of the receipt of hip_efforts and thrust for it; empty: none"),
            "must be a path (string)", "",
        ),
        "publish_clock": (
            True,
            d(ParameterType.PARAMETER_BOOL, "publish /clock; with several bridges in one ROS domain let only one publish it"),
            "must be true or false", "",
        ),
        # driver emulation (huhr_sim_bridge.emulation): all off by default
        "sensor_reliability": (
            "reliable",
            d(ParameterType.PARAMETER_STRING, "QoS reliability of imu, joint_states, wall_distance and depth: reliable, or best_effort "
              "(rclpy's qos_profile_sensor_data, as a driver usually publishes)", additional_constraints="one of: reliable, best_effort"),
            "must be a string, 'reliable' or 'best_effort'", "",
        ),
        "stamp_clock": (
            "sim",
            d(ParameterType.PARAMETER_STRING, "the clock the sensors are stamped with: sim (t_k = k * period), or wall (the system "
              "clock when each is taken; realtime mode at real_time_factor 1, publish_clock false)",
              additional_constraints="one of: sim, wall"),
            "must be a string, 'sim' or 'wall'", "",
        ),
        "joint_stamp_offset_min": (
            0.0,
            d(ParameterType.PARAMETER_DOUBLE, "s: joint_states is stamped and published this much at least after the step's imu "
              "(realtime mode)", floating_point_range=_float_range(0.0, 1.0)),
            "must be a float in s (write 0.002, not 1)", "must lie in [0, 1] s",
        ),
        "joint_stamp_offset_max": (
            0.0,
            d(ParameterType.PARAMETER_DOUBLE, "s: joint_states is stamped and published this much at most after the step's imu; "
              "the offset is drawn per step uniformly in [joint_stamp_offset_min, joint_stamp_offset_max] (seeded by seed), "
              "below the control period", floating_point_range=_float_range(0.0, 1.0)),
            "must be a float in s (write 0.008, not 1)", "must lie in [0, 1] s",
        ),
        "drop_rate": (
            0.0,
            d(ParameterType.PARAMETER_DOUBLE, "probability that a sensor message is dropped, per topic and step (seeded by seed; "
              "realtime mode)", floating_point_range=_float_range(0.0, 1.0)),
            "must be a float (write 0.01, not 1)", "must lie in [0, 1]",
        ),
    }
    for name in RUNTIME_PARAMETERS:
        table[name][1].read_only = False
    return table


def runtime_ranges() -> dict[str, tuple[float, float]]:
    """(lo, hi) of each parameter that may be set while running, from its descriptor."""
    table = _parameter_table()
    return {n: (r.from_value, r.to_value) for n in RUNTIME_PARAMETERS for r in table[n][1].floating_point_range}


def declare_and_read(node: Node) -> BridgeConfig:
    """Declare every parameter with its descriptor and read them; ParameterError on a bad one."""
    source = f"{node.get_fully_qualified_name()} (ROS parameters)"
    values: dict[str, Any] = {}
    for name, (default, descriptor, type_rule, range_rule) in _parameter_table().items():
        try:
            values[name] = node.declare_parameter(name, default, descriptor).value
        except InvalidParameterValueException:
            raise ParameterError(source, name, f"{range_rule or type_rule}{_override_text(node, name)}") from None
        except ParameterException:
            raise ParameterError(source, name, f"{type_rule}{_override_text(node, name)}") from None
    mode = values["mode"]
    if mode not in MODES:
        raise ParameterError(source, "mode", f"must be 'lockstep' or 'realtime', got {mode!r}")
    current = tuple(float(c) for c in values["current"])
    if len(current) != 3 or not all(math.isfinite(c) for c in current):
        raise ParameterError(source, "current", f"must be 3 finite floats, got {list(values['current'])}")
    for name in ("params_file", "scenario"):
        if not values[name]:
            raise ParameterError(source, name, "must not be empty")
    return BridgeConfig(
        params_file=values["params_file"],
        scenario=values["scenario"],
        seed=int(values["seed"]),
        mode=mode,
        real_time_factor=float(values["real_time_factor"]),
        lockstep_timeout=float(values["lockstep_timeout"]),
        duration=float(values["duration"]),
        current=current,  # type: ignore[arg-type]
        wait_for_controller=float(values["wait_for_controller"]),
        publish_clock=bool(values["publish_clock"]),
        diagnostics_period=float(values["diagnostics_period"]),
        latency_log=str(values["latency_log"]),
        fault_lockstep_timeout=float(values["fault_lockstep_timeout"]),
        min_step_wall=float(values["min_step_wall"]),
        pause_at=float(values["pause_at"]),
        plant=str(values["plant"]),
        emulation=Emulation(
            sensor_reliability=str(values["sensor_reliability"]),
            stamp_clock=str(values["stamp_clock"]),
            joint_stamp_offset_min=float(values["joint_stamp_offset_min"]),
            joint_stamp_offset_max=float(values["joint_stamp_offset_max"]),
            drop_rate=float(values["drop_rate"]),
        ),
    )


def _emulation_text(e: Emulation) -> str:
    parts = [f"sensors {e.sensor_reliability}", f"stamps {e.stamp_clock}"]
    if e.joint_stamp_offset_max > 0:
        parts.append(f"joint_states {e.joint_stamp_offset_min * 1e3:g}-{e.joint_stamp_offset_max * 1e3:g} ms after imu")
    if e.drop_rate > 0:
        parts.append(f"drop rate {e.drop_rate:g}")
    return ", ".join(parts)


def _override_text(node: Node, name: str) -> str:
    """', got VALUE' for a parameter given on the command line or in a file, else ''."""
    override = getattr(node, "_parameter_overrides", {}).get(name)  # rclpy keeps the raw overrides here
    return f", got {override.value!r}" if override is not None else ""


# --- the node ---------------------------------------------------------------------------------

class _Counters:
    """What the bridge reports on /diagnostics."""

    def __init__(self) -> None:
        self.rejected = {"hip_efforts": 0, "thrust": 0, "disturbance": 0}
        self.stale = {"hip_efforts": 0, "thrust": 0}
        self.duplicate = {"hip_efforts": 0, "thrust": 0}
        self.lockstep_timeouts = 0
        self.legs_held_steps = 0
        self.thrust_held_steps = 0
        self.realtime_overruns = 0
        self.steps = 0
        self.resets = 0
        self.last_rejection = ""
        self.last_timeout = ""

    def total_bad(self) -> int:
        return sum(self.rejected.values()) + self.lockstep_timeouts


class SimBridge(Node):
    """Construct, then :meth:`start` (reads parameters, builds the sim), then :meth:`run`."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault("namespace", DEFAULT_NAMESPACE)
        super().__init__(NODE_NAME, **kwargs)
        self.cfg: BridgeConfig | None = None
        self.sim: Any = None
        self.counters = _Counters()
        self._paused = False
        self._pause_at_ns: int | None = None
        self._k = 0
        self._period_ns = 0
        self._need_publish = True
        self._restart_wait = True
        # Lockstep: the commands stamped for the current step; both modes: what was applied last.
        self._pending_efforts: np.ndarray | None = None
        self._pending_thrust: np.ndarray | None = None
        self._held_efforts = np.zeros(convert.N_LEGS)
        self._held_thrust = np.zeros(convert.N_THRUSTERS)
        self._applied_efforts = np.zeros(convert.N_LEGS)
        self._step_times: deque[float] = deque(maxlen=TIMING_WINDOW)
        self._physics_times: deque[float] = deque(maxlen=TIMING_WINDOW)
        # Latency: stamp -> [epoch, stamp, published, hip_efforts, thrust] (monotonic ns) of the steps in flight.
        self._in_flight: dict[int, list[int | None]] = {}
        self._latency: dict[str, deque[int]] = {name: deque(maxlen=TIMING_WINDOW) for name in (*COMMAND_TOPICS, "command")}
        self._latency_rows: list[list[int | None]] | None = None
        self._last_diag_wall = 0.0
        self._diag_bad_seen = 0
        self._next_reject_log = 0.0
        self._deferred: tuple[float, JointState] | None = None
        """joint_states of the current step, to publish at a monotonic time (joint_stamp_offset_*)."""
        self._wall_stamps = False

    # --- setup ---

    def start(self) -> None:
        """Read the parameters, load the files, build the sim and the ROS interfaces.

        Raises HuhrError (naming file, key and rule) on a bad parameter or file."""
        from huhr_core.params import load_params
        from huhr_core.scenario import load_scenario
        from huhr_sim_bridge.plant import load_plant
        from huhr_sim_bridge.sim import HuhrSim

        self.cfg = cfg = declare_and_read(self)
        if cfg.latency_log:
            self._latency_rows = []
        params = load_params(cfg.params_file)
        scenario = load_scenario(cfg.scenario)
        plant = load_plant(cfg.plant)
        self.sim = HuhrSim.from_scenario(params, scenario, seed=cfg.seed, current=cfg.current, plant=plant)
        self.scenario = scenario
        self.hold = CommandHold(params)
        self._watchdog_timeout_ns = round(params.safety.watchdog_timeout * 1e9)
        self._last_sample_ns: dict[str, int] = {}
        """Sensor topic -> stamp of its last published sample (for ends_silence)."""
        self._pause_at_ns = round(cfg.pause_at * 1e9) if cfg.pause_at >= 0 else None
        self._runtime_ranges = runtime_ranges()
        self.add_on_set_parameters_callback(self._on_set_parameters)
        try:
            self._period_ns = convert.period_ns(self.sim.control_period)
        except ValueError as exc:
            raise ParameterError(params.source, "control.period", str(exc)) from None
        emulation = cfg.emulation
        broken = check_emulation(emulation, mode=cfg.mode, publish_clock=cfg.publish_clock, real_time_factor=cfg.real_time_factor,
                                 period_s=self._period_ns / 1e9)
        if broken is not None:
            raise ParameterError(f"{self.get_fully_qualified_name()} (ROS parameters)", *broken)
        self._draws = SensorDraws(emulation, cfg.seed)
        self._wall_stamps = emulation.stamp_clock == "wall"
        self._emulated_drops = dict.fromkeys(SENSOR_TOPICS, 0)
        self.mapping = declare_driver_mapping(self)
        self._mapped = self.mapping != DEFAULT_MAPPING

        q = QOS_PUBLISH
        q_sensors = QOS_SENSOR_DATA if emulation.sensor_reliability == "best_effort" else q
        self._pub_clock = self.create_publisher(Clock, "/clock", q) if cfg.publish_clock else None
        self._pub_imu = self.create_publisher(Imu, "imu", q_sensors)
        self._pub_joints = self.create_publisher(JointState, "joint_states", q_sensors)
        self._pub_range = self.create_publisher(Range, "wall_distance", q_sensors)
        self._pub_depth = self.create_publisher(FluidPressure, "depth", q_sensors)
        self._pub_truth = self.create_publisher(Odometry, "sim/ground_truth", q)
        self._pub_contacts = self.create_publisher(LegContacts, "sim/leg_contacts", q)
        self._pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", q)
        self._sub_efforts = self.create_subscription(HipEfforts, "hip_efforts", self._on_efforts, QOS_COMMANDS)
        self._sub_thrust = self.create_subscription(ThrusterCommand, "thrust", self._on_thrust, QOS_COMMANDS)
        self._sub_dist = self.create_subscription(WrenchStamped, "disturbance", self._on_disturbance, QOS_COMMANDS)
        self.create_service(Trigger, "reset", self._srv_reset)
        self.create_service(Trigger, "pause", self._srv_pause)
        self.create_service(Trigger, "resume", self._srv_resume)
        self.get_logger().info(
            f"{cfg.mode} mode, control period {self._period_ns / 1e6:g} ms, scenario {scenario.name!r}, seed {cfg.seed}, "
            f"plant {plant.name!r}, "
            f"params {params.source}"
            + (f", real-time factor {cfg.real_time_factor:g}" if cfg.mode == "realtime" else f", timeout {cfg.lockstep_timeout:g} s")
            + (f", duration {cfg.duration:g} s" if cfg.duration > 0 else "")
            + (f"; driver emulation {_emulation_text(emulation)}" if emulation.active else "")
            + (f"; driver mapping: {describe_mapping(self.mapping)}" if self._mapped else "")
        )

    def _on_set_parameters(self, params: list[Any]) -> Any:
        """Only lockstep_timeout, min_step_wall and pause_at may change while running (the others are read-only)."""
        from dataclasses import replace

        from rcl_interfaces.msg import SetParametersResult

        changes = {}
        for p in params:  # check them all first: a request that fails changes nothing
            if p.name in self._runtime_ranges:
                lo, hi = self._runtime_ranges[p.name]
                if isinstance(p.value, bool) or not isinstance(p.value, float) or not lo <= p.value <= hi:
                    return SetParametersResult(successful=False, reason=f"{p.name} must be a float in [{lo:g}, {hi:g}] s, got {p.value!r}")
                changes[p.name] = p.value
        if "pause_at" in changes:
            value = changes.pop("pause_at")
            self._pause_at_ns = round(value * 1e9) if value >= 0 else None
        if changes:  # in force for the step in flight too, counted from its start (run)
            self.cfg = replace(self.cfg, **changes)
        return SetParametersResult(successful=True)

    @property
    def lockstep(self) -> bool:
        return self.cfg is not None and self.cfg.mode == "lockstep"

    @property
    def t_ns(self) -> int:
        """Sim time of the current step, integer ns (k * period)."""
        return self._k * self._period_ns

    # --- callbacks (run inside spin_once, between steps) ---

    def _reject(self, topic: str, reason: str) -> None:
        """Count a rejected command and log it, at most once a second. The throttle is ours: rclpy's
        ``throttle_duration_sec`` looks up its caller's source file on every call, 0.4-1.4 ms of CPU
        even when it logs nothing: 0.2-0.6 of a core under a stray publisher's 400 garbage commands a
        second."""
        self.counters.rejected[topic] += 1
        self.counters.last_rejection = reason
        now = time.monotonic()
        if now >= self._next_reject_log:
            self._next_reject_log = now + 1.0
            self.get_logger().warning(f"rejected {topic} command: {reason}")

    def _on_efforts(self, msg: HipEfforts) -> None:
        self._on_command("hip_efforts", "efforts", convert.efforts_from_msg(msg), msg.header.stamp)

    def _on_thrust(self, msg: ThrusterCommand) -> None:
        self._on_command("thrust", "thrust", convert.thrust_from_msg(msg), msg.header.stamp)

    def _on_command(self, topic: str, slot: str, checked: convert.Checked, stamp: Any) -> None:
        """A command for the legs or the thrusters: rejected if malformed; in realtime held; in
        lockstep taken for this step if stamped t_k and the first valid one for it (a second is
        counted as a duplicate: a stray publisher's command never replaces the controller's), else
        counted as stale."""
        if not checked.ok:
            self._reject(topic, checked.reason)
            return
        self._note_receipt(topic, stamp)
        if not self.lockstep:
            setattr(self, f"_held_{slot}", checked.value)
            self.hold.received(slot, self.t_ns)
        elif convert.stamp_to_ns(stamp) != self.t_ns:
            self.counters.stale[topic] += 1
        elif getattr(self, f"_pending_{slot}") is not None:
            self.counters.duplicate[topic] += 1
        else:
            setattr(self, f"_pending_{slot}", checked.value)
            self.hold.received(slot, self.t_ns)

    def _note_receipt(self, topic: str, stamp: Any) -> None:
        """The first valid command of ``topic`` for a step in flight: its sensor-to-command latency."""
        row = self._in_flight.get(convert.stamp_to_ns(stamp))
        slot = 3 if topic == "hip_efforts" else 4
        if row is None or row[slot] is not None:
            return
        now = time.monotonic_ns()
        row[slot] = now
        self._latency[topic].append(now - row[2])
        other = row[7 - slot]
        if other is not None:
            self._latency["command"].append(now - row[2])

    def _on_disturbance(self, msg: WrenchStamped) -> None:
        from huhr_sim_bridge.sim import CommandError

        checked = convert.disturbance_from_msg(msg)
        if not checked.ok:
            self._reject("disturbance", checked.reason)
            return
        try:
            self.sim.apply_disturbance(checked.value[:3], checked.value[3:])
        except CommandError as exc:
            self._reject("disturbance", str(exc))

    def _srv_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.sim.reset(seed=self.cfg.seed)
        self._last_sample_ns.clear()
        self.sim.apply_disturbance(np.zeros(3), np.zeros(3))
        self._k = 0
        self._in_flight.clear()  # the stamps start over
        self._draws.reset()
        self._deferred = None
        self._pending_efforts = self._pending_thrust = None
        self._held_efforts = np.zeros(convert.N_LEGS)
        self._held_thrust = np.zeros(convert.N_THRUSTERS)
        self._applied_efforts = np.zeros(convert.N_LEGS)
        self.hold.reset()
        self.counters.resets += 1
        self._need_publish = True
        response.success = True
        response.message = f"reset to t = 0 s (seed {self.cfg.seed}); commands and disturbance zeroed"
        self.get_logger().info(response.message)
        return response

    def _srv_pause(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success = True
        response.message = ("already paused" if self._paused else "paused") + f" at t = {self.t_ns / 1e9:.9g} s"
        self._paused = True
        return response

    def _srv_resume(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success = True
        response.message = ("resumed" if self._paused else "not paused") + f" at t = {self.t_ns / 1e9:.9g} s"
        if self._paused:
            self._paused = False
            self._restart_wait = True
        return response

    # --- step path ---

    def _publish_sensors(self) -> None:
        """Publish step k: /clock, the sensors and the evaluation topics, stamped t_k (with
        ``stamp_clock`` wall: the system clock now). joint_states goes out ``joint_offset_ns``
        after the imu (the emulation's draw), stamped so: at once when that is 0, else from the
        realtime loop (_flush_deferred)."""
        sim, draw = self.sim, self._draws.next()
        stamp_ns = time.time_ns() if self._wall_stamps else self.t_ns
        stamp = convert.time_from_ns(stamp_ns)
        if self._pub_clock is not None:
            self._pub_clock.publish(convert.clock_msg(convert.time_from_ns(self.t_ns)))
        imu = self._imu_msg(sim.imu(), stamp)
        joint_stamp_ns = stamp_ns + draw.joint_offset_ns
        self._note_publish(stamp_ns, joint_stamp_ns)
        if self._keep("imu", draw):
            self._publish_sample("imu", self._pub_imu, imu)
        joints = self._joint_msg(sim.joints(), convert.time_from_ns(joint_stamp_ns) if draw.joint_offset_ns else stamp)
        if self._keep("joint_states", draw):
            if draw.joint_offset_ns:
                self._deferred = (time.monotonic() + draw.joint_offset_ns / 1e9 / self.cfg.real_time_factor, joints)
            else:
                self._publish_sample("joint_states", self._pub_joints, joints)
        reading = sim.wall_distance()  # read (and its noise drawn) even when dropped: the noise stream is that of a run without it
        if self._keep("wall_distance", draw):
            self._publish_sample("wall_distance", self._pub_range, convert.range_msg(reading, stamp))
        pressure = sim.depth()  # the same: its own generator (huhr_sim_bridge.sim.DEPTH_STREAM) draws whether or not it goes out
        if self._keep("depth", draw):
            self._publish_sample("depth", self._pub_depth, convert.depth_msg(pressure, stamp))
        # evaluation only, noise-free (no draw from the noise generator): built only when someone listens
        if self._pub_truth.get_subscription_count():
            self._pub_truth.publish(convert.odometry_msg(sim.ground_truth(), stamp))
        if self._pub_contacts.get_subscription_count():
            self._pub_contacts.publish(convert.leg_contacts_msg(sim.leg_contacts(), stamp))

    def _keep(self, topic: str, draw: StepDraw) -> bool:
        """Whether step k's sample of ``topic`` goes out: neither a scenario fault nor the emulation drops it."""
        if self.scenario.faults and self.scenario.dropped(topic, self.t_ns / 1e9):
            return False
        if draw is not NOTHING and topic in draw.dropped:
            self._emulated_drops[topic] += 1
            return False
        return True

    def _imu_msg(self, reading: Any, stamp: Any) -> Imu:
        if self._mapped:
            return convert.driver_imu_msg(self.mapping, reading, stamp)
        return convert.imu_msg(reading, stamp)

    def _joint_msg(self, reading: Any, stamp: Any) -> JointState:
        if self._mapped:
            return convert.driver_joint_state_msg(self.mapping, reading, stamp, effort=self._applied_efforts)
        return convert.joint_state_msg(reading, stamp, effort=self._applied_efforts)

    def _flush_deferred(self) -> None:
        """Publish the joint_states sample that waits for its offset after the imu, if any."""
        if self._deferred is not None:
            msg, self._deferred = self._deferred[1], None
            self._publish_sample("joint_states", self._pub_joints, msg)

    def _publish_sample(self, topic: str, pub: Any, msg: Any) -> None:
        """Publish one sensor sample of step t_k. In lockstep, a sample that ends a silence the
        controllers' watchdogs see (huhr_core.silence) is acknowledged by every reader before
        the bridge goes on, so it is in every node before the next /clock tick."""
        previous = self._last_sample_ns.get(topic)
        self._last_sample_ns[topic] = self.t_ns
        pub.publish(msg)
        if self.lockstep and ends_silence(previous, self.t_ns, self._period_ns, self._watchdog_timeout_ns):
            if not pub.wait_for_all_acked(Duration(seconds=ACK_WAIT_S)):
                self.get_logger().warning(f"{topic} at t = {self.t_ns / 1e9:.9g} s, back after a silence: not acknowledged "
                                          f"by every reader within {ACK_WAIT_S:g} s")

    def _note_publish(self, stamp_ns: int, joint_stamp_ns: int) -> None:
        """Step k's sensors go out now, stamped ``stamp_ns`` (joint_states ``joint_stamp_ns``, which
        hip_pd echoes): remember when, to match its commands by either stamp (_note_receipt)."""
        row: list[int | None] = [self.counters.resets, stamp_ns, time.monotonic_ns(), None, None]
        self._in_flight[stamp_ns] = self._in_flight[joint_stamp_ns] = row
        while len(self._in_flight) > LATENCY_PENDING:
            del self._in_flight[next(iter(self._in_flight))]
        if self._latency_rows is not None:
            self._latency_rows.append(row)

    def write_latency_log(self) -> None:
        """The latency_log CSV (nothing when the parameter is empty)."""
        if self._latency_rows is None or self.cfg is None:
            return
        lines = ["epoch,stamp_ns,published_ns,hip_efforts_ns,thrust_ns"]
        lines += [",".join("" if v is None else str(v) for v in row) for row in self._latency_rows]
        try:
            with open(self.cfg.latency_log, "w") as f:
                f.write("\n".join(lines) + "\n")
        except OSError as exc:
            text = f"cannot write latency_log {self.cfg.latency_log}: {exc}"
            print(f"[ERROR] [{self.get_logger().name}]: {text}", file=sys.stderr, flush=True)  # ROS logging may be shut down

    def _step_and_publish(self) -> None:
        """Apply the commands for step k, advance one control period, publish step k+1."""
        efforts = self._pending_efforts if self._pending_efforts is not None else self._held_efforts
        thrust = self._pending_thrust if self._pending_thrust is not None else self._held_thrust
        self._held_efforts, self._held_thrust = efforts, thrust
        self._pending_efforts = self._pending_thrust = None
        hold, t_ns = self.hold, self.t_ns
        if hold.holding_legs(t_ns):  # the command-silence rule (huhr_sim_bridge.hold)
            joints = self.sim.joints()
            efforts = hold.efforts(t_ns, efforts, joints.position, joints.velocity)
            self.counters.legs_held_steps += 1
        if hold.holding_thrust(t_ns):
            thrust = hold.thrust(t_ns, thrust)
            self.counters.thrust_held_steps += 1
        t0 = time.perf_counter()
        self._applied_efforts = np.asarray(self.sim.apply_efforts(efforts), dtype=float)
        self.sim.apply_thrust(thrust)
        self.sim.step()
        t1 = time.perf_counter()
        self._k += 1
        self.counters.steps += 1
        self._publish_sensors()
        t2 = time.perf_counter()
        self._physics_times.append(t1 - t0)
        self._step_times.append(t2 - t0)

    def _timeout(self) -> None:
        missing = [name for name, v in (("hip_efforts", self._pending_efforts), ("thrust", self._pending_thrust)) if v is None]
        self.counters.lockstep_timeouts += 1
        self.counters.last_timeout = (
            f"no {' and no '.join(missing)} stamped t = {self.t_ns / 1e9:.9g} s within {self._lockstep_wait():g} s;"
            " holding the last command"
        )
        self.get_logger().warning(f"lockstep timeout: {self.counters.last_timeout}", throttle_duration_sec=1.0)
        self._publish_diagnostics(force=True)

    def _lockstep_wait(self) -> float:
        """lockstep_timeout, or fault_lockstep_timeout while a scenario fault silences a sensor."""
        cfg, t = self.cfg, self.t_ns / 1e9
        if self.scenario.faults and any(f.covers(t) for f in self.scenario.faults):
            return min(cfg.lockstep_timeout, cfg.fault_lockstep_timeout)
        return cfg.lockstep_timeout

    def _done(self) -> bool:
        return self.cfg.duration > 0 and self.t_ns >= round(self.cfg.duration * 1e9)

    # --- diagnostics ---

    def timing_summary(self) -> dict[str, float]:
        out: dict[str, float] = {}
        for key, samples in (("step", self._step_times), ("physics", self._physics_times)):
            if samples:
                p50, p99 = np.percentile(np.fromiter(samples, float, len(samples)), (50, 99)) * 1e3
                out[f"{key}_time_p50_ms"], out[f"{key}_time_p99_ms"] = float(p50), float(p99)
        for key, samples in self._latency.items():
            if samples:
                p50, p99 = np.percentile(np.fromiter(samples, float, len(samples)), (50, 99)) / 1e3
                out[f"sensor_to_{key}_p50_us"], out[f"sensor_to_{key}_p99_us"] = float(p50), float(p99)
        return out

    def _publish_diagnostics(self, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self._last_diag_wall < self.cfg.diagnostics_period:
            return
        self._last_diag_wall = now
        c = self.counters
        bad = c.total_bad()
        level = DiagnosticStatus.WARN if bad > self._diag_bad_seen else DiagnosticStatus.OK
        self._diag_bad_seen = bad
        legs_held, thrust_scale = self.hold.holding_legs(self.t_ns), self.hold.thrust_scale(self.t_ns)
        thrust_held = self.hold.holding_thrust(self.t_ns)
        if legs_held or thrust_held:
            level = DiagnosticStatus.ERROR
            message = "commands silent: " + ", ".join(
                ([f"legs held for {self.hold.silence_ns('efforts', self.t_ns) / 1e9:.3g} s"] if legs_held else [])
                + ([f"thrust held at {thrust_scale:.3g} of the last command"] if thrust_held else []))
        elif level == DiagnosticStatus.OK:
            message = "paused" if self._paused else "running"
        else:
            message = "; ".join(m for m in (c.last_timeout and f"lockstep timeout: {c.last_timeout}",
                                             c.last_rejection and f"rejected: {c.last_rejection}") if m)
        values: dict[str, Any] = {
            "mode": self.cfg.mode,
            "paused": self._paused,
            "sim_time": self.t_ns / 1e9,
            "steps": c.steps,
            "resets": c.resets,
            "lockstep_timeouts": c.lockstep_timeouts,
            "rejected_hip_efforts": c.rejected["hip_efforts"],
            "rejected_thrust": c.rejected["thrust"],
            "rejected_disturbance": c.rejected["disturbance"],
            "rejected_total": sum(c.rejected.values()),
            "stale_hip_efforts": c.stale["hip_efforts"],
            "stale_thrust": c.stale["thrust"],
            "duplicate_hip_efforts": c.duplicate["hip_efforts"],
            "duplicate_thrust": c.duplicate["thrust"],
            "realtime_overruns": c.realtime_overruns,
            "legs_held": legs_held,
            "legs_held_steps": c.legs_held_steps,
            "thrust_held": thrust_held,
            "thrust_scale": thrust_scale,
            "thrust_held_steps": c.thrust_held_steps,
            "lockstep_timeout": self.cfg.lockstep_timeout,
            "last_rejection": c.last_rejection,
            "last_timeout": c.last_timeout,
        }
        if self.cfg.emulation.active:
            values.update({f"emulated_drops_{topic}": n for topic, n in self._emulated_drops.items()})
            values["stamp_clock"] = self.cfg.emulation.stamp_clock
            values["sensor_reliability"] = self.cfg.emulation.sensor_reliability
        values.update(self.timing_summary())
        stamp_ns = time.time_ns() if self._wall_stamps else self.t_ns
        msg = convert.diagnostics_msg(
            convert.time_from_ns(stamp_ns), self.get_fully_qualified_name(), int.from_bytes(level, "little"), message, values
        )
        self._pub_diag.publish(msg)

    def log_summary(self, console: bool = False) -> None:
        """One log line: steps, sim time, step-time percentiles, timeouts and rejections."""
        timing = self.timing_summary()
        text = f"{self.counters.steps} steps to t = {self.t_ns / 1e9:.9g} s"
        if timing:
            text += (
                f"; step+publish p50 {timing['step_time_p50_ms']:.3f} ms, p99 {timing['step_time_p99_ms']:.3f} ms"
                f" (physics p50 {timing['physics_time_p50_ms']:.3f} ms, p99 {timing['physics_time_p99_ms']:.3f} ms)"
            )
        c = self.counters
        text += f"; {c.lockstep_timeouts} lockstep timeouts, {sum(c.rejected.values())} rejected and {sum(c.stale.values())} stale commands"
        if console:  # after a signal, ROS logging is already shut down with the context
            print(f"[INFO] [{self.get_logger().name}]: {text}", file=sys.stderr, flush=True)
        else:
            self.get_logger().info(text)

    # --- the loop ---

    def _wait_for_controller(self, executor: Executor) -> None:
        limit = self.cfg.wait_for_controller
        if limit <= 0:
            return
        deadline = time.monotonic() + limit
        while time.monotonic() < deadline:
            commands = self._sub_efforts.get_publisher_count() > 0 and self._sub_thrust.get_publisher_count() > 0
            sensors = self._pub_joints.get_subscription_count() > 0 or self._pub_imu.get_subscription_count() > 0
            if commands and sensors:
                settle = min(deadline, time.monotonic() + SETTLE_S)
                while time.monotonic() < settle:
                    executor.spin_once(timeout_sec=max(0.0, settle - time.monotonic()))
                return
            executor.spin_once(timeout_sec=0.05)
        self.get_logger().warning(f"no controller seen within wait_for_controller = {limit:g} s; starting anyway")

    def run(self, executor: Executor) -> int:
        """Step until ``duration`` (then return 0) or until the context shuts down."""
        cfg = self.cfg
        self._wait_for_controller(executor)
        self._pending_efforts = self._pending_thrust = None  # anything before the start is stale
        tick = self._period_ns / 1e9 / cfg.real_time_factor
        deadline = started = 0.0
        while rclpy.ok(context=self.context):
            if self._need_publish:  # step 0, or after a reset
                self._publish_sensors()
                self._need_publish = False
                self._restart_wait = True
            if self._done():
                break
            if self._pause_at_ns is not None and self.t_ns + self._period_ns >= self._pause_at_ns:
                self._paused, self._pause_at_ns = True, None  # the last step before pause_at: hold it
            if self._paused:
                self._flush_deferred()
                self._publish_diagnostics()
                executor.spin_once(timeout_sec=0.05)
                continue
            now = time.monotonic()
            if self._restart_wait:
                started, deadline = now, now + tick
                self._restart_wait = False
            if self.lockstep:
                # From the step's start, with the values in force now: a step waits at most
                # lockstep_timeout, also when it is set while the step waits.
                deadline, earliest = started + self._lockstep_wait(), started + self.cfg.min_step_wall
                if self._pending_efforts is not None and self._pending_thrust is not None:
                    if now < earliest:  # min_step_wall: a paced step
                        executor.spin_once(timeout_sec=earliest - now)
                        continue
                    self._step_and_publish()
                    self._restart_wait = True
                elif now >= deadline:
                    self._timeout()
                    self._step_and_publish()
                    self._restart_wait = True
                else:
                    executor.spin_once(timeout_sec=min(deadline - now, 0.1))
            else:
                if self._deferred is not None and now >= self._deferred[0]:
                    self._flush_deferred()
                wake = deadline if self._deferred is None else min(deadline, self._deferred[0])
                if now < wake:
                    executor.spin_once(timeout_sec=wake - now)
                else:
                    executor.spin_once(timeout_sec=0.0)
                    self._flush_deferred()  # late (an overrun): before the next step's imu all the same
                    self._step_and_publish()
                    deadline += tick
                    if deadline < now - tick:  # more than one tick behind: do not burst to catch up
                        self.counters.realtime_overruns += 1
                        deadline = now + tick
            self._publish_diagnostics()
        if not rclpy.ok(context=self.context):  # shut down by a signal
            self.log_summary(console=True)
            return 0
        while self._deferred is not None and rclpy.ok(context=self.context):  # the last step's joint_states, at its time
            wait = self._deferred[0] - time.monotonic()
            if wait <= 0:
                self._flush_deferred()
            else:
                executor.spin_once(timeout_sec=wait)
        self._publish_diagnostics(force=True)
        self.log_summary()
        linger = time.monotonic() + EXIT_LINGER_S
        while rclpy.ok(context=self.context) and time.monotonic() < linger:
            executor.spin_once(timeout_sec=max(0.0, linger - time.monotonic()))
        return 0


def main(args: list[str] | None = None) -> int:
    """Entry point: 0 at the end of ``duration`` or on shutdown, 2 on a bad parameter or file."""
    rclpy.init(args=args)
    node: SimBridge | None = None
    executor = make_executor()
    try:
        node = SimBridge()
        try:
            node.start()
        except HuhrError as exc:
            node.get_logger().error(f"{exc} (exit 2)")
            return 2
        executor.add_node(node)
        return node.run(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        if node is not None and node.cfg is not None:
            node.log_summary(console=True)
        return 0
    except RuntimeError:  # rclpy's RCLError from a callback the shutdown overtook ("context is invalid")
        if rclpy.ok():
            raise
        if node is not None and node.cfg is not None:
            node.log_summary(console=True)
        return 0
    finally:
        executor.shutdown()
        if node is not None:
            node.write_latency_log()
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
