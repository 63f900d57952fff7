"""The depth (pressure) sensor: hydrostatic pressure at a point of the water, and the height of
base_link in the world from a pressure reading.

The water is at rest with its free surface at world height ``hydro.surface_z`` (ENU, z up), where
the pressure is ``hydro.surface_pressure``; below it the absolute pressure grows by rho g per
metre of depth (the hydrostatic law, rho = ``hydro.water_density``, g = ``hydro.gravity``):

    P(z) = P_s + rho g (z_s - z).

The sensor sits at r_s = ``sensors.depth_sensor_position`` in base_link (REP-103). With R the
rotation of base_link in the world (the IMU's orientation), the sensor is at
z_sensor = z + (R r_s)_z, so the height of base_link is

    z = z_s - (P - P_s) / (rho g) - (R r_s)_z.

Pure: no ROS, no MuJoCo. The simulator computes its reading with :meth:`DepthModel.pressure`
and a controller inverts it with :meth:`DepthModel.base_z`, so both use the same law and the
same numbers of the parameter file.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from huhr_core.errors import HuhrError
from huhr_core.params import Params

Vec3 = tuple[float, float, float]
DEPTH_FRAME = "depth_sensor"
"""The depth sensor's frame: its URDF link and MJCF site, and the frame_id of the ``depth`` topic."""


class DepthError(HuhrError, ValueError):
    """An input the conversion cannot take: not finite, not positive where it must be, not a unit quaternion."""


def _finite(value: float, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise DepthError(f"{what}: not a number ({value!r})") from None
    if not math.isfinite(v):
        raise DepthError(f"{what} = {v!r} is not finite")
    return v


def _vector(values: Sequence[float], n: int, what: str) -> tuple[float, ...]:
    try:
        items = tuple(values)
    except TypeError:
        raise DepthError(f"{what}: not a sequence of {n} numbers") from None
    if len(items) != n:
        raise DepthError(f"{what}: expected {n} values, got {len(items)}")
    return tuple(_finite(v, f"{what}[{i}]") for i, v in enumerate(items))


def vertical_offset(orientation_xyzw: Sequence[float], offset: Sequence[float]) -> float:
    """(R r)_z: the world height of the point ``offset`` of base_link (m, REP-103) above base_link's
    origin, with R the rotation of the unit quaternion ``orientation_xyzw`` (x, y, z, w; normalised
    here). DepthError for non-finite values or a quaternion far from unit norm."""
    x, y, z, w = _vector(orientation_xyzw, 4, "orientation")
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not 0.5 < norm < 1.5:
        raise DepthError(f"orientation: norm {norm:g} is not a unit quaternion")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    rx, ry, rz = _vector(offset, 3, "sensor offset")
    # the third row of the rotation matrix of (x, y, z, w)
    return 2.0 * (x * z - y * w) * rx + 2.0 * (y * z + x * w) * ry + (1.0 - 2.0 * (x * x + y * y)) * rz


@dataclass(frozen=True)
class DepthModel:
    """The hydrostatic law of the tank and the sensor's place on the hull (module docstring)."""

    density: float
    """rho, kg/m^3 (> 0)."""
    gravity: float
    """g, m/s^2 (> 0)."""
    surface_pressure: float
    """P_s, Pa: the absolute pressure at the free surface."""
    surface_z: float
    """z_s, m: the world height of the free surface."""
    offset: Vec3
    """r_s, m: the sensor in base_link (REP-103)."""

    def __post_init__(self) -> None:
        for name in ("density", "gravity", "surface_pressure", "surface_z"):
            _finite(getattr(self, name), name)
        _vector(self.offset, 3, "offset")
        if not self.density > 0.0:
            raise DepthError(f"density = {self.density:g} kg/m^3: the pressure gives no height without water (must be > 0)")
        if not self.gravity > 0.0:
            raise DepthError(f"gravity = {self.gravity:g} m/s^2 must be > 0")

    @classmethod
    def from_params(cls, p: Params) -> DepthModel:
        """The model of the parameter file: hydro.water_density, hydro.gravity,
        hydro.surface_pressure, hydro.surface_z and sensors.depth_sensor_position."""
        h = p.hydro
        x, y, z = p.sensors.depth_sensor_position
        return cls(h.water_density, h.gravity, h.surface_pressure, h.surface_z, (x, y, z))

    @property
    def pascal_per_metre(self) -> float:
        """rho g: how much the pressure grows per metre of depth, Pa/m."""
        return self.density * self.gravity

    def pressure(self, z: float) -> float:
        """P(z), Pa: the absolute pressure at world height ``z`` (m)."""
        return self.surface_pressure + self.pascal_per_metre * (self.surface_z - _finite(z, "z"))

    def sensor_z(self, pressure: float) -> float:
        """The world height (m) where the absolute pressure is ``pressure`` (Pa, > 0)."""
        p = _finite(pressure, "pressure")
        if not p > 0.0:
            raise DepthError(f"pressure = {p:g} Pa: an absolute pressure must be > 0")
        return self.surface_z - (p - self.surface_pressure) / self.pascal_per_metre

    def sensor_height_above_base(self, orientation_xyzw: Sequence[float]) -> float:
        """(R r_s)_z, m: how far the sensor is above base_link's origin at this orientation."""
        return vertical_offset(orientation_xyzw, self.offset)

    def base_z(self, pressure: float, orientation_xyzw: Sequence[float]) -> float:
        """z of base_link in the world (m) from the sensor's absolute ``pressure`` (Pa) and
        base_link's orientation in the world (x, y, z, w)."""
        return self.sensor_z(pressure) - self.sensor_height_above_base(orientation_xyzw)

    def base_z_std(self, pressure_std: float) -> float:
        """The standard deviation (m) of :meth:`base_z` that a pressure noise of ``pressure_std`` (Pa RMS) gives."""
        return _finite(pressure_std, "pressure_std") / self.pascal_per_metre
