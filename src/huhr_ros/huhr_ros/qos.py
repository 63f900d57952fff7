"""QoS profiles of the HUHR topics.

Everything is reliable, volatile, keep last 10: the profile of the sim bridge's topics (and of
``ros2 topic pub``'s default), so every publisher and subscription of the graph is compatible.
Reliable matters in lockstep: the bridge steps only after the commands of a step arrive.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

DEPTH = 10


def _reliable(depth: int = DEPTH) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
    )


CONTROL = _reliable()
"""Sensors (imu, joint_states, wall_distance) and the controller topics (gait_mode, cpg_state,
hip_targets, hip_efforts, thrust)."""

OPERATOR = _reliable()
"""Operator input (desired_yaw). Volatile so that any publisher matches (a transient-local
subscription would not match a volatile publisher)."""

DIAGNOSTICS = _reliable()
"""/diagnostics."""
