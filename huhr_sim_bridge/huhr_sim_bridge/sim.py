"""HuhrSim: the MuJoCo stand-in for the robot's IMU, encoders, range sensor and thrusters.

ROS-free, so the bridge node, the in-process reference loop and the physics tests share it. The
robot moves only through leg contacts, thrusters, buoyancy, drag and gravity: after ``reset`` no
pose is ever set. Frames are REP-103 (world ENU, body base_link x forward, y left, z up).

The robot is the parameter file's, or a plant that differs from it (huhr_sim_bridge.plant: mass,
buoyancy, added mass, thrusters, sensor bias, friction); the controllers know only the file.

Buoyancy B = buoyancy_ratio * G acts straight up at the centre of buoyancy r_B (the MJCF's
``buoyancy`` actuator, world-frame gear, held at B), so it produces a real righting moment;
gravity acts on every body at its own centre of mass.

Sensors (what a real driver would publish): the IMU with the paper's noise (roll/pitch
0.05 deg RMS, yaw 1 deg RMS, applied as a small rotation in the world frame so it stays defined
on a vertical wall), hip encoders quantised to 0.01 deg (position in [0, 2 pi), the paper's q_i;
velocity the difference of quantised positions over the control period), the forward range
d, and the depth sensor's absolute pressure (the hydrostatic law of huhr_core.depth at the site
``depth_sensor``, with ``sensors.depth_noise``). Ground truth and leg contacts are for evaluation
only. Noise comes from one seeded generator, so the same seed and the same commands give the same
run, bit for bit on one machine (another CPU changes the last bits of the arithmetic, and the
closed loop amplifies them); the depth sensor's noise from a second one (DEPTH_STREAM), so that
reading it or not leaves the other sensors' noise as it is.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from huhr_core.depth import DEPTH_FRAME, DepthModel
from huhr_core.errors import HuhrError
from huhr_core.geometry import N_LEGS, N_THRUSTERS, TRIPOD_B
from huhr_core.params import Params
from huhr_core.scenario import Scenario, check_for_robot
from huhr_core.terrain import Terrain
from huhr_sim_bridge.mjcf import build_mjcf, initial_height
from huhr_sim_bridge.plant import Plant, true_buoyancy

JOINT_NAMES = tuple(f"hip_{i + 1}" for i in range(N_LEGS))
DEPTH_STREAM = 0x44455054
"""Mixed into the seed of the depth sensor's noise generator ("DEPT"), so that it is not the
generator of the other sensors (``default_rng(seed)``) nor one of the emulation's."""


class CommandError(HuhrError, ValueError):
    """A command that must not reach MuJoCo: wrong length or non-finite values."""


@dataclass(frozen=True)
class ImuReading:
    orientation_xyzw: NDArray[np.float64]
    angular_velocity: NDArray[np.float64]
    linear_acceleration: NDArray[np.float64]
    orientation_covariance: tuple[float, ...]
    angular_velocity_covariance: tuple[float, ...]
    linear_acceleration_covariance: tuple[float, ...]


@dataclass(frozen=True)
class JointReading:
    names: tuple[str, ...]
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]


@dataclass(frozen=True)
class RangeReading:
    range: float
    min_range: float
    max_range: float
    field_of_view: float


@dataclass(frozen=True)
class DepthReading:
    pressure: float
    """Absolute pressure at the sensor, Pa."""
    variance: float
    """Pa^2 (sensors.depth_noise squared)."""


@dataclass(frozen=True)
class GroundTruth:
    position: NDArray[np.float64]
    orientation_xyzw: NDArray[np.float64]
    linear_velocity: NDArray[np.float64]
    angular_velocity: NDArray[np.float64]


@dataclass(frozen=True)
class LegContactReading:
    in_contact: NDArray[np.bool_]
    normal_force: NDArray[np.float64]
    tangential_force: NDArray[np.float64]
    slip_speed: NDArray[np.float64]


@dataclass(frozen=True)
class InitialPose:
    """Reset pose: base_link position and orientation (x, y, z, w) in the world, and the paper's
    hip angles q_i. Used only by ``reset``."""

    position: tuple[float, float, float]
    orientation_xyzw: tuple[float, float, float, float]
    hip_angles: tuple[float, ...]

    @classmethod
    def from_euler(cls, position: Sequence[float], yaw: float, pitch: float, roll: float, hip_angles: Sequence[float]) -> InitialPose:
        """From REP-103 ZYX angles (pitch nose-down positive)."""
        q = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_quat()
        return cls(_tuple(position), _tuple(q), _tuple(hip_angles))

    def with_hip_angles(self, hip_angles: Sequence[float]) -> InitialPose:
        return InitialPose(self.position, self.orientation_xyzw, _tuple(hip_angles))


def _tuple(values: Sequence[float]) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


def default_hip_angles() -> tuple[float, ...]:
    """Tripod {1, 4, 5} at mid-stance (q = pi), tripod {2, 3, 6} at mid-swing (q = 0)."""
    q = np.full(N_LEGS, math.pi)
    q[list(TRIPOD_B)] = 0.0
    return tuple(float(x) for x in q)


def pose_on_plane(p: Params, pitches: Sequence[float], starts: Sequence[float], plane: int, along: float, yaw: float,
                  terrain: Terrain | None = None) -> InitialPose:
    """Standing on plane ``plane``, ``along`` metres up-slope from where it begins, heading ``yaw``
    in the plane (0 = straight up-slope, or along the travel axis on the floor). ``terrain``
    replaces the planes that ``pitches`` and ``starts`` give (huhr_core.terrain.Terrain.from_lists)."""
    terrain = terrain or Terrain.from_lists(pitches, starts, [1.0] * len(pitches))
    pl = terrain.planes[plane]
    up_slope, normal = terrain.world_direction(plane), terrain.world_normal(plane)
    pos = terrain.world_point(pl.start, pl.height) + along * up_slope + initial_height(p) * normal
    # facing up-slope = pitched nose-up by the plane's pitch (REP-103 pitch is nose-down positive)
    # about the edges, the travel axis turned; heading in the plane = rotation about the plane normal
    rot = Rotation.from_rotvec(yaw * normal) * Rotation.from_euler("ZYX", [terrain.turn, -pl.pitch, 0.0])
    return InitialPose(_tuple(pos), _tuple(rot.as_quat()), default_hip_angles())


class HuhrSim:
    """MuJoCo HUHR in a world of planes (module docstring)."""

    def __init__(
        self,
        params: Params,
        pitches: Sequence[float] = (0.0,),
        starts: Sequence[float] = (0.0,),
        frictions: Sequence[float] = (0.6,),
        *,
        seed: int = 0,
        current: Sequence[float] = (0.0, 0.0, 0.0),
        start_yaw: float = 0.0,
        initial_pose: InitialPose | None = None,
        plant: Plant | None = None,
        terrain: Terrain | None = None,
    ) -> None:
        if terrain is None:
            if not (len(pitches) == len(starts) == len(frictions)) or not pitches:
                raise ValueError("pitches, starts and frictions must describe the same, non-empty list of planes")
            terrain = Terrain.from_lists(pitches, starts, frictions)
        self.params = params
        self.plant = plant = plant or Plant()
        self.terrain = terrain
        self.pitches, self.starts = terrain.pitches, terrain.starts
        self.xml = build_mjcf(params, terrain, current, plant)
        self.buoyancy = true_buoyancy(params, plant)
        self._encoder_offset = np.radians(np.asarray(plant.encoder_offset_deg))
        self._gyro_bias = np.asarray(plant.gyro_bias, dtype=float)
        self._shaped_thrust = plant.deadband > 0.0 or plant.reverse_ratio != 1.0
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.control_period = params.control.period
        self.substeps = int(round(self.control_period / m.opt.timestep))
        self._body = m.body("base_link").id
        self._range_site = m.site("range_sensor").id
        self._depth_site = m.site(DEPTH_FRAME).id
        self.depth_model = DepthModel.from_params(params)
        self._hip_qpos = np.array([m.jnt_qposadr[m.joint(n).id] for n in JOINT_NAMES])
        self._hip_dof = np.array([m.jnt_dofadr[m.joint(n).id] for n in JOINT_NAMES])
        self._motor = np.array([m.actuator(f"{n}_motor").id for n in JOINT_NAMES])
        self._thruster = np.array([m.actuator(f"T{j + 1}_thrust").id for j in range(N_THRUSTERS)])
        self._buoyancy = m.actuator("buoyancy").id
        self._leg_body = np.array([m.body(f"leg_{i + 1}").id for i in range(N_LEGS)])
        self._plane_geoms = {m.geom(f"plane_{k}").id for k in range(len(terrain.planes))}
        names = ("imu_orientation", "imu_gyro", "imu_accel", "wall_range")
        self._sensor = {name: (m.sensor(name).adr[0], m.sensor(name).dim[0]) for name in names}
        self.default_pose = initial_pose or InitialPose.from_euler(
            (0.0, 0.0, initial_height(params)), start_yaw, 0.0, 0.0, default_hip_angles()
        )
        self._seed = seed
        s = params.sensors
        self._sigma_rp = math.radians(s.imu_roll_pitch_noise_deg)
        self._sigma_yaw = math.radians(s.imu_yaw_noise_deg)
        self._quantum = math.radians(s.encoder_resolution_deg)
        self.reset(seed)

    @classmethod
    def from_scenario(
        cls, params: Params, scenario: Scenario, *, seed: int | None = None, current: Sequence[float] | None = None,
        plant: Plant | None = None,
    ) -> HuhrSim:
        """The robot on the scenario's floor at its start position and yaw; seed and current
        default to the scenario's; ``plant`` to the nominal one."""
        check_for_robot(scenario, params)  # ScenarioError: a plane too short, an overhang too steep
        x, y = scenario.start_xy
        pose = InitialPose.from_euler((x, y, initial_height(params)), scenario.start_yaw, 0.0, 0.0, default_hip_angles())
        return cls(
            params, scenario.pitches, scenario.starts, scenario.frictions,
            seed=scenario.seed if seed is None else seed,
            current=scenario.current if current is None else current,
            initial_pose=pose,
            plant=plant,
            terrain=scenario.terrain,
        )

    # ----------------------------------------------------------------------------- state
    def reset(self, seed: int | None = None, pose: InitialPose | None = None) -> None:
        """Back to the initial pose at rest, time 0, zero commands, noise re-seeded."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        pose = pose or self.default_pose
        d.qpos[0:3] = pose.position
        x, y, z, w = np.asarray(pose.orientation_xyzw) / np.linalg.norm(pose.orientation_xyzw)
        d.qpos[3:7] = [w, x, y, z]
        d.qpos[self._hip_qpos] = np.asarray(pose.hip_angles) - math.pi
        d.ctrl[self._buoyancy] = self.buoyancy
        self._rng = np.random.default_rng(self._seed if seed is None else seed)
        self._depth_rng = np.random.default_rng([DEPTH_STREAM, self._seed if seed is None else seed])
        self._gyro_walk = np.zeros(3)
        mujoco.mj_forward(m, d)
        self._last_encoder = self._quantise(self._measured_hip_angles())
        self._encoder_velocity = np.zeros(N_LEGS)

    @property
    def time(self) -> float:
        """Sim time since reset, s."""
        return float(self.data.time)

    # ----------------------------------------------------------------------------- commands
    def _checked(self, values: ArrayLike, n: int, what: str, limit: float) -> NDArray[np.float64]:
        try:
            a = np.asarray(values, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise CommandError(f"{what}: not a list of numbers") from None
        if a.size != n:
            raise CommandError(f"{what}: expected {n} values, got {a.size}")
        if not np.all(np.isfinite(a)):
            raise CommandError(f"{what}: non-finite value in {a.tolist()}")
        return np.clip(a, -limit, limit)

    def apply_efforts(self, effort: ArrayLike) -> NDArray[np.float64]:
        """Hip torques (N m) for legs 1..6, clamped to the effort limit; held until changed."""
        tau = self._checked(effort, N_LEGS, "hip efforts", self.params.hip_motor.effort_limit)
        self.data.ctrl[self._motor] = tau
        return tau

    def apply_thrust(self, thrust: ArrayLike) -> NDArray[np.float64]:
        """Thruster inputs T1..T8 (N), clamped to the thrust limit; each follows with its lag (and
        the plant's deadband, reverse ratio and gain)."""
        t = self._checked(thrust, N_THRUSTERS, "thrust", self.params.thrusters.limit)
        self.data.ctrl[self._thruster] = self.plant.thrust(t) if self._shaped_thrust else t
        return t

    def apply_disturbance(self, force_world: ArrayLike, torque_world: ArrayLike) -> None:
        """An external wrench on base_link (world frame, about its centre of mass), held until changed."""
        f = self._checked(force_world, 3, "disturbance force", math.inf)
        t = self._checked(torque_world, 3, "disturbance torque", math.inf)
        self.data.xfrc_applied[self._body, 0:3] = f
        self.data.xfrc_applied[self._body, 3:6] = t

    def set_buoyancy(self, force: float) -> None:
        """Override B (N), for tests and what-if runs; ``reset`` restores the plant's."""
        self.data.ctrl[self._buoyancy] = float(force)

    # ----------------------------------------------------------------------------- stepping
    def step(self) -> None:
        """Advance one control period (``substeps`` physics steps)."""
        m, d = self.model, self.data
        before = self._last_encoder
        mujoco.mj_step(m, d, nstep=self.substeps)
        now = self._quantise(self._measured_hip_angles())
        diff = np.mod(now - before + math.pi, 2 * math.pi) - math.pi
        self._encoder_velocity = diff / self.control_period
        self._last_encoder = now

    # ----------------------------------------------------------------------------- sensors
    def _true_hip_angles(self) -> NDArray[np.float64]:
        return np.mod(self.data.qpos[self._hip_qpos] + math.pi, 2 * math.pi)

    def _measured_hip_angles(self) -> NDArray[np.float64]:
        """What the encoders see before quantisation: the true angles plus the plant's offsets."""
        if not self._encoder_offset.any():
            return self._true_hip_angles()
        return np.mod(self._true_hip_angles() + self._encoder_offset, 2 * math.pi)

    def _quantise(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        if self._quantum <= 0:
            return q
        return np.mod(np.round(q / self._quantum) * self._quantum, 2 * math.pi)

    def _read(self, name: str) -> NDArray[np.float64]:
        adr, dim = self._sensor[name]
        return np.array(self.data.sensordata[adr : adr + dim])

    def imu(self) -> ImuReading:
        """Orientation of base_link in ENU, body angular velocity and specific force, with noise."""
        wxyz = self._read("imu_orientation")
        noise = self._rng.normal(size=3) * np.array([self._sigma_rp, self._sigma_rp, self._sigma_yaw])
        # noisy = exp(noise) * true, world-frame noise; MuJoCo's quaternion maths (w, x, y, z)
        # instead of three scipy Rotations, which cost ~0.1 ms per call
        angle = float(np.linalg.norm(noise))
        q_noise = np.array([1.0, 0.0, 0.0, 0.0])
        if angle > 0.0:
            mujoco.mju_axisAngle2Quat(q_noise, noise / angle, angle)
        out = np.empty(4)
        mujoco.mju_mulQuat(out, q_noise, wxyz)
        noisy = out[[1, 2, 3, 0]]
        s = self.params.sensors
        gyro = self._read("imu_gyro") + self._rng.normal(scale=s.gyro_noise, size=3)
        if self.plant.gyro_random_walk > 0.0:  # the bias walks by sigma sqrt(dt) per reading, one per control step
            self._gyro_walk += self._rng.normal(scale=self.plant.gyro_random_walk * math.sqrt(self.control_period), size=3)
            gyro = gyro + self._gyro_walk
        if self._gyro_bias.any():
            gyro = gyro + self._gyro_bias
        accel = self._read("imu_accel") + self._rng.normal(scale=s.accel_noise, size=3)
        return ImuReading(
            orientation_xyzw=noisy,
            angular_velocity=gyro,
            linear_acceleration=accel,
            orientation_covariance=_diag(self._sigma_rp**2, self._sigma_rp**2, self._sigma_yaw**2),
            angular_velocity_covariance=_diag(*(3 * [s.gyro_noise**2])),
            linear_acceleration_covariance=_diag(*(3 * [s.accel_noise**2])),
        )

    def joints(self) -> JointReading:
        """Hip encoders: the paper's q_i in [0, 2 pi), quantised, and their rate."""
        return JointReading(JOINT_NAMES, self._last_encoder.copy(), self._encoder_velocity.copy())

    def wall_distance(self) -> RangeReading:
        """Forward range d from the centre of mass along body x to the next plane (inf if none)."""
        s = self.params.sensors
        raw = float(self._read("wall_range")[0])
        value = raw + self._rng.normal(scale=s.range_noise) if raw >= 0 else math.inf
        if value > s.range_max:
            value = math.inf
        # sensor_msgs/Range carries float32: the reading is what a driver can send, so the in-process
        # loop and the nodes behind the bridge see the same number
        return RangeReading(range=float(np.float32(max(value, 0.0))), min_range=0.0, max_range=s.range_max, field_of_view=0.0)

    def depth(self) -> DepthReading:
        """Absolute pressure at the depth sensor's site (Pa) from its true height, with
        ``sensors.depth_noise`` drawn from the depth sensor's own generator (module docstring)."""
        noise = self.params.sensors.depth_noise
        true = self.depth_model.pressure(float(self.data.site_xpos[self._depth_site, 2]))
        return DepthReading(pressure=true + float(self._depth_rng.normal(scale=noise)), variance=noise * noise)

    def ground_truth(self) -> GroundTruth:
        """Evaluation only: base_link pose and velocity, noise-free."""
        d = self.data
        w, x, y, z = d.qpos[3:7]
        return GroundTruth(
            position=np.array(d.qpos[0:3]),
            orientation_xyzw=np.array([x, y, z, w]),
            linear_velocity=np.array(d.qvel[0:3]),
            angular_velocity=np.array(d.qvel[3:6]),  # a free joint's angular velocity is in the body frame
        )

    def leg_contacts(self) -> LegContactReading:
        """Evaluation only: per leg, contact with any plane, normal and tangential force, slip speed."""
        m, d = self.model, self.data
        in_contact = np.zeros(N_LEGS, dtype=bool)
        normal = np.zeros(N_LEGS)
        tangential = np.zeros(N_LEGS)
        slip = np.zeros(N_LEGS)
        leg_of_body = {int(b): i for i, b in enumerate(self._leg_body)}
        wrench = np.zeros(6)
        jacp = np.zeros((3, m.nv))
        for c in range(d.ncon):
            con = d.contact[c]
            g1, g2 = int(con.geom1), int(con.geom2)
            if g1 in self._plane_geoms:
                leg_geom = g2
            elif g2 in self._plane_geoms:
                leg_geom = g1
            else:
                continue
            leg = leg_of_body.get(int(m.geom_bodyid[leg_geom]))
            if leg is None:
                continue
            mujoco.mj_contactForce(m, d, c, wrench)
            in_contact[leg] = True
            normal[leg] += abs(wrench[0])
            tangential[leg] += math.hypot(wrench[1], wrench[2])
            mujoco.mj_jac(m, d, jacp, None, con.pos, m.geom_bodyid[leg_geom])
            v = jacp @ d.qvel
            n = con.frame[0:3]
            slip[leg] = max(slip[leg], float(np.linalg.norm(v - (v @ n) * n)))
        return LegContactReading(in_contact, normal, tangential, slip)


def _diag(a: float, b: float, c: float) -> tuple[float, ...]:
    return (a, 0.0, 0.0, 0.0, b, 0.0, 0.0, 0.0, c)
