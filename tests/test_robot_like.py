"""The stack as on a robot: the sim bridge stands in for a real driver, the four controller nodes
run on wall time, and a shortened ``paper`` (floor, then a vertical wall) still succeeds.

The bridge (huhr_sim_bridge.emulation) runs in realtime mode with no ``/clock``: it stamps every
sensor message with the system clock when it is taken, publishes the sensors best effort
(rclpy's sensor-data QoS), stamps and sends joint_states 2-8 ms after the IMU (a uniform draw
per step, seeded) and drops 1 % of the sensor messages, each topic on its own. The nodes take
the sensors best effort (``<input>_reliability``), run on wall time (``use_sim_time`` false, the
default) and join the IMU and the encoders within ``stamp_tolerance`` (10 ms): hip_pd and the
allocator join a joint_states-stamped input with an IMU-stamped one at every step.

Judged from ground truth (sim/ground_truth, evaluation only): the robot reaches the wall, goes
onto it and climbs it, never slides back down it by more than a bound, and never passes through it; and from
/diagnostics: the tolerance join carries the steps of hip_pd and the allocator, few steps are
lost to the drops, and no node saw an incompatible publisher.

Needs the colcon environment (``make test`` sources it through tools/env.sh).
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from huhr_core.graph import CONTROLLERS, SENSORS, controller_inputs, optional_inputs
from huhr_ros.msgs import stamp_ns
from huhr_ros.testing import DiagnosticsWatch, Graph, NodeProcess, ros_test_env, unique_namespace

DURATION = 14.0
WALL_AT = 0.55
SCENARIO = f"""\
name: paper_short_robot_like
planes:
  - {{pitch_deg: 0, mu: 0.6}}
  - {{pitch_deg: 90, distance: {WALL_AT}, mu: 0.6}}
start: {{yaw: -0.3}}
desired_yaw: 0.0
duration: {DURATION}
"""
NODES = {node.name: node.module for node in CONTROLLERS}
DRIVER = {  # the bridge as a real driver
    "mode": "realtime", "real_time_factor": 1.0, "publish_clock": False, "stamp_clock": "wall",
    "sensor_reliability": "best_effort", "joint_stamp_offset_min": 0.002, "joint_stamp_offset_max": 0.008,
    "drop_rate": 0.01, "seed": 1,
}
TOLERANCE_JOINS = ("hip_pd", "allocator")
"""The nodes that join an input stamped like joint_states with one stamped like the IMU, at every step."""
START_TIMEOUT = 60.0
STEADY_AFTER_S = 1.0
"""Wall seconds after the first thrust command: the start of the steady run (_steady)."""
RUN_TIMEOUT = 60.0  # wall seconds for the 14 s of realtime run and the bridge's start
CLIMB_MIN_M = 0.5  # up the wall by the end (in process on sim time, 12 s: 1.55 m; here 0.9-1.6 m, the transition later on a loaded machine)
BACKSLIDE_MAX_M = 0.1  # on the wall, never this far below the highest point reached so far (in process: 0; here 0-35 mm)

READY = {  # the node-to-node connections each node must see (its /diagnostics) before the driver starts
    "mode_switcher": {"subscribers_gait_mode": 3},  # cpg, allocator, this test
    "cpg": {"publishers_gait_mode": 1, "subscribers_cpg_state": 1, "subscribers_hip_targets": 1},
    "hip_pd": {"publishers_hip_targets": 1, "subscribers_hip_efforts": 1},
    "allocator": {"publishers_gait_mode": 1, "publishers_cpg_state": 1, "publishers_hip_efforts": 1},
}


def _steady(reports: list, start: float, end: float) -> dict[str, dict[str, int]]:
    """Each node's counters over the steady run: from its first report after ``start`` (the loop
    closed, every node's discovery of the driver done) to its last before ``end`` (the driver's
    last step; the safe outputs that follow are not counted)."""
    out = {}
    for name in NODES:
        mine = [(t, v) for t, n, v in reports if n == name]
        first = next(v for t, v in mine if t >= start)
        last = [v for t, v in mine if t < end][-1]
        out[name] = {k: int(last[k]) - int(first[k]) for k in ("steps", "joined_exact", "joined_within_tolerance", "steps_dropped")}
        out[name]["watchdog_trips"] = int(last.get("watchdog_trips", "0")) - int(first.get("watchdog_trips", "0"))
    return out


def _node_params(name: str, scenario: str) -> dict:
    inputs = controller_inputs()[name] + optional_inputs()[name]
    return {"scenario": scenario, "diagnostics_period": 0.2, "use_sim_time": False,
            **{f"{topic}_reliability": "best_effort" for topic in SENSORS if topic in inputs}}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """Start the nodes; once they see one another, start the driver (the bridge waits for their
    command publishers and sensor subscriptions), and run to the end of ``duration``."""
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry

    from huhr_msgs.msg import GaitMode, ThrusterCommand

    env = ros_test_env()
    tmp = tmp_path_factory.mktemp("robot_like")
    scenario = tmp / "paper_short.yaml"
    scenario.write_text(SCENARIO)
    ns = unique_namespace("robot")
    graph = Graph("robot_like_test")
    truth: list[tuple[int, np.ndarray]] = []
    modes: list[tuple[int, int, int]] = []
    last_truth = [0.0]  # arrival (monotonic) of the latest ground truth: the driver's last step
    graph.collect(Odometry, f"{ns}/sim/ground_truth", fn=lambda m: (last_truth.__setitem__(0, time.monotonic()), truth.append(
        (stamp_ns(m.header.stamp), np.array([m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z])))))
    graph.collect(GaitMode, f"{ns}/gait_mode", fn=lambda m: modes.append((stamp_ns(m.header.stamp), m.mode, m.wall_index)))
    diags = {name: DiagnosticsWatch(graph, f"{ns}/{name}") for name in (*NODES, "sim_bridge")}
    reports: list[tuple[float, str, dict[str, str]]] = []  # (arrival, monotonic; node; values) of every report
    graph.collect(DiagnosticArray, "/diagnostics", fn=lambda m: reports.extend(
        (time.monotonic(), st.name.rsplit("/", 1)[-1], {kv.key: kv.value for kv in st.values}) for st in m.status
        if st.name.startswith(f"{ns}/")))
    first_thrust: list[float] = []
    graph.collect(ThrusterCommand, f"{ns}/thrust", fn=lambda m: first_thrust or first_thrust.append(time.monotonic()))
    nodes = {name: NodeProcess(module, tmp / f"{name}.log", ns, _node_params(name, str(scenario)), env)
             for name, module in NODES.items()}
    procs = list(nodes.values())
    try:
        ok = graph.spin_until(lambda: all(diags[n].count(k) >= v for n, need in READY.items() for k, v in need.items())
                              or not all(p.running() for p in procs), START_TIMEOUT)
        assert ok and all(p.running() for p in procs), ({k: d.latest for k, d in diags.items()}, [p.output() for p in procs])
        wall_start = time.time_ns()
        bridge = NodeProcess("huhr_sim_bridge.bridge_node", tmp / "bridge.log", ns, {
            "scenario": str(scenario), "duration": DURATION, "wait_for_controller": 30.0, "diagnostics_period": 0.5, **DRIVER}, env)
        procs.append(bridge)
        done = graph.spin_until(lambda: not bridge.running(), RUN_TIMEOUT)
        assert done, f"the run did not finish within {RUN_TIMEOUT} s\n{bridge.output()}"
        graph.spin_for(1.0)  # the last messages and diagnostics reports
        wall_end = time.time_ns()
        codes = {name: p.stop() for name, p in nodes.items()}
        yield {
            "truth": truth, "modes": modes, "bridge_rc": bridge.proc.returncode, "codes": codes, "wall": (wall_start, wall_end),
            "diag": {k: dict(v.latest) for k, v in diags.items()}, "logs": {k: p.output() for k, p in nodes.items()},
            "bridge_log": bridge.output(), "steady": _steady(reports, first_thrust[0] + STEADY_AFTER_S, last_truth[0]),
        }
    finally:
        for p in procs:
            p.stop()
        graph.close()


def test_the_run_ends_cleanly_on_wall_time(run) -> None:
    assert run["bridge_rc"] == 0, run["bridge_log"]
    assert all(code == 0 for code in run["codes"].values()), (run["codes"], run["logs"])
    bridge = run["diag"]["sim_bridge"]
    assert float(bridge["sim_time"]) == DURATION and bridge["stamp_clock"] == "wall", bridge
    # robot time is the driver's clock: every stamp lies within the run's wall-clock span (the
    # nodes' safe outputs once the driver has stopped included)
    start, end = run["wall"]
    stamps = [s for s, _ in run["truth"]] + [s for s, _, _ in run["modes"]]
    assert stamps and all(start <= s <= end for s in stamps), (start, end, min(stamps), max(stamps))


def test_the_best_effort_driver_reaches_every_node(run) -> None:
    steps = int(run["diag"]["sim_bridge"]["steps"])
    for name in NODES:
        d = run["diag"][name]
        for topic in SENSORS:
            assert int(d.get(f"incompatible_qos_{topic}", "0")) == 0, (name, topic, d)
        # every step is computed but those the 1 % drops cost (a dropped sample costs a step or two
        # downstream); the count includes the safe outputs once the driver has stopped
        assert int(d["steps"]) >= 0.9 * steps, (name, d["steps"], steps, d)
        assert int(d["rejected_total"]) == 0 and int(d["nonfinite_outputs"]) == 0, (name, d)


def test_the_drops_happen_at_about_one_percent(run) -> None:
    bridge = run["diag"]["sim_bridge"]
    steps = int(bridge["steps"]) + 1
    drops = {topic: int(bridge[f"emulated_drops_{topic}"]) for topic in SENSORS}
    print(f"\nemulated drops in {steps} steps: {drops}; realtime overruns {bridge['realtime_overruns']}")
    assert sum(drops.values()) > 0
    assert all(n <= 0.04 * steps for n in drops.values()), drops  # 1 %: 6 in 600 steps; 24 is 7 sigma out


def test_the_tolerance_join_carries_the_jittered_encoders(run) -> None:
    """Counted over the steady run (_steady): from a second after the loop closed to the driver's exit."""
    bridge = run["diag"]["sim_bridge"]
    drops = sum(int(bridge[f"emulated_drops_{topic}"]) for topic in SENSORS)
    for name, d in run["steady"].items():
        print(f"  {name}: {d}")
    for name in TOLERANCE_JOINS:
        d = run["steady"][name]
        # joint_states is stamped 2-8 ms after the IMU at every step: never an exact join
        assert d["joined_within_tolerance"] >= 0.95 * d["steps"] and d["steps"] > 300, (name, d)
        assert d["joined_exact"] <= 0.01 * d["steps"], (name, d)
    for name, d in run["steady"].items():
        assert d["joined_exact"] + d["joined_within_tolerance"] >= 300, (name, d)
        # a dropped sample costs a step of each node downstream of it, at most two (2 drops a step).
        # (A node that falls 0.1 s behind on a loaded machine trips its downstream watchdogs for a
        # step or two: watchdog_trips, printed above, is not asserted.)
        assert d["steps_dropped"] <= 2 * drops + 2, (name, d, drops)


def test_the_wall_clock_watchdogs_fire_once_the_driver_stops(run) -> None:
    """No /clock: the watchdogs tick on wall time, and the silence after the driver's exit trips them."""
    for name in ("cpg", "allocator"):
        d = run["diag"][name]
        assert int(d["watchdog_trips"]) >= 1 and d["safe_state"] == "true", (name, d)


def test_the_robot_climbs_the_wall_without_slipping(run) -> None:
    from huhr_core.mode import CLIMB

    truth = sorted(run["truth"], key=lambda sp: sp[0])
    t = np.array([s for s, _ in truth])
    pos = np.array([p for _, p in truth])
    on_wall = [s for s, mode, k in run["modes"] if mode == CLIMB and k == 1]
    assert on_wall, "never on the wall"
    assert np.all(pos[:, 0] < WALL_AT), pos[:, 0].max()  # never through it
    after = t >= on_wall[0]
    z = pos[after, 2]
    climbed = z[-1] - z[0]
    backslide = float(np.max(np.maximum.accumulate(z) - z))
    print(f"\non the wall at {(on_wall[0] - t[0]) / 1e9:.2f} s, climbed {climbed:.2f} m, backslide {backslide * 1e3:.1f} mm")
    assert climbed >= CLIMB_MIN_M
    assert backslide <= BACKSLIDE_MAX_M
