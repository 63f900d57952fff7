"""Robot parameters: the schema, and the loader of the one parameter file.

The file is ``src/huhr_bringup/config/huhr.params.yaml``, written in the ROS 2 params-file
format (``/**: ros__parameters: ...``) so that the controller nodes read the very same file.
Each dataclass field below carries its rule (unit, range, length); the loader checks every key
against it and rejects unknown keys, so a typo is an error and not a silently ignored value.
The same schema gives the nodes their parameter descriptors.
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from huhr_core.errors import ParameterError, read_yaml

PARAMS_ENV = "HUHR_PARAMS"
"""Environment variable that overrides the default parameter file."""

_REQUIRED = dataclasses.MISSING


def spec(
    unit: str,
    doc: str,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    length: int | None = None,
    absent: float | tuple[float, ...] | None = None,
) -> Any:
    """A required dataclass field with its unit, description and range rule. ``absent``: the value
    of a parameter file that does not have the key (a switch whose 1 is what such files ran, so
    that the copies recorded runs keep beside their bags still load; for the depth sensor's keys, which such runs never
    read, the sensor at base_link's origin, noise-free, under a surface at z = 0 and one atmosphere); without it the key
    is required."""
    return field(
        metadata={"unit": unit, "doc": doc, "gt": gt, "ge": ge, "lt": lt, "le": le, "length": length, "absent": absent}
    )


@dataclass(frozen=True)
class Hull:
    mass: float = spec("kg", "mass of the hull without legs", gt=0)
    size: tuple[float, float, float] = spec("m", "hull box x, y, z in base_link", gt=0, length=3)


@dataclass(frozen=True)
class Legs:
    radius: float = spec("m", "l_r, radius of the C-leg arc (2)", gt=0)
    mass: float = spec("kg", "mass of one C-leg", gt=0)
    capsule_radius: float = spec("m", "thickness radius of the C-leg capsules", gt=0)
    segments: int = spec("-", "capsules per C-leg", ge=8)
    hip_x: float = spec("m", "d1: front hips at +d1, rear hips at -d1", gt=0)
    hip_y: float = spec("m", "d2: left hips at +d2, right hips at -d2", gt=0)
    hip_z: float = spec("m", "height of the hip axes above the centre of mass")


@dataclass(frozen=True)
class HipMotor:
    effort_limit: float = spec("N m", "hip torque limit", gt=0)
    velocity_limit: float = spec("rad/s", "hip speed limit", gt=0)
    damping: float = spec("N m s/rad", "hip joint damping", ge=0)
    armature: float = spec("kg m^2", "hip rotor armature", ge=0)
    kp: float = spec("N m/rad", "k_p of the PD (15)", ge=0)
    kd: float = spec("N m s/rad", "k_d of the PD (15)", ge=0)


@dataclass(frozen=True)
class Thrusters:
    l1: float = spec("m", "lateral spacing of the vertical thrusters T1..T4 (1)", gt=0)
    l2: float = spec("m", "longitudinal spacing of the vertical thrusters (1)", gt=0)
    l3: float = spec("m", "longitudinal spacing of the lateral thrusters T5..T8 (1)", gt=0)
    l4: float = spec("m", "lateral spacing of the lateral thrusters (1)", gt=0)
    limit: float = spec("N", "thrust limit, |T_j| <= limit", gt=0)
    time_constant: float = spec("s", "first-order thrust lag", ge=0)


@dataclass(frozen=True)
class Hydro:
    gravity: float = spec("m/s^2", "gravitational acceleration", gt=0)
    buoyancy_ratio: float = spec("-", "B / G of (8)", gt=0)
    center_of_buoyancy: tuple[float, float, float] = spec(
        "m", "r_B of (8) in base_link (REP-103)", length=3
    )
    water_density: float = spec("kg/m^3", "water density", ge=0)
    water_viscosity: float = spec("Pa s", "water dynamic viscosity", ge=0)
    surface_pressure: float = spec("Pa", "absolute pressure at the water's free surface (the depth sensor's zero depth)", gt=0,
                                   absent=101325.0)
    surface_z: float = spec("m", "world height (ENU z) of the water's free surface in the simulated tank", absent=0.0)


@dataclass(frozen=True)
class Sensors:
    imu_roll_pitch_noise_deg: float = spec("deg", "IMU roll/pitch noise, RMS", ge=0)
    imu_yaw_noise_deg: float = spec("deg", "IMU yaw noise, RMS", ge=0)
    encoder_resolution_deg: float = spec("deg", "hip encoder quantum", ge=0)
    gyro_noise: float = spec("rad/s", "IMU angular velocity noise, RMS", ge=0)
    accel_noise: float = spec("m/s^2", "IMU linear acceleration noise, RMS", ge=0)
    range_noise: float = spec("m", "forward range noise, RMS", ge=0)
    range_max: float = spec("m", "forward range limit", gt=0)
    depth_sensor_position: tuple[float, float, float] = spec("m", "the depth (pressure) sensor in base_link (REP-103)", length=3,
                                                             absent=(0.0, 0.0, 0.0))
    depth_noise: float = spec("Pa", "depth sensor absolute-pressure noise, RMS", ge=0, absent=0.0)


@dataclass(frozen=True)
class Sim:
    timestep: float = spec("s", "physics step", gt=0, le=0.002)
    friction_torsion: float = spec("-", "torsional contact friction", ge=0)
    friction_rolling: float = spec("-", "rolling contact friction", ge=0)
    impratio: float = spec("-", "ratio of frictional to normal constraint impedance (elliptic cones)", ge=1)


@dataclass(frozen=True)
class Cpg:
    omega: float = spec("Hz", "oscillation frequency omega of (12)", gt=0)
    radius: float = spec("-", "limit-cycle radius R of (12)", gt=0)
    sigma: float = spec("1/s", "convergence factor sigma of (12)", gt=0)
    coupling: float = spec("1/s", "coupling coefficient lambda of (12)", ge=0)


@dataclass(frozen=True)
class Gait:
    theta_s0: float = spec("rad", "initial support angle theta_s0 of (19)", gt=0, lt=math.pi)
    k: float = spec("-", "k of theta_t = 2 pi - theta_s + k Delta theta (14)", ge=0)
    k_psi: float = spec("rad/rad", "yaw gain k_psi of (19)", ge=0)
    theta_s_min: float = spec("rad", "lower clamp of (19)", gt=0, lt=math.pi)
    theta_s_max: float = spec("rad", "upper clamp of (19)", gt=0, lt=math.pi)
    theta_s2_max: float = spec("rad", "upper bound of the solution of (11)", gt=0, le=math.pi)
    heading_filter: float = spec("s", "time constant of the low-pass on the heading error fed to (19); 0 = none", ge=0, le=10)
    heading_gyro: int = spec("-", "1: the heading filter predicts with the gyro's turn rate about the plane normal and corrects "
                             "with the noisy heading (a complementary filter, no lag); 0: low-pass only", ge=0, le=1)
    max_desired_yaw: float = spec("rad", "largest |psi_d| an operator may send; beyond it the command is rejected", gt=0, le=100)
    desired_yaw_rate: float = spec("rad/s", "fastest change of the psi_d that (19) uses, in sim time: a step command slews", gt=0)
    timing: int = spec("-", "timing law of (14)/(18) within each half-cycle: 0 = as printed, sin(pi/2 u_i); 1 = uniform in "
                       "the oscillator phase, constant stance speed and C1 swing (huhr_core.gait)", ge=0, le=1)
    stance_hold: int = spec("-", "1: theta_si is taken from (19) (or (11)) at touchdown and held over the stance; 0 = as printed, "
                            "(14) with the theta_si of (19) re-evaluated every step, also mid-stance", ge=0, le=1, absent=1)
    swing_average: int = spec("-", "1: theta_ti = 2 pi - (theta_si + theta_si,next)/2 + k Delta theta_i, the swing lands on the next "
                              "stance's theta_s; 0 = as printed after (14), 2 pi - theta_si + k Delta theta_i (both agree with "
                              "gait.stance_hold 0)", ge=0, le=1, absent=1)


@dataclass(frozen=True)
class Control:
    period: float = spec("s", "control step", gt=0)
    k_phi: float = spec("N m/rad", "roll gain k_phi of (16)", ge=0)


@dataclass(frozen=True)
class Allocation:
    mu: float = spec("-", "friction coefficient assumed by the no-slip constraint (4)", gt=0)
    normal_force_margin: float = spec("-", "N_i >= margin |F_tau_ix| / mu", ge=1)
    min_normal_force: float = spec("N", "pressing force per stance leg at zero torque", ge=0)
    transition_rear_thrust: float = spec("N", "basic thrust on T3, T4 in a transition at a concave edge, on T1, T2 at a convex one "
                                          "(times sin|Delta|)", ge=0)
    hip_reaction_gain: float = spec("-", "share of the stance hip torques' pitch reaction cancelled by thrust", ge=0, le=2)
    yaw_gain: float = spec("N m/rad", "thrusters' yaw moment -gain * (filtered heading error of (19)) about the plane normal, "
                           "outside transitions; 0 = the paper (legs steer alone)", ge=0, le=20)
    yaw_integral_gain: float = spec("N m/(rad s)", "thrusters' yaw moment -gain * (time integral of that heading error) on a plane, "
                                    "against a steady yaw disturbance; 0 = none", ge=0, le=20)
    yaw_integral_limit: float = spec("N m", "the most yaw moment that integral gives", ge=0, le=20)


@dataclass(frozen=True)
class Switching:
    distance_threshold: float = spec("m", "D of (21)", gt=0)
    pitch_threshold: float = spec("rad", "vartheta of (21)", gt=0)
    pitch_rise: float = spec("rad", "pitch rise that stands in for c1 without a range sensor", gt=0)
    pitch_rise_fraction: float = spec("-", "the pitch-rise detector's threshold is at most this fraction of the next "
                                      "plane's change in pitch", gt=0, lt=1)
    pitch_rise_window: float = spec("s", "time window of the pitch-rise detector", gt=0)
    settle_time: float = spec("s", "after c2 the pitch-change detector starts this much later, once the body has settled on its "
                              "plane (beyond the paper; 0: at once, what files without the key ran)", ge=0, absent=0.0)
    middle_legs_at: float = spec("-", "fraction of the pitch change at which the middle legs change plane", gt=0, lt=1)
    rear_legs_at: float = spec("-", "fraction of the pitch change at which the rear legs change plane", gt=0, le=1)
    use_range: int = spec("-", "1: c1 of (21) from the forward range d where a range sensor is present; 0: the pitch-rise "
                          "detector alone, as the paper's experiment (Sec. IV)", ge=0, le=1, absent=1)


@dataclass(frozen=True)
class Safety:
    watchdog_timeout: float = spec("s", "sim time without imu or joint_states (or another input) before a controller node "
                                   "goes to its safe state", gt=0, le=10)
    command_timeout: float = spec("s", "sim time without hip_efforts or thrust before the driver (sim bridge) holds the legs "
                                  "and the thrust", gt=0, le=10)
    thrust_hold: float = spec("s", "after command_timeout, the driver holds the last thrust this long", ge=0, le=600)
    thrust_ramp: float = spec("s", "then ramps the thrust linearly to zero over this long", ge=0, le=600)


@dataclass(frozen=True)
class Swim:
    """The swim controller (huhr_core.swim, docs/swim.md), beyond the paper. A copy of the parameter
    file that has no ``swim`` section at all (one kept beside a bag recorded before it existed) takes
    the installed file's (OPTIONAL_SECTIONS): such a run never swam."""

    cruise_height: float = spec("m", "z_land: height of base_link above the world's z = 0 held while swimming", gt=0)
    lift_rate: float = spec("m/s", "slew of the height reference from the start height to cruise_height", gt=0)
    cruise_speed: float = spec("m/s", "forward speed while the target plane is far", gt=0)
    approach_speed: float = spec("m/s", "least speed toward the landing distance and toward the plane", gt=0)
    close_speed: float = spec("m/s", "most speed toward the target plane while landing", gt=0)
    brake_gain: float = spec("1/s", "k_b: desired speed k_b times the distance left, within those speeds", gt=0)
    land_distance: float = spec("m", "D_land: forward range at which c1 starts the landing", gt=0)
    approach_pitch_offset: float = spec("rad", "the landing approaches at theta_bar less this, where the range ray still meets "
                                        "the plane; the rest of the rotation follows touchdown", gt=0, lt=1.2)
    pitch_rate: float = spec("rad/s", "slew of the pitch reference", gt=0)
    press_force: float = spec("N", "force along -n pressing the landed legs on the plane", ge=0)
    press_ramp: float = spec("s", "the pressing force ramps from zero at touchdown to press_force over this long", ge=0)
    press_pitch_tolerance: float = spec("rad", "|theta - goal| within which the body counts as at its pitch (rotation done, "
                                        "pressed)", gt=0)
    press_settle: float = spec("s", "time at theta_bar after touchdown before the landing counts as pressed", ge=0)
    touch_margin: float = spec("m", "touchdown when h <= the contact distance plus this; the approach aims this far inside it",
                               gt=0)
    min_ray_sine: float = spec("-", "the range measures the normal distance only where the ray meets the plane at an angle whose "
                               "sine is at least this", gt=0, lt=1)
    blind_time: float = spec("s", "the normal distance observer dead-reckons at most this long without a reading", gt=0)
    stow_angle: float = spec("rad", "hip angle q of every leg while cruising (3 pi / 2: pointing backward)", ge=0,
                             lt=2 * math.pi)
    land_angle: float = spec("rad", "hip angle q of every leg while landing (pi: pointing at the plane, mid-stance)", ge=0,
                             lt=2 * math.pi)
    height_kp: float = spec("N/m", "k_z of the height law", ge=0)
    height_kd: float = spec("N s/m", "c_z of the height law", ge=0)
    height_ki: float = spec("N/(m s)", "integral gain of the height law", ge=0)
    speed_kp: float = spec("N s/m", "k_v of the forward and normal speed laws", ge=0)
    speed_ki: float = spec("N/m", "integral gain of the forward speed law", ge=0)
    attitude_kp: float = spec("N m/rad", "k_R of the attitude law", ge=0)
    attitude_kd: float = spec("N m s/rad", "k_w of the attitude law", ge=0)
    attitude_ki: float = spec("N m/(rad s)", "integral gain of the attitude law", ge=0)
    force_integral_limit: float = spec("N", "the most force an integral (height, speed) gives", ge=0)
    moment_integral_limit: float = spec("N m", "the most moment the attitude integral gives, per axis", ge=0)
    max_force: float = spec("N", "the most translational force the laws ask (world frame, before g(t))", gt=0)
    max_moment: float = spec("N m", "the most moment the attitude law asks (before g(t))", gt=0)
    filter_bandwidth: float = spec("rad/s", "poles of the observers of z, the range and the normal distance", gt=0)


@dataclass(frozen=True)
class Params:
    """All robot parameters, one frozen dataclass per section of the file."""

    hull: Hull
    legs: Legs
    hip_motor: HipMotor
    thrusters: Thrusters
    hydro: Hydro
    sensors: Sensors
    sim: Sim
    cpg: Cpg
    gait: Gait
    control: Control
    allocation: Allocation
    switching: Switching
    safety: Safety
    swim: Swim
    source: str = "<memory>"

    @property
    def total_mass(self) -> float:
        """Hull plus six legs, kg."""
        return self.hull.mass + 6 * self.legs.mass

    @property
    def weight(self) -> float:
        """G of (8), N."""
        return self.total_mass * self.hydro.gravity

    @property
    def buoyancy(self) -> float:
        """B of (8), N."""
        return self.hydro.buoyancy_ratio * self.weight

    @property
    def hip_span(self) -> float:
        """L of (10)-(11): distance between the front and the rear hip joints, m."""
        return 2.0 * self.legs.hip_x

    @property
    def leg_reach(self) -> float:
        """m: the farthest a C-leg's surface reaches from its hip, 2 l_r plus the leg's thickness."""
        return 2.0 * self.legs.radius + self.legs.capsule_radius

    @property
    def ride_height(self) -> float:
        """m: the centre of mass (and the range sensor) above the plane the robot stands on, with the
        legs' diameters perpendicular to it (q = pi)."""
        return self.leg_reach - self.legs.hip_z


SECTIONS: dict[str, type] = {
    f.name: f.type if isinstance(f.type, type) else globals()[f.type]
    for f in dataclasses.fields(Params)
    if f.name != "source"
}


def parameter_specs() -> dict[str, dict[str, Any]]:
    """Every dotted parameter name with its python type and rule (for node descriptors)."""
    out: dict[str, dict[str, Any]] = {}
    for section, cls in SECTIONS.items():
        for f in dataclasses.fields(cls):
            out[f"{section}.{f.name}"] = {"type": _field_type(f), **f.metadata}
    return out


def _field_type(f: dataclasses.Field[Any]) -> str:
    t = str(f.type)
    if t.startswith("tuple"):
        return "float_array"
    return t


def bringup_dir() -> Path:
    """huhr_bringup's data folder (config/, scenarios/): its installed share, else the source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory

        share = Path(get_package_share_directory("huhr_bringup"))
        if (share / "config").is_dir():
            return share
    except (ImportError, LookupError, ValueError, OSError):
        pass
    for parent in Path(__file__).resolve().parents:
        candidate = parent / "src" / "huhr_bringup"
        if (candidate / "config").is_dir():
            return candidate
    return Path("src/huhr_bringup")


def default_params_file() -> Path:
    """The parameter file: $HUHR_PARAMS, else config/huhr.params.yaml of huhr_bringup."""
    env = os.environ.get(PARAMS_ENV)
    if env:
        return Path(env)
    return bringup_dir() / "config" / "huhr.params.yaml"


def profiles_dir() -> Path:
    """The shipped overlays (``config/profiles/NAME.yaml`` of huhr_bringup), e.g. ``paper_strict``."""
    return bringup_dir() / "config" / "profiles"


def overlay_file(name: str | os.PathLike[str]) -> Path:
    """An overlay's file: ``name`` itself when it is a file, else the shipped profile of that name."""
    path = Path(name)
    if path.is_file():
        return path
    candidate = profiles_dir() / f"{path.name}.yaml"
    if path.name == str(name) and candidate.is_file():
        return candidate
    known = ", ".join(sorted(p.stem for p in profiles_dir().glob("*.yaml"))) or "none"
    raise ParameterError(str(name), "<file>", f"is neither a file nor a shipped profile (profiles: {known})")


def read_overlay(name: str | os.PathLike[str]) -> tuple[str, dict[str, Any]]:
    """An overlay: a params file (the parameter file's format) with only some keys. Returns its
    source and its dotted keys, each checked against the schema; ParameterError names the overlay
    file and the key."""
    file = overlay_file(name)
    source = str(file)
    flat = flatten_ros_params(read_yaml(file, ParameterError), source)
    fields = {f"{section}.{f.name}": f for section, cls in SECTIONS.items() for f in dataclasses.fields(cls)}
    for key, value in flat.items():
        if key not in fields:
            raise ParameterError(source, key, "is not a known parameter (check the spelling)")
        flat[key] = _check_value(source, key, value, fields[key])
    return source, flat


def overlay_params(params: Params, overlay: str | os.PathLike[str]) -> Params:
    """``params`` with the keys of an overlay (``read_overlay``) put over them; the source names both."""
    source, flat = read_overlay(overlay)
    return params_from_flat({**params_to_flat(params), **flat}, f"{params.source} + {source}")


def params_to_flat(params: Params) -> dict[str, Any]:
    """Every dotted key of ``params`` with its value (a tuple as a list), as the file writes it."""
    out: dict[str, Any] = {}
    for section, cls in SECTIONS.items():
        for f in dataclasses.fields(cls):
            value = getattr(getattr(params, section), f.name)
            out[f"{section}.{f.name}"] = list(value) if isinstance(value, tuple) else value
    return out


def params_yaml(params: Params) -> str:
    """``params`` as a parameter file (the ROS 2 params-file format), headed by their source."""
    nested: dict[str, dict[str, Any]] = {}
    for key, value in params_to_flat(params).items():
        section, name = key.split(".")
        nested.setdefault(section, {})[name] = value
    head = f"# HUHR parameters, written from {params.source}\n"
    return head + yaml.dump({"/**": {"ros__parameters": nested}}, Dumper=_FileDumper, sort_keys=False, default_flow_style=False)


class _FileDumper(yaml.SafeDumper):
    """Block mappings, as the parameter file is written, with each list on its key's line."""


_FileDumper.add_representer(list, lambda dumper, value: dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=True))


def write_params(params: Params, path: str | os.PathLike[str]) -> Params:
    """Write ``params`` to ``path`` as a parameter file; returns them loaded back from it (their source that file)."""
    file = Path(path)
    file.parent.mkdir(parents=True, exist_ok=True)
    file.write_text(params_yaml(params), encoding="utf-8")
    written = load_params(file)
    if dataclasses.replace(written, source=params.source) != params:
        raise ParameterError(str(file), "<file>", "does not read back as the parameters written")
    return written


def load_params(path: str | os.PathLike[str] | None = None, overrides: Mapping[str, Any] | None = None,
                overlay: str | os.PathLike[str] | None = None) -> Params:
    """Load and validate the parameter file.

    ``overlay``: a params file with only some keys (or the name of a shipped profile,
    ``overlay_file``), put over the file's values; unknown keys and bad values are named with the
    overlay's file. ``overrides`` maps dotted names (``"cpg.omega"``) to values, put over both and
    checked by the same rules, so a node's ``set_parameters`` and a test's variation go through
    one validator. Raises ParameterError naming the file, the key and the rule.
    """
    file = Path(path) if path is not None else default_params_file()
    source = str(file)
    doc = read_yaml(file, ParameterError)
    flat = flatten_ros_params(doc, source)
    if overlay is not None:
        overlay_source, extra = read_overlay(overlay)
        flat.update(extra)
        source = f"{source} + {overlay_source}"
    if overrides:
        known = parameter_specs()
        for key, value in overrides.items():
            if key not in known:
                raise ParameterError(source, key, "is not a known parameter")
            flat[key] = value
    return params_from_flat(flat, source)


def flatten_ros_params(doc: Any, source: str) -> dict[str, Any]:
    """Flatten a ROS 2 params file (``<node or /**>: ros__parameters: {...}``) to dotted keys."""
    if not isinstance(doc, dict) or not doc:
        raise ParameterError(source, "<file>", "must be a mapping '/**: ros__parameters: ...'")
    node_key = "/**" if "/**" in doc else next(iter(doc))
    node = doc[node_key]
    if not isinstance(node, dict) or "ros__parameters" not in node:
        raise ParameterError(source, f"{node_key}.ros__parameters", "is required")
    params = node["ros__parameters"]
    if not isinstance(params, dict):
        raise ParameterError(source, f"{node_key}.ros__parameters", "must be a mapping")
    flat: dict[str, Any] = {}

    def walk(prefix: str, value: Any) -> None:
        if isinstance(value, dict):
            for k, v in value.items():
                walk(f"{prefix}.{k}" if prefix else str(k), v)
        else:
            flat[prefix] = value

    walk("", params)
    return flat


OPTIONAL_SECTIONS = ("swim",)
"""Sections a parameter file may lack entirely: they come from the installed file (default_params_file)."""


def params_from_flat(flat: Mapping[str, Any], source: str = "<memory>") -> Params:
    """Build Params from dotted keys, checking every key, type and range. A section of
    OPTIONAL_SECTIONS with none of its keys given is the installed file's."""
    missing = [s for s in OPTIONAL_SECTIONS if not any(k.startswith(f"{s}.") for k in flat)]
    if missing:
        default = default_params_file()
        installed = flatten_ros_params(read_yaml(default, ParameterError), str(default))
        taken = {k: v for k, v in installed.items() if k.split(".", 1)[0] in missing}
        if taken:
            flat = {**taken, **flat}
    known = set(parameter_specs())
    for key in flat:
        if key not in known:
            raise ParameterError(source, key, "is not a known parameter (check the spelling)")
    sections: dict[str, Any] = {}
    for section, cls in SECTIONS.items():
        values: dict[str, Any] = {}
        for f in dataclasses.fields(cls):
            key = f"{section}.{f.name}"
            if key in flat:
                values[f.name] = _check_value(source, key, flat[key], f)
            elif f.metadata["absent"] is not None:
                values[f.name] = _check_value(source, key, f.metadata["absent"], f)
            else:
                raise ParameterError(source, key, "is required but missing")
        sections[section] = cls(**values)
    params = Params(**sections, source=source)
    _check_cross_rules(params)
    return params


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_value(source: str, key: str, value: Any, f: dataclasses.Field[Any]) -> Any:
    kind = _field_type(f)
    meta = f.metadata
    if kind == "float_array":
        if not isinstance(value, (list, tuple)) or not all(_is_number(v) for v in value):
            raise ParameterError(source, key, f"must be a list of numbers, got {value!r}")
        if meta["length"] is not None and len(value) != meta["length"]:
            raise ParameterError(source, key, f"must have {meta['length']} elements, got {len(value)}")
        items = tuple(float(v) for v in value)
        for v in items:
            _check_range(source, key, v, meta)
        return items
    if kind == "int":
        if not isinstance(value, int) or isinstance(value, bool):
            raise ParameterError(source, key, f"must be an integer, got {value!r}")
        _check_range(source, key, value, meta)
        return value
    if not _is_number(value):
        raise ParameterError(source, key, f"must be a number, got {value!r}")
    _check_range(source, key, float(value), meta)
    return float(value)


def _check_range(source: str, key: str, v: float, meta: Mapping[str, Any]) -> None:
    unit = meta["unit"]
    if not math.isfinite(v):
        raise ParameterError(source, key, f"must be finite, got {v!r}")
    if meta["gt"] is not None and not v > meta["gt"]:
        raise ParameterError(source, key, f"must be > {meta['gt']:g} {unit}, got {v:g}")
    if meta["ge"] is not None and not v >= meta["ge"]:
        raise ParameterError(source, key, f"must be >= {meta['ge']:g} {unit}, got {v:g}")
    if meta["lt"] is not None and not v < meta["lt"]:
        raise ParameterError(source, key, f"must be < {meta['lt']:g} {unit}, got {v:g}")
    if meta["le"] is not None and not v <= meta["le"]:
        raise ParameterError(source, key, f"must be <= {meta['le']:g} {unit}, got {v:g}")


def _check_cross_rules(p: Params) -> None:
    g = p.gait
    if not g.theta_s_min < g.theta_s_max:
        raise ParameterError(p.source, "gait.theta_s_min", "must be < gait.theta_s_max")
    if not g.theta_s_min <= g.theta_s0 <= g.theta_s_max:
        raise ParameterError(p.source, "gait.theta_s0", "must lie in [gait.theta_s_min, gait.theta_s_max]")
    if not g.theta_s2_max >= g.theta_s_max:
        raise ParameterError(p.source, "gait.theta_s2_max", "must be >= gait.theta_s_max")
    if not p.switching.middle_legs_at <= p.switching.rear_legs_at:
        raise ParameterError(p.source, "switching.middle_legs_at", "must be <= switching.rear_legs_at (front to rear, Fig. 8)")
    ratio = p.control.period / p.sim.timestep
    if abs(ratio - round(ratio)) > 1e-9:
        raise ParameterError(p.source, "sim.timestep", "must divide control.period into whole physics steps")
    if p.legs.capsule_radius >= p.legs.radius:
        raise ParameterError(p.source, "legs.capsule_radius", "must be < legs.radius")
    if p.legs.hip_y <= p.hull.size[1] / 2:
        raise ParameterError(p.source, "legs.hip_y", "must put the hips outside the hull (> hull.size[1] / 2)")
