"""Driver emulation: what makes the sim bridge's sensor stream look like a real driver's.

A real HUHR driver is not the lockstep bridge: it publishes its sensors best effort
(rclpy's ``qos_profile_sensor_data``), stamps them with its own clock (there is no ``/clock`` on a
robot), reads the hip encoders a few milliseconds after the IMU, and loses a sample now and then.
The bridge's emulation parameters reproduce that; all of them default to off, and then the bridge
publishes exactly what it publishes without them.

- ``sensor_reliability`` (``reliable`` | ``best_effort``): the QoS of the sensor topics (imu,
  joint_states, wall_distance, depth);
- ``stamp_clock`` (``sim`` | ``wall``): ``wall`` stamps each sensor message with the system clock
  when it is taken (realtime mode at real_time_factor 1, no ``/clock``); the physics still steps
  one control period per step;
- ``joint_stamp_offset_min`` / ``joint_stamp_offset_max`` (s): joint_states of step k is stamped,
  and published, later than the step's IMU by an offset drawn per step uniformly from
  [min, max] (both 0: the IMU's stamp; min = max: a fixed offset);
- ``drop_rate`` (0..1): each sensor message is dropped with this probability, independently per
  topic and per step.

The draws come from generators of their own, seeded by the bridge's ``seed``: one per sensor
topic for the drops, one for the offsets, none of them the simulator's noise generator, so the
sensor noise of a run is the same with and without emulation. Pure Python and numpy, no ROS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from huhr_core.graph import SENSORS

RELIABILITIES = ("reliable", "best_effort")
STAMP_CLOCKS = ("sim", "wall")
SENSOR_TOPICS = SENSORS
"""The driver's sensor topics (huhr_core.graph), in the order the bridge publishes them."""
STREAM_TAG = 0x48554852
"""Mixed into the seed of every emulation generator ("HUHR"), so that none is the simulator's
``default_rng(seed)``."""
_OFFSET_STREAM = 3
"""The stream of the joint_states offsets: the one after the streams of imu, joint_states and
wall_distance (0, 1, 2). Any later sensor topic of the contract (depth) takes a stream after this
one, so that a seed draws the same offsets and the same drops of those three with or without it."""


def _stream(i: int) -> int:
    """The stream of the i-th sensor topic of SENSOR_TOPICS (skipping the offsets' stream)."""
    return i if i < _OFFSET_STREAM else i + 1


@dataclass(frozen=True)
class Emulation:
    """The emulation parameters (module docstring); the defaults emulate nothing."""

    sensor_reliability: str = "reliable"
    stamp_clock: str = "sim"
    joint_stamp_offset_min: float = 0.0
    joint_stamp_offset_max: float = 0.0
    drop_rate: float = 0.0

    @property
    def unsynchronised(self) -> bool:
        """Whether the stream is no longer one stamp per step for every sensor (wall stamps,
        joint offsets or drops): only realtime mode can run so."""
        return self.stamp_clock == "wall" or self.joint_stamp_offset_max > 0.0 or self.drop_rate > 0.0

    @property
    def active(self) -> bool:
        return self != Emulation()


def check(e: Emulation, *, mode: str, publish_clock: bool, real_time_factor: float, period_s: float) -> tuple[str, str] | None:
    """(parameter, rule) of the first emulation parameter that cannot hold with the others; None if all hold."""
    if e.sensor_reliability not in RELIABILITIES:
        return "sensor_reliability", f"must be 'reliable' or 'best_effort', got {e.sensor_reliability!r}"
    if e.stamp_clock not in STAMP_CLOCKS:
        return "stamp_clock", f"must be 'sim' or 'wall', got {e.stamp_clock!r}"
    if not 0.0 <= e.joint_stamp_offset_min <= e.joint_stamp_offset_max:
        return "joint_stamp_offset_max", (f"must be >= joint_stamp_offset_min = {e.joint_stamp_offset_min:g} s (and both >= 0), "
                                          f"got {e.joint_stamp_offset_max:g} s")
    if e.joint_stamp_offset_max >= period_s:
        return "joint_stamp_offset_max", (f"must be below the control period ({period_s:g} s): step k's joint_states comes "
                                          f"before step k+1's imu, got {e.joint_stamp_offset_max:g} s")
    if not 0.0 <= e.drop_rate <= 1.0:
        return "drop_rate", f"must lie in [0, 1], got {e.drop_rate:g}"
    if e.unsynchronised and mode != "realtime":
        name = "stamp_clock" if e.stamp_clock == "wall" else "joint_stamp_offset_max" if e.joint_stamp_offset_max > 0 else "drop_rate"
        return name, "needs mode 'realtime' (lockstep waits for commands stamped with each step's sim time, and for every sensor of it)"
    if e.stamp_clock == "wall" and publish_clock:
        return "stamp_clock", "'wall' needs publish_clock false (/clock would carry sim time, the sensors wall time)"
    if e.stamp_clock == "wall" and real_time_factor != 1.0:
        return "stamp_clock", f"'wall' needs real_time_factor 1.0 (a driver's clock is real time), got {real_time_factor:g}"
    return None


@dataclass(frozen=True)
class StepDraw:
    """What the emulation decides for one step: the sensor topics it drops, and the joint_states
    stamp offset (ns, after the IMU's)."""

    dropped: frozenset[str]
    joint_offset_ns: int


NOTHING = StepDraw(frozenset(), 0)


class SensorDraws:
    """The seeded per-step draws of an :class:`Emulation`; :meth:`reset` starts them over."""

    def __init__(self, emulation: Emulation, seed: int) -> None:
        self.emulation, self.seed = emulation, int(seed)
        self.reset()

    def reset(self) -> None:
        self._rngs = [np.random.default_rng([STREAM_TAG, self.seed, _stream(i)]) for i in range(len(SENSOR_TOPICS))]
        self._offset_rng = np.random.default_rng([STREAM_TAG, self.seed, _OFFSET_STREAM])

    def next(self) -> StepDraw:
        """The draw of the next step. A topic's drops depend only on the seed and the step count,
        not on the other topics nor on the offsets."""
        e = self.emulation
        if e.drop_rate > 0.0:
            dropped = frozenset(t for t, rng in zip(SENSOR_TOPICS, self._rngs) if rng.random() < e.drop_rate)
        else:
            dropped = frozenset()
        lo, hi = e.joint_stamp_offset_min, e.joint_stamp_offset_max
        offset = self._offset_rng.uniform(lo, hi) if hi > lo else lo
        if not dropped and offset == 0.0:
            return NOTHING
        return StepDraw(dropped, round(offset * 1e9))
