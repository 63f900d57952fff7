"""Test helpers: controller nodes as processes, and a graph in the test process that feeds them.

Used by the node tests of huhr_cpg and huhr_allocator and by the system tests. Every process
runs in the test run's ROS domain (``make test`` picks a random ROS_DOMAIN_ID) with
loopback-only discovery, each test in its own namespace.
"""

from __future__ import annotations

import os
import random
import uuid
from collections.abc import Iterable
from typing import Any

from huhr_core.params import load_params
from huhr_ros.processes import DiagnosticsWatch, Graph, NodeProcess

PERIOD_NS = round(load_params().control.period * 1e9)
"""ns: the parameter file's control.period, the step of every test stack."""

__all__ = ["DiagnosticsWatch", "Graph", "NodeProcess", "older_cpu_env", "other_cpu_env", "ros_test_env", "unique_namespace"]


def ros_test_env() -> dict[str, str]:
    """This process's environment with a ROS domain and loopback-only discovery (set here too)."""
    os.environ["ROS_DOMAIN_ID"] = os.environ.get("ROS_DOMAIN_ID") or str(random.randint(1, 100))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return dict(os.environ)


OPENBLAS_OLDER = {"X86_V4": "Haswell", "AVX512F": "Haswell", "X86_V3": "Sandybridge", "AVX2": "Sandybridge",
                  "X86_V2": "Nehalem", "ASIMD": "ARMV8", "NEON": "ARMV8"}
"""numpy's highest CPU feature here -> an OpenBLAS core type one generation below it."""
OPENBLAS_NATIVE = (("AVX512F", "SkylakeX"), ("AVX2", "Haswell"), ("AVX", "Sandybridge"), ("SSE42", "Nehalem"))
"""CPU feature -> the OpenBLAS core type of that generation, the highest first."""


def older_cpu_env(base: dict[str, str] | None = None) -> dict[str, str]:
    """``base`` (default: :func:`ros_test_env`) with numpy and OpenBLAS steered to an older CPU
    than this one, whatever this one is (shared/notes/portability.md): every SIMD target that
    numpy dispatches to at run time is disabled (``NPY_DISABLE_CPU_FEATURES``), so numpy runs on
    its compiled baseline, and OpenBLAS takes the kernels of the generation below the highest
    feature found (``OPENBLAS_CORETYPE``). A process run with it computes the last bits as an
    older machine would; disabling a feature the CPU lacks does nothing."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    env = dict(ros_test_env() if base is None else base)
    dispatched = [f for f in __cpu_dispatch__ if __cpu_features__.get(f)]
    if dispatched:
        env["NPY_DISABLE_CPU_FEATURES"] = " ".join(dispatched)
    for feature, core in OPENBLAS_OLDER.items():
        if __cpu_features__.get(feature):
            env["OPENBLAS_CORETYPE"] = core
            break
    return env


_ACTIVE_TARGETS = ("from numpy._core._multiarray_umath import __cpu_dispatch__ as d, __cpu_features__ as f; "
                   "print(' '.join(x for x in d if f.get(x)))")


def other_cpu_env(base: dict[str, str] | None = None) -> dict[str, str] | None:
    """An environment whose processes compute with another set of CPU features than this one:
    :func:`older_cpu_env` when numpy dispatches to SIMD targets here; when this process runs on
    numpy's baseline only because ``NPY_DISABLE_CPU_FEATURES`` says so (an emulated older CPU),
    the same environment without that variable and with OpenBLAS on this CPU's own kernels, i.e.
    the machine's own features (on an AVX2 machine the last bits of the controller come from
    OpenBLAS's Haswell against Sandybridge kernels, not from numpy's loops). None when the
    CPU offers numpy nothing beyond its baseline (there is no other feature set to run under)."""
    import subprocess
    import sys

    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    env = dict(ros_test_env() if base is None else base)
    if any(__cpu_features__.get(f) for f in __cpu_dispatch__):
        return older_cpu_env(env)
    if "NPY_DISABLE_CPU_FEATURES" not in env:
        return None
    native = {k: v for k, v in env.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    core = next((c for f, c in OPENBLAS_NATIVE if __cpu_features__.get(f)), None)
    if core is not None:  # OpenBLAS's kernels change the last bits too: those of this CPU
        native["OPENBLAS_CORETYPE"] = core
    found = subprocess.run([sys.executable, "-c", _ACTIVE_TARGETS], env=native, capture_output=True, text=True, timeout=60)
    return native if found.returncode == 0 and found.stdout.strip() else None


def unique_namespace(tag: str) -> str:
    return f"/huhr_test_{tag}_{uuid.uuid4().hex[:8]}"


# --- message builders (the inputs a driver or an upstream node would send) ---

def imu_msg(q_xyzw: Any, stamp_ns: int, angular_velocity: Any = (0.0, 0.0, 0.0)) -> Any:
    from sensor_msgs.msg import Imu

    from huhr_ros.msgs import time_from_ns

    msg = Imu()
    msg.header.stamp = time_from_ns(stamp_ns)
    msg.header.frame_id = "base_link"
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = (float(v) for v in q_xyzw)
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = (float(v) for v in angular_velocity)
    return msg


def range_msg(distance: float, stamp_ns: int, max_range: float = 5.0) -> Any:
    from sensor_msgs.msg import Range

    from huhr_ros.msgs import time_from_ns

    msg = Range()
    msg.header.stamp = time_from_ns(stamp_ns)
    msg.header.frame_id = "range_sensor"
    msg.radiation_type = Range.ULTRASOUND
    msg.min_range, msg.max_range, msg.range = 0.02, float(max_range), float(distance)
    return msg


def joint_state_msg(q: Any, dq: Any, stamp_ns: int, names: Iterable[str] | None = None) -> Any:
    from sensor_msgs.msg import JointState

    from huhr_ros.msgs import JOINT_NAMES, time_from_ns

    msg = JointState()
    msg.header.stamp = time_from_ns(stamp_ns)
    msg.name = list(names or JOINT_NAMES)
    msg.position = [float(v) for v in q]
    msg.velocity = [float(v) for v in dq]
    return msg


def stamped(msg: Any, stamp_ns: int) -> Any:
    from huhr_ros.msgs import time_from_ns

    msg.header.stamp = time_from_ns(stamp_ns)
    return msg
