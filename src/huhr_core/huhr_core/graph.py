"""The HUHR node graph, declared once: the nodes, the topics each takes and publishes, their types.

``huhr run`` (the processes it starts and the subscriptions it waits for), the run-bag reader
(which topics are sensors, operator commands and controller outputs), both replays and the
benchmarks derive their lists from here. Topic names are relative to the robot's namespace
(``/clock`` and ``/diagnostics`` are global). docs/architecture.md draws the graph; the node/topic
table of the README lists it.

Pure data: no ROS import, so every layer may use it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class NodeSpec:
    """One node of the graph."""

    name: str
    """Node name (and the key of its diagnostics, ``<namespace>/<name>``)."""
    module: str
    """The Python module whose ``main`` runs it (``python -m MODULE``)."""
    package: str
    """The ROS package that installs it..."""
    executable: str
    """... as this executable (``ros2 run PACKAGE EXECUTABLE``)."""
    inputs: tuple[str, ...]
    """Stepped topics it needs a publisher on before a run starts (its watchdog topics included)."""
    outputs: tuple[str, ...]
    """Topics it publishes each step, in the order it publishes them."""
    operator: tuple[str, ...] = ()
    """Unstamped operator topics it subscribes to (they may have no publisher)."""
    optional: tuple[str, ...] = ()
    """Stepped topics it also subscribes to when a driver publishes them: not waited for before a
    run, not joined, not watched; a driver without them runs everything that does not need them."""


TOPIC_TYPES: dict[str, str] = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "imu": "sensor_msgs/msg/Imu",
    "joint_states": "sensor_msgs/msg/JointState",
    "wall_distance": "sensor_msgs/msg/Range",
    "depth": "sensor_msgs/msg/FluidPressure",
    "desired_yaw": "std_msgs/msg/Float64",
    "gait_mode": "huhr_msgs/msg/GaitMode",
    "cpg_state": "huhr_msgs/msg/CpgState",
    "hip_targets": "huhr_msgs/msg/HipTargets",
    "hip_efforts": "huhr_msgs/msg/HipEfforts",
    "thrust": "huhr_msgs/msg/ThrusterCommand",
    "sim/ground_truth": "nav_msgs/msg/Odometry",
    "sim/leg_contacts": "huhr_msgs/msg/LegContacts",
    "disturbance": "geometry_msgs/msg/WrenchStamped",
}
"""Each topic's message type (``pkg/msg/Name``)."""

SENSORS: tuple[str, ...] = ("imu", "joint_states", "wall_distance", "depth")
"""The sensor topics of the driver contract, in the order the bridge publishes them each step
(huhr_sim_bridge.bridge_node); the replays send them so. ``depth`` is the absolute pressure of the
depth sensor (Pa, huhr_core.depth), an optional input of the allocator (for swimming)."""
OPERATOR: tuple[str, ...] = ("desired_yaw",)
"""Unstamped operator topics, sent between steps."""
SIM_TRUTH: tuple[str, ...] = ("sim/ground_truth", "sim/leg_contacts")
"""The simulator's ground truth, for evaluation only: no controller subscribes to it."""

CONTROLLERS: tuple[NodeSpec, ...] = (
    NodeSpec("mode_switcher", "huhr_cpg.mode_switcher_node", "huhr_cpg", "mode_switcher_node",
             inputs=("imu", "wall_distance"), outputs=("gait_mode",)),
    NodeSpec("cpg", "huhr_cpg.cpg_node", "huhr_cpg", "cpg_node",
             inputs=("imu", "gait_mode", "joint_states", "thrust"), outputs=("hip_targets", "cpg_state"),
             operator=("desired_yaw",)),
    NodeSpec("hip_pd", "huhr_cpg.hip_pd_node", "huhr_cpg", "hip_pd_node",
             inputs=("joint_states", "hip_targets"), outputs=("hip_efforts",)),
    NodeSpec("allocator", "huhr_allocator.allocator_node", "huhr_allocator", "allocator_node",
             inputs=("imu", "joint_states", "gait_mode", "cpg_state", "hip_efforts"), outputs=("thrust",),
             optional=("depth", "wall_distance")),
)
"""The four controller nodes, in the order a step flows through them. The cpg takes joint_states
and thrust for its watchdog only; the allocator joins ``depth`` while it has a publisher, and
``wall_distance`` too in a scenario that swims (huhr_core.swim)."""
BRIDGE = NodeSpec("bridge", "huhr_sim_bridge.bridge_node", "huhr_sim_bridge", "bridge_node",
                  inputs=("hip_efforts", "thrust"), outputs=("/clock", *SENSORS, *SIM_TRUTH))
"""The simulator bridge, the stand-in for the robot's driver."""
RECORDER_MODULE = "huhr_bag.recorder"
"""The recorder's module (it records every topic of the namespace)."""

CONTROLLER_OUTPUTS: tuple[str, ...] = tuple(t for t in TOPIC_TYPES if any(t in node.outputs for node in CONTROLLERS))
"""What the controller nodes publish, in the order of TOPIC_TYPES."""


def controller(name: str) -> NodeSpec:
    """The controller node called ``name``; KeyError names the known ones."""
    for node in CONTROLLERS:
        if node.name == name:
            return node
    raise KeyError(f"no controller node {name!r} (known: {', '.join(n.name for n in CONTROLLERS)})")


def controller_inputs() -> dict[str, tuple[str, ...]]:
    """Node name -> the stepped topics it waits for."""
    return {node.name: node.inputs for node in CONTROLLERS}


def controller_outputs() -> dict[str, tuple[str, ...]]:
    """Node name -> what it publishes each step, in its order."""
    return {node.name: node.outputs for node in CONTROLLERS}


def optional_inputs() -> dict[str, tuple[str, ...]]:
    """Node name -> the stepped topics it takes when they are there (never waited for)."""
    return {node.name: node.optional for node in CONTROLLERS}


def consumers(topic: str, with_bridge: bool = True) -> int:
    """How many nodes of the graph (the controllers, and the bridge unless ``with_bridge`` is
    false) subscribe to ``topic`` as an input."""
    nodes = (*CONTROLLERS, BRIDGE) if with_bridge else CONTROLLERS
    return sum(topic in node.inputs for node in nodes)


def topic_type(topic: str) -> str:
    """The message type of ``topic``; KeyError names it."""
    try:
        return TOPIC_TYPES[topic]
    except KeyError:
        raise KeyError(f"topic {topic!r} is not part of the HUHR graph") from None
