"""What a launcher starts, and with which parameters: ``huhr run`` and ``huhr.launch.xml`` alike.

The nodes come from huhr_core.graph; this module adds, per node, the parameters a launcher sets
on it, as literal values or as launch arguments (:class:`Arg`). ``huhr run`` resolves them with
its own values (``driver`` sim, ``use_sim_time`` true); huhr_bringup.launch_xml writes the same
table as ``huhr_bringup/launch/huhr.launch.xml``, and tests/test_launch.py holds the two equal.

Drivers:
    ``sim``   the MuJoCo bridge stands in for the robot and steps in lockstep with the controllers
              (their inputs are exactly stamped and always come: a long ``join_timeout``);
    ``none``  the controllers only, for a real driver that publishes the sensor topics and takes
              hip_efforts and thrust (docs/wiring-a-driver.md); the nodes' own join_timeout holds.

Pure data: no ROS import.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from huhr_core.graph import BRIDGE, CONTROLLERS, RECORDER_MODULE, NodeSpec

DRIVERS: tuple[str, ...] = ("sim", "none")
"""The values of the ``driver`` argument (module docstring)."""

JOIN_TIMEOUT_S = 30.0
"""The controllers' join_timeout in lockstep (driver sim, ``huhr replay``): every exactly stamped
input does come, however loaded the machine; the node's default of 1 s would drop a step whose
input is late."""
DIAGNOSTICS_PERIOD_S = 0.2
"""The diagnostics period a launcher gives the nodes: ``huhr run`` waits on their /diagnostics to start."""


@dataclass(frozen=True)
class Arg:
    """A launch argument: its name, default (launch substitution text) and meaning."""

    name: str
    default: str
    description: str
    choices: tuple[str, ...] = ()


ARGUMENTS: tuple[Arg, ...] = (
    Arg("namespace", "huhr", "the robot's namespace: every HUHR topic, node and service lives under it"),
    Arg("driver", "sim", "sim: the MuJoCo bridge stands in for the robot; none: the controllers only, for a real driver",
        DRIVERS),
    Arg("params_file", "$(find-pkg-share huhr_bringup)/config/huhr.params.yaml",
        "the robot parameter file (ROS 2 params-file format): given to every node, and read by each as its parameters"),
    Arg("driver_params", "$(var params_file)",
        "a ROS params file the controllers read after params_file: a real driver's mapping and sensor QoS"),
    Arg("scenario", "paper", "scenario name (paper, slope45, ...) or file: the planes the robot walks on"),
    Arg("use_sim_time", "$(equals $(var driver) sim)",
        "use /clock: true with the bridge, which publishes it; a real driver's clock is usually the system clock"),
    Arg("record", "true", "record every topic of the namespace to an MCAP bag (huhr_bag's recorder)"),
    Arg("bag", "", "the bag directory; empty: huhr_YYYY_MM_DD-HH_MM_SS in the working directory"),
)
"""The launch arguments, in order."""


@dataclass(frozen=True)
class Param:
    """A parameter a launcher sets: a literal value or an :class:`Arg`'s value (``value`` is that
    Arg's name and ``from_arg`` true); ``drivers`` limits it to those drivers."""

    name: str
    value: Any
    from_arg: bool = False
    drivers: tuple[str, ...] = DRIVERS


def _arg(name: str, **kw: Any) -> Param:
    return Param(name, name, from_arg=True, **kw)


@dataclass(frozen=True)
class Launched:
    """A node a launcher starts: its graph entry, parameters, whether it takes the ``driver_params``
    argument as a ROS params file (``--params-file``, before its parameters: the robot keys, a driver
    mapping, any section for its node), the drivers it runs with and the boolean argument that must
    hold (else always)."""

    node: NodeSpec
    parameters: tuple[Param, ...]
    params_from_file: bool = False
    drivers: tuple[str, ...] = DRIVERS
    condition: str = ""


_CONTROLLER_PARAMETERS = (
    _arg("params_file"), _arg("scenario"), _arg("use_sim_time"),
    Param("join_timeout", JOIN_TIMEOUT_S, drivers=("sim",)),
    Param("diagnostics_period", DIAGNOSTICS_PERIOD_S),
)

RECORDER = NodeSpec("recorder", RECORDER_MODULE, "huhr_bag", "recorder", inputs=(), outputs=())
"""The recorder, as a node a launcher starts (it subscribes to every topic of the namespace, and
writes the 3-D scene of the run: huhr_bag.scene)."""

STACK: tuple[Launched, ...] = (
    Launched(BRIDGE, (_arg("params_file"), _arg("scenario"), Param("mode", "lockstep")), drivers=("sim",)),
    *(Launched(node, _CONTROLLER_PARAMETERS, params_from_file=True) for node in CONTROLLERS),
    Launched(RECORDER, (Param("output", "bag", from_arg=True), Param("scene", True), _arg("params_file"), _arg("scenario"),
                        _arg("use_sim_time")), condition="record"),
)
"""Everything a launcher starts, in start order."""


def launched(module: str) -> Launched:
    """The entry of STACK whose node runs ``module``; KeyError names the known ones."""
    for entry in STACK:
        if entry.node.module == module:
            return entry
    raise KeyError(f"no launched node runs {module!r} (known: {', '.join(e.node.module for e in STACK)})")


def parameters(entry: Launched, driver: str, args: Mapping[str, Any]) -> dict[str, Any]:
    """The parameters of ``entry`` with ``driver``, the arguments taking their values from ``args``
    (KeyError names an argument missing there)."""
    if driver not in DRIVERS:
        raise ValueError(f"driver must be one of {', '.join(DRIVERS)}, got {driver!r}")
    out: dict[str, Any] = {}
    for p in entry.parameters:
        if driver not in p.drivers:
            continue
        if p.from_arg and p.value not in args:
            raise KeyError(f"launch argument {p.value!r} has no value (parameter {p.name} of {entry.node.name})")
        out[p.name] = args[p.value] if p.from_arg else p.value
    return out
