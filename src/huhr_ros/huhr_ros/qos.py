"""QoS profiles of the HUHR topics.

Every publisher is reliable, volatile, keep last :data:`WRITER_DEPTH` (the sim bridge's topics
too), so every publisher and subscription of the graph is compatible (``ros2 topic pub``'s
default, reliable volatile keep last 10, matches as well: the depth is not part of matching).
Reliable matters in lockstep: the bridge steps only after the commands of a step arrive.

**Writers keep 1,000 samples.** A reliable writer holds its last N samples for the readers that
have not acknowledged them; a reader that falls more than N behind loses the oldest, however
reliable. The controllers are paced by the lockstep, but the supervisor, the recorder and the
tests read every step without pacing it, and on a loaded machine they lag: at load 14, a test's
ground-truth reader lost 18 of 1,250 samples from a keep-last-10 writer. 1,000 samples are 20 s
of 20 ms steps, for a few hundred kB per writer.

**Subscriptions keep all** (:data:`INPUT`, :func:`keep_all`). A reader's keep-last history is
shared by every publisher of its topic: a second process that floods a topic pushes the real
samples out of it before the node takes them. Measured here: a busy keep-last-10 subscription to
which a stray publisher sends 2,000 messages after the driver's one gets the last 10, not the
driver's; a keep-all one gets all 2,001. In a ``huhr run`` under 1,000 garbage messages a second,
a node that falls behind loses real samples so, and the allocator drops steps. The
alternatives, and why not:

- a deeper keep-last queue only moves the threshold: a flood that outruns the node by more than
  the depth evicts real samples again;
- taking each input only from the publisher it has matched is not possible in rclpy Jazzy: the
  message info it hands a callback has no publisher GID (only the timestamps and sequence
  numbers), and the events executor every HUHR process spins fails on a callback that asks for
  message info at all. It would also need a rule for the moment a restarted upstream node (a new
  publisher) takes over while the dead one's endpoint lingers in the graph for its DDS lease.

Keep-all loses nothing and never reorders a publisher's samples; a reader that falls far behind
holds its backlog (the middleware's resource limits, then reliable flow control, bound it).
The history policy is not part of QoS matching, so keep-all subscriptions match every publisher
above. What keep-all alone does not give, huhr_ros.sync does: a rejected sample, whatever its
stamp, never takes the place of the real one, and of two valid samples for a step the first
stays. Who may publish at all is DDS Security's business (docs/jazzy-apt.md, "Isolation and DDS security").
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

DEPTH = 10
"""The history of the operator and diagnostics topics."""
WRITER_DEPTH = 1000
"""The history of every sensor, controller and evaluation publisher (module docstring)."""


def _reliable(depth: int = DEPTH) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
    )


def keep_all(profile: QoSProfile) -> QoSProfile:
    """``profile`` with keep-all history: the profile of a subscription (module docstring)."""
    return QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=profile.depth, reliability=profile.reliability,
                      durability=profile.durability)


CONTROL = _reliable(WRITER_DEPTH)
"""Publishers of the sensors (imu, joint_states, wall_distance), /clock, the evaluation topics
and the controller topics (gait_mode, cpg_state, hip_targets, hip_efforts, thrust)."""

INPUT = keep_all(CONTROL)
"""Subscriptions to those topics and to /clock: reliable, volatile, keep all."""

OPERATOR = _reliable()
"""Operator input (desired_yaw); subscribed with :func:`keep_all`. Volatile so that any
publisher matches (a transient-local subscription would not match a volatile publisher)."""

DIAGNOSTICS = _reliable()
"""/diagnostics."""
