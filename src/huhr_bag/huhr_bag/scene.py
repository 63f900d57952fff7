"""The 3-D scene of a run bag: /tf, /tf_static, /robot_description and markers, derived from what it records.

Foxglove's 3-D panel and RViz draw a robot from its URDF (``/robot_description``) posed by TF. A
HUHR bag records the sensors, the commands and, in simulation, the ground truth; ``Scene`` turns
those into the standard topics, as robot_state_publisher and a localisation would publish them:

| topic | type | from |
| --- | --- | --- |
| ``/robot_description`` | std_msgs/String (transient local) | the URDF of the parameter file (huhr_description) |
| ``/tf_static`` | tf2_msgs/TFMessage (transient local) | base_link -> imu, range_sensor, depth_sensor, thruster_1..8 |
| ``/tf`` | tf2_msgs/TFMessage | world -> base_link: ``sim/ground_truth`` (or ``odom``); base_link -> leg_i: ``joint_states`` |
| ``<ns>/planes`` | visualization_msgs/MarkerArray (transient local) | the scenario's planes, in world |
| ``<ns>/thrust_markers`` | visualization_msgs/MarkerArray | one arrow per thruster along its frame's z, THRUST_SCALE m per N |

The recorder writes them as it records (huhr_bag.recorder, parameter ``scene``) and ``huhr bag add-tf``
adds them to a bag recorded without (huhr_bag.scene_cmd). They are serialised here with rosbags'
Jazzy type store, not published: tf2_msgs has no wheel on PyPI, so no rclpy node here can publish
it, and writing the bag's own derived topics makes the same bag on every install. Each derived
message carries the stamp of the message it comes from and is written at that message's log time.

World -> base_link: the sim ground truth when the bag has it, else the first Odometry topic named
``odom`` (a driver's), never both (base_link has one parent). Pure: no ROS import.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_typestore

from huhr_core.params import Params
from huhr_core.scenario import Scenario
from huhr_core.terrain import plane_box
from huhr_description.model import BASE_LINK, hip_joints, sensor_frames
from huhr_description.urdf import build_urdf

TF, TF_STATIC, DESCRIPTION = "/tf", "/tf_static", "/robot_description"
PLANES, THRUST_MARKERS = "planes", "thrust_markers"
"""Derived topics in the robot's namespace."""
TYPES = {TF: "tf2_msgs/msg/TFMessage", TF_STATIC: "tf2_msgs/msg/TFMessage", DESCRIPTION: "std_msgs/msg/String",
         PLANES: "visualization_msgs/msg/MarkerArray", THRUST_MARKERS: "visualization_msgs/msg/MarkerArray"}
LATCHED = frozenset({TF_STATIC, DESCRIPTION, PLANES})
"""Published once, transient local, as robot_state_publisher offers /tf_static and /robot_description."""
GROUND_TRUTH, ODOM, JOINT_STATES, THRUST = "sim/ground_truth", "odom", "joint_states", "thrust"
"""The recorded topics (in the namespace) the scene comes from."""
WORLD = "world"
THRUST_SCALE = 0.01
"""Arrow length per newton of thrust (m/N): 0.4 m at a 40 N limit."""


def _qos(latched: bool) -> list[dict[str, Any]]:
    """The offered QoS of a derived topic, as rosbag2 writes it (reliable; transient local when latched)."""
    zero = {"sec": 0, "nsec": 0}
    return [{
        "history": "keep_last", "depth": 1 if latched else 100, "reliability": "reliable",
        "durability": "transient_local" if latched else "volatile", "deadline": zero,
        "lifespan": zero, "liveliness": "automatic", "liveliness_lease_duration": zero,
        "avoid_ros_namespace_conventions": False,
    }]


@dataclass(frozen=True)
class Derived:
    """One derived message: its topic (absolute), CDR bytes and stamp (ns)."""

    topic: str
    data: bytes
    stamp_ns: int


def _quat_axis(axis: Sequence[float], angle: float) -> tuple[float, float, float, float]:
    s = math.sin(0.5 * angle)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(0.5 * angle))


class Scene:
    """The scene topics of one robot (module docstring). ``namespace``: the robot's (``/huhr``);
    ``scenario``: for the plane markers (None: none); ``store``: a rosbags type store to share (default:
    a Jazzy one of its own), where the thrust markers find huhr_msgs once it is registered."""

    def __init__(self, params: Params, scenario: Scenario | None, namespace: str, store: Any = None) -> None:
        self.store = store if store is not None else get_typestore(Stores.ROS2_JAZZY)
        self.params, self.scenario = params, scenario
        self.ns = "/" + namespace.strip("/")
        self.joints = {j.name: j for j in hip_joints(params)}
        self.frames = sensor_frames(params)
        self.pose_source: str | None = None
        """The topic world -> base_link comes from, once one is seen."""
        self._leg_templates: dict[str, Any] = {}
        self._arrows: Any = None
        self._push, self._pull = self._color(0.1, 0.4, 0.9), self._color(0.9, 0.2, 0.1)
        """Arrow colours: positive thrust (along the thruster's z) and negative."""

    # -- topics
    def topic(self, name: str) -> str:
        """The absolute name of a derived or source topic."""
        return name if name.startswith("/") else f"{self.ns}/{name}"

    def topics(self) -> list[tuple[str, str, str, list[dict[str, Any]]]]:
        """(topic, type, ros2msg definition, offered QoS) of each derived topic."""
        out = []
        for name, typename in TYPES.items():
            text, _ = self.store.generate_msgdef(typename, ros_version=2)
            out.append((self.topic(name), typename, text, _qos(name in LATCHED)))
        return out

    def sources(self) -> dict[str, str]:
        """The recorded topics the scene reads: absolute name -> type."""
        return {self.topic(GROUND_TRUTH): "nav_msgs/msg/Odometry", self.topic(ODOM): "nav_msgs/msg/Odometry",
                self.topic(JOINT_STATES): "sensor_msgs/msg/JointState", self.topic(THRUST): "huhr_msgs/msg/ThrusterCommand"}

    # -- messages
    def _new(self, typename: str, **fields: Any) -> Any:
        """A message of ``typename`` with every field not given at its zero value."""
        cls = self.store.types[typename]
        values = {}
        for name, desc in self.store.fielddefs[typename][1]:
            values[name] = fields[name] if name in fields else self._zero(desc)
        return cls(**values)

    def _zero(self, desc: Any) -> Any:
        kind, rest = desc
        if kind == Nodetype.NAME:
            return self._new(rest)
        if kind == Nodetype.BASE:
            base = rest[0]
            return "" if base in ("string", "wstring") else (False if base == "bool" else 0)
        sub, count = rest
        if sub[0] == Nodetype.BASE and sub[1][0] not in ("string", "wstring"):
            return np.zeros(count if kind == Nodetype.ARRAY else 0, dtype=_dtype(sub[1][0]))
        return [self._zero(sub) for _ in range(count if kind == Nodetype.ARRAY else 0)]

    def _header(self, stamp_ns: int, frame_id: str) -> Any:
        stamp = self._new("builtin_interfaces/msg/Time", sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000)
        return self._new("std_msgs/msg/Header", stamp=stamp, frame_id=frame_id)

    def _transform(self, stamp_ns: int, parent: str, child: str, xyz: Iterable[float], quat_xyzw: Iterable[float]) -> Any:
        x, y, z = (float(v) for v in xyz)
        qx, qy, qz, qw = (float(v) for v in quat_xyzw)
        transform = self._new(
            "geometry_msgs/msg/Transform",
            translation=self._new("geometry_msgs/msg/Vector3", x=x, y=y, z=z),
            rotation=self._new("geometry_msgs/msg/Quaternion", x=qx, y=qy, z=qz, w=qw),
        )
        return self._new("geometry_msgs/msg/TransformStamped", header=self._header(stamp_ns, parent), child_frame_id=child,
                         transform=transform)

    def _out(self, name: str, msg: Any, stamp_ns: int) -> Derived:
        return Derived(self.topic(name), bytes(self.store.serialize_cdr(msg, TYPES[name])), stamp_ns)

    def static(self, stamp_ns: int) -> list[Derived]:
        """/robot_description, /tf_static and (with a scenario) the planes, stamped ``stamp_ns``."""
        out = [self._out(DESCRIPTION, self._new("std_msgs/msg/String", data=build_urdf(self.params)), stamp_ns)]
        tfs = [self._transform(stamp_ns, f.parent, f.name, f.xyz, f.quat_xyzw) for f in self.frames]
        out.append(self._out(TF_STATIC, self._new("tf2_msgs/msg/TFMessage", transforms=tfs), stamp_ns))
        if self.scenario is not None:
            out.append(self._out(PLANES, self._new("visualization_msgs/msg/MarkerArray", markers=self._planes(stamp_ns)), stamp_ns))
        return out

    def derive(self, topic: str, data: bytes) -> list[Derived]:
        """The derived messages of one recorded message (CDR) of ``topic``; [] for a topic the scene does not read."""
        if topic == self.topic(GROUND_TRUTH) or topic == self.topic(ODOM):
            if self.pose_source is None:
                self.pose_source = topic
            if topic != self.pose_source:
                return []
            return self._pose(self.store.deserialize_cdr(data, "nav_msgs/msg/Odometry"))
        if topic == self.topic(JOINT_STATES):
            return self._legs(self.store.deserialize_cdr(data, "sensor_msgs/msg/JointState"))
        if topic == self.topic(THRUST) and "huhr_msgs/msg/ThrusterCommand" in self.store.fielddefs:
            return self._thrust(self.store.deserialize_cdr(data, "huhr_msgs/msg/ThrusterCommand"))
        return []

    def register(self, types: dict[str, Any]) -> None:
        """Add message types (rosbags' ``get_types_from_msg``) the store lacks, e.g. huhr_msgs for the thrust markers."""
        new = {k: v for k, v in types.items() if k not in self.store.fielddefs}
        if new:
            self.store.register(new)

    # -- the pieces: each per-message topic fills a message built once (a template) and serialises it
    def _time(self, stamp_ns: int) -> Any:
        return self._new("builtin_interfaces/msg/Time", sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000)

    def _pose(self, odom: Any) -> list[Derived]:
        stamp = _stamp_ns(odom.header)
        p, q = odom.pose.pose.position, odom.pose.pose.orientation
        tf = self._transform(stamp, odom.header.frame_id or WORLD, odom.child_frame_id or BASE_LINK, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
        return [self._out(TF, self.store.types[TYPES[TF]](transforms=[tf]), stamp)]

    def _legs(self, js: Any) -> list[Derived]:
        if not self._leg_templates:
            self._leg_templates = {j.name: self._transform(0, j.parent, j.child, j.xyz, (0.0, 0.0, 0.0, 1.0)) for j in self.joints.values()}
        stamp = _stamp_ns(js.header)
        time = self._time(stamp)
        tfs = []
        for name, q in zip(js.name, np.asarray(js.position, dtype=float)):
            tf = self._leg_templates.get(name)
            if tf is not None and math.isfinite(q):
                r = tf.transform.rotation
                r.x, r.y, r.z, r.w = _quat_axis(self.joints[name].axis, float(q))
                tf.header.stamp = time
                tfs.append(tf)
        return [self._out(TF, self.store.types[TYPES[TF]](transforms=tfs), stamp)] if tfs else []

    def _marker(self, stamp_ns: int, frame_id: str, ns: str, marker_id: int, kind: int, **fields: Any) -> Any:
        return self._new("visualization_msgs/msg/Marker", header=self._header(stamp_ns, frame_id), ns=ns, id=marker_id, type=kind,
                         action=0, frame_locked=True, **fields)

    def _color(self, r: float, g: float, b: float, a: float = 1.0) -> Any:
        return self._new("std_msgs/msg/ColorRGBA", r=r, g=g, b=b, a=a)

    def _point(self, x: float, y: float, z: float) -> Any:
        return self._new("geometry_msgs/msg/Point", x=float(x), y=float(y), z=float(z))

    def _thrust_template(self) -> Any:
        """The MarkerArray of the thrust arrows: one ARROW per thruster, from points[0] to points[1] along its z."""
        thrusters = [f for f in self.frames if f.name.startswith("thruster_")]
        markers = [self._marker(
            0, frame.name, "thrust", j + 1, 0,
            pose=self._new("geometry_msgs/msg/Pose", orientation=self._new("geometry_msgs/msg/Quaternion", w=1.0)),
            scale=self._new("geometry_msgs/msg/Vector3", x=0.01, y=0.02, z=0.02), color=self._push,
            points=[self._point(0.0, 0.0, 0.0), self._point(0.0, 0.0, 0.0)],
        ) for j, frame in enumerate(thrusters)]
        return self._new("visualization_msgs/msg/MarkerArray", markers=markers)

    def _thrust(self, cmd: Any) -> list[Derived]:
        if self._arrows is None:
            self._arrows = self._thrust_template()
        stamp = _stamp_ns(cmd.header)
        time = self._time(stamp)
        for marker, t in zip(self._arrows.markers, np.asarray(cmd.thrust, dtype=float)):
            length = float(t) * THRUST_SCALE if math.isfinite(t) else 0.0
            marker.header.stamp = time
            marker.points[1].z = length
            marker.color = self._push if length >= 0 else self._pull
        return [self._out(THRUST_MARKERS, self._arrows, stamp)]

    def _planes(self, stamp_ns: int) -> list[Any]:
        """One CUBE per plane: the box the simulator builds (huhr_core.terrain.plane_box), its top face the
        plane's finite surface."""
        sc = self.scenario
        assert sc is not None
        terrain = sc.terrain
        markers = []
        for k, pitch in enumerate(sc.pitches):
            centre, half = plane_box(terrain, k)
            # x along the plane up the slope, y along the edges: the travel axis turned, then pitched nose-up
            q = _quat_product(_quat_axis((0.0, 0.0, 1.0), terrain.turn), _quat_axis((0.0, 1.0, 0.0), -pitch))
            pose = self._new("geometry_msgs/msg/Pose", position=self._point(*centre.tolist()),
                             orientation=self._new("geometry_msgs/msg/Quaternion", x=q[0], y=q[1], z=q[2], w=q[3]))
            markers.append(self._marker(
                stamp_ns, WORLD, "planes", k, 1, pose=pose,  # CUBE
                scale=self._new("geometry_msgs/msg/Vector3", x=2 * half[0], y=2 * half[1], z=2 * half[2]),
                color=self._color(0.5, 0.6, 0.7, 0.8),
            ))
        return markers


def _quat_product(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    """The Hamilton product a b of two (x, y, z, w) quaternions: rotate by b, then by a."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def _stamp_ns(header: Any) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _dtype(base: str) -> Any:
    return {"bool": np.bool_, "byte": np.uint8, "char": np.uint8, "octet": np.uint8, "float32": np.float32, "float64": np.float64,
            "int8": np.int8, "uint8": np.uint8, "int16": np.int16, "uint16": np.uint16, "int32": np.int32, "uint32": np.uint32,
            "int64": np.int64, "uint64": np.uint64}[base]
