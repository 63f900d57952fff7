"""The simulated plant: how the robot in MuJoCo differs from the parameter file the controllers use.

The controllers know the robot only through the one parameter file. A real robot is not that
file: it is heavier or lighter, trimmed a little off, its thrusters differ from unit to unit and
push less in reverse, its gyro has a bias, its hip encoders were zeroed by hand. A plant file
names those differences, and the simulator (``HuhrSim``, ``build_mjcf``) builds the robot from
the parameter file *plus* the plant file; the controllers never see it.

    plant:
      name: realistic
      hull: {mass_scale: 1.03, inertia_scale: [1.15, 1.15, 1.15], com_offset: [0.004, -0.003, -0.004]}
      hydro: {buoyancy_ratio: 1.035, cob_offset: [0.0, 0.003, -0.005], added_mass: true}
      thrusters: {gain: [...8 factors...], reverse_ratio: 0.8, deadband: 0.3, time_constant: 0.1}
      imu: {gyro_bias: [0.003, -0.002, 0.004], gyro_random_walk: 0.0002}
      encoders: {offset_deg: [...6 angles...]}
      contact: {friction_scale: 0.85}

Every key is optional; a missing one is the parameter file's value (``Plant()`` is the nominal
plant, and builds exactly the nominal model). What each term does in the simulator:

- ``hull``: the hull's mass times ``mass_scale``; its box inertia times ``inertia_scale``
  (per axis of base_link); its centre of mass at ``com_offset`` from base_link's origin, where
  the controllers assume it.
- ``hydro``: the true B / G (``buoyancy_ratio``, of the true weight); the centre of buoyancy at
  ``r_B + cob_offset``. ``added_mass``: the hull moves the water around it. MuJoCo's ellipsoid
  fluid model gives the velocity terms of the added mass and the blunt and slender drag, but not
  the acceleration term -m_A a (measured: a force along the hull's normal accelerates it as if no
  water moved with it). That term is added as inertia: the virtual masses m_A,i = rho V kappa_i /
  (2 - kappa_i) of the hull's ellipsoid (Tuckerman 1925, as in MuJoCo's fluid documentation), taken
  isotropic at their median (a rigid body's mass is a scalar), its weight cancelled at the body's
  centre of mass (MuJoCo's ``gravcomp``: the entrained water is neutral), and the virtual moments of
  inertia I_A,i per axis.
- ``thrusters``: thruster j delivers ``gain[j]`` times its command, ``reverse_ratio`` of that
  when it pushes backwards, nothing below ``deadband`` (N), and follows with ``time_constant``.
- ``imu``: the gyro reads ``gyro_bias`` plus a random walk of ``gyro_random_walk``
  rad/s per sqrt(s) on top of its white noise.
- ``encoders``: each hip encoder reads the true angle plus ``offset_deg``.
- ``contact``: the planes' friction is the scenario's times ``friction_scale``, while the
  allocator keeps assuming ``allocation.mu``.

``load_plant`` validates a file and names the file, the key and the rule of any mistake.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from huhr_core.errors import FileRuleError, read_yaml
from huhr_core.geometry import N_LEGS, N_THRUSTERS
from huhr_core.params import Params

NOMINAL = "nominal"
"""The plant name that means: the parameter file as it is."""


class PlantError(FileRuleError):
    """A plant file breaks a rule."""

    what = "plant key"


Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Plant:
    """The differences of the simulated robot from the parameter file (module docstring)."""

    name: str = NOMINAL
    source: str = "<nominal>"
    mass_scale: float = 1.0
    inertia_scale: Vec3 = (1.0, 1.0, 1.0)
    com_offset: Vec3 = (0.0, 0.0, 0.0)
    buoyancy_ratio: float | None = None
    cob_offset: Vec3 = (0.0, 0.0, 0.0)
    added_mass: bool = False
    thrust_gain: tuple[float, ...] = (1.0,) * N_THRUSTERS
    reverse_ratio: float = 1.0
    deadband: float = 0.0
    time_constant: float | None = None
    gyro_bias: Vec3 = (0.0, 0.0, 0.0)
    gyro_random_walk: float = 0.0
    encoder_offset_deg: tuple[float, ...] = (0.0,) * N_LEGS
    friction_scale: float = 1.0

    @property
    def nominal(self) -> bool:
        """True when every term is the parameter file's (the name aside)."""
        return all(getattr(self, f.name) == f.default for f in fields(self) if f.name not in ("name", "source"))

    def thrust(self, command: np.ndarray) -> np.ndarray:
        """What the thrusters are driven to for a command (before their gain and lag): zero inside the
        deadband, ``reverse_ratio`` of it backwards."""
        out = np.where(np.abs(command) < self.deadband, 0.0, command)
        return np.where(out < 0.0, self.reverse_ratio * out, out)


_SECTIONS: dict[str, dict[str, tuple[str, str, int]]] = {
    # section -> key -> (Plant field, kind, length); kinds: "factor" (> 0), "offset" (finite), "flag",
    # "ratio" (in (0, 1]), "nonneg" (>= 0)
    "hull": {"mass_scale": ("mass_scale", "factor", 0), "inertia_scale": ("inertia_scale", "factor", 3),
             "com_offset": ("com_offset", "offset", 3)},
    "hydro": {"buoyancy_ratio": ("buoyancy_ratio", "factor", 0), "cob_offset": ("cob_offset", "offset", 3),
              "added_mass": ("added_mass", "flag", 0)},
    "thrusters": {"gain": ("thrust_gain", "factor", N_THRUSTERS), "reverse_ratio": ("reverse_ratio", "ratio", 0),
                  "deadband": ("deadband", "nonneg", 0), "time_constant": ("time_constant", "nonneg", 0)},
    "imu": {"gyro_bias": ("gyro_bias", "offset", 3), "gyro_random_walk": ("gyro_random_walk", "nonneg", 0)},
    "encoders": {"offset_deg": ("encoder_offset_deg", "offset", N_LEGS)},
    "contact": {"friction_scale": ("friction_scale", "factor", 0)},
}


def _value(source: str, key: str, raw: Any, kind: str, length: int) -> Any:
    if kind == "flag":
        if not isinstance(raw, bool):
            raise PlantError(source, key, f"must be true or false, got {raw!r}")
        return raw
    items = raw if length else [raw]
    if not isinstance(items, list) or (length and len(items) != length):
        raise PlantError(source, key, f"must be a list of {length} numbers, got {raw!r}" if length else f"must be a number, got {raw!r}")
    out = []
    for x in items:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise PlantError(source, key, f"must hold finite numbers, got {raw!r}")
        x = float(x)
        if kind == "factor" and not x > 0.0:
            raise PlantError(source, key, f"must be > 0, got {x:g}")
        if kind == "ratio" and not 0.0 < x <= 1.0:
            raise PlantError(source, key, f"must be in (0, 1], got {x:g}")
        if kind == "nonneg" and x < 0.0:
            raise PlantError(source, key, f"must be >= 0, got {x:g}")
        out.append(x)
    return tuple(out) if length else out[0]


def plant_from_dict(doc: Any, source: str) -> Plant:
    """A Plant from the parsed file (module docstring's layout); raises PlantError."""
    if not isinstance(doc, dict) or set(doc) != {"plant"} or not isinstance(doc["plant"], dict):
        raise PlantError(source, "<file>", "must hold one mapping 'plant:'")
    body = dict(doc["plant"])
    name = body.pop("name", None)
    if not isinstance(name, str) or not name.strip():
        raise PlantError(source, "plant.name", "must be a non-empty string")
    values: dict[str, Any] = {"name": name, "source": source}
    for section, content in body.items():
        keys = _SECTIONS.get(section)
        if keys is None:
            raise PlantError(source, f"plant.{section}", f"is not a section (known: name, {', '.join(_SECTIONS)})")
        if not isinstance(content, dict):
            raise PlantError(source, f"plant.{section}", "must be a mapping")
        for key, raw in content.items():
            if key not in keys:
                raise PlantError(source, f"plant.{section}.{key}", f"is not a key of {section} (known: {', '.join(keys)})")
            field_name, kind, length = keys[key]
            values[field_name] = _value(source, f"plant.{section}.{key}", raw, kind, length)
    return Plant(**values)


def plants_dir() -> Path:
    """Where the shipped plant files are: the installed share directory, else the source tree."""
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

        try:
            installed = Path(get_package_share_directory("huhr_sim_bridge")) / "plants"
            if installed.is_dir():
                return installed
        except PackageNotFoundError:
            pass
    except ImportError:
        pass
    return Path(__file__).resolve().parent.parent / "plants"


def shipped_plants() -> list[str]:
    """The names of the shipped plant profiles, ``nominal`` first."""
    return [NOMINAL, *sorted(p.stem for p in plants_dir().glob("*.yaml"))]


def load_plant(name_or_path: str | os.PathLike[str] | None) -> Plant:
    """``nominal`` (or empty / None): the parameter file as it is; a shipped profile's name
    (``realistic``); or a plant file's path. Raises PlantError naming what is wrong."""
    if name_or_path is None or str(name_or_path) in ("", NOMINAL):
        return Plant()
    text = str(name_or_path)
    path = Path(text)
    if not (text.endswith((".yaml", ".yml")) or os.sep in text):
        path = plants_dir() / f"{text}.yaml"
        if not path.is_file():
            raise PlantError(text, "<name>", f"is not a shipped plant (known: {', '.join(shipped_plants())}) nor a file")
    return plant_from_dict(read_yaml(path, PlantError), str(path))


# --------------------------------------------------------------------------- added mass
def _kappa(r: Vec3) -> tuple[float, float, float]:
    """Tuckerman's kappa_i = int_0^inf r_x r_y r_z / sqrt((r_i^2 + l)^3 (r_j^2 + l)(r_k^2 + l)) dl."""
    from scipy.integrate import quad

    out = []
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3

        def f(lam: float, i: int = i, j: int = j, k: int = k) -> float:
            return r[0] * r[1] * r[2] / math.sqrt((r[i] ** 2 + lam) ** 3 * (r[j] ** 2 + lam) * (r[k] ** 2 + lam))

        out.append(quad(f, 0.0, math.inf, limit=200)[0])
    return out[0], out[1], out[2]


def virtual_inertia(semi_axes: Vec3, density: float) -> tuple[Vec3, Vec3]:
    """Virtual masses m_A,i (kg) and moments of inertia I_A,i (kg m^2) of an ellipsoid of
    ``semi_axes`` (m) in a fluid of ``density`` (Tuckerman 1925; MuJoCo's fluid documentation)."""
    r = semi_axes
    volume = 4.0 / 3.0 * math.pi * r[0] * r[1] * r[2]
    kap = _kappa(r)
    m_a = tuple(density * volume * k / (2.0 - k) for k in kap)
    i_a = []
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        d2 = r[j] ** 2 - r[k] ** 2
        denominator = 2.0 * d2 + (r[j] ** 2 + r[k] ** 2) * (kap[j] - kap[k])
        i_a.append(0.0 if abs(d2) < 1e-12 else density * volume / 5.0 * d2**2 * (kap[k] - kap[j]) / denominator)
    return (m_a[0], m_a[1], m_a[2]), (i_a[0], i_a[1], i_a[2])


# --------------------------------------------------------------------------- the plant's numbers
def hull_semi_axes(p: Params) -> Vec3:
    """The hull box's half sizes: the semi-axes of the ellipsoid MuJoCo's fluid model gives it."""
    x, y, z = (0.5 * float(s) for s in p.hull.size)
    return x, y, z


def added_inertia(p: Params, plant: Plant) -> tuple[float, Vec3]:
    """The added mass as the simulator applies it: the isotropic mass (kg, the median of m_A,i) and
    the moments of inertia I_A,i (kg m^2); zero unless ``plant.added_mass``."""
    if not plant.added_mass:
        return 0.0, (0.0, 0.0, 0.0)
    m_a, i_a = virtual_inertia(hull_semi_axes(p), p.hydro.water_density)
    return float(np.median(m_a)), i_a


def hull_mass(p: Params, plant: Plant) -> float:
    """The simulated hull's own mass, kg (the added mass apart)."""
    return p.hull.mass * plant.mass_scale


def true_weight(p: Params, plant: Plant) -> float:
    """G of the simulated robot, N (the hull and the six legs; the entrained water is neutral)."""
    if plant.mass_scale == 1.0:
        return p.weight
    return (hull_mass(p, plant) + 6 * p.legs.mass) * p.hydro.gravity


def true_buoyancy(p: Params, plant: Plant) -> float:
    """B of the simulated robot, N: its B / G times its weight. (The water that moves with it
    floats itself: the MJCF cancels its weight where it acts, with ``gravcomp``.)"""
    if plant.buoyancy_ratio is None and plant.mass_scale == 1.0:
        return p.buoyancy
    ratio = p.hydro.buoyancy_ratio if plant.buoyancy_ratio is None else plant.buoyancy_ratio
    return ratio * true_weight(p, plant)
