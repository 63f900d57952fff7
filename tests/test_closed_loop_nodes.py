"""The full multi-process stack over DDS: the sim bridge in lockstep and the four controller
nodes (mode_switcher, cpg, hip_pd, allocator), each its own process, close the loop on a short
wall scenario. Asserted from ground truth (sim/ground_truth): the robot walks to the wall,
transitions and climbs it, and the run ends in bounded wall time with every step computed from
exactly stamped inputs.

The same controller in one process (huhr_core on HuhrSim, in the order of
huhr_eval.inprocess, with the bridge's stamps as time) gives the same trajectory to the last
bit: the nodes compute what huhr_core computes, and lockstep makes the run deterministic.

Needs the colcon environment (``make test`` sources it through tools/env.sh).
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from huhr_core.graph import CONTROLLERS
from huhr_ros.msgs import stamp_ns
from huhr_ros.testing import DiagnosticsWatch, Graph, NodeProcess, ros_test_env, unique_namespace

DURATION = 25.0
WALL_AT = 1.5
SCENARIO = f"""\
name: short_wall_nodes
planes:
  - {{pitch_deg: 0, mu: 0.6}}
  - {{pitch_deg: 90, distance: {WALL_AT}, mu: 0.6}}
start: {{yaw: -0.6}}
desired_yaw: 0.0
duration: {DURATION}
"""
NODES = {node.name: node.module for node in CONTROLLERS}
START_TIMEOUT = 60.0
LOCKSTEP_TIMEOUT = 120.0  # the bridge waits this long for the commands of step 0 while the nodes start
RUN_TIMEOUT = 300.0  # wall seconds for 25 s of sim (1250 lockstep steps through four nodes)


READY = {  # what each node must see of the graph (its /diagnostics) before the run starts
    "mode_switcher": {"publishers_imu": 1, "publishers_wall_distance": 1, "subscribers_gait_mode": 3},  # cpg, allocator, this test
    "cpg": {"publishers_imu": 1, "publishers_gait_mode": 1, "subscribers_cpg_state": 1, "subscribers_hip_targets": 1},
    "hip_pd": {"publishers_joint_states": 1, "publishers_hip_targets": 1, "subscribers_hip_efforts": 2},  # allocator, bridge
    "allocator": {"publishers_imu": 1, "publishers_joint_states": 1, "publishers_gait_mode": 1, "publishers_cpg_state": 1,
                  "publishers_hip_efforts": 1, "subscribers_thrust": 1},
}


def _ready(diags) -> bool:
    return all(diags[name].count(key) >= n for name, need in READY.items() for key, n in need.items())


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """Start the bridge, then the nodes; once every node sees all its peers (its /diagnostics),
    ``reset`` the bridge so that step 0 is published again, now to every subscriber (the first
    step 0 went out before the nodes existed), and run the scenario to its end."""
    from nav_msgs.msg import Odometry
    from std_srvs.srv import Trigger

    from huhr_msgs.msg import GaitMode

    env = ros_test_env()
    tmp = tmp_path_factory.mktemp("closed_loop_nodes")
    scenario = tmp / "short_wall.yaml"
    scenario.write_text(SCENARIO)
    ns = unique_namespace("loop")
    graph = Graph("closed_loop_test")
    truth: list[tuple[int, np.ndarray]] = []
    modes: list[tuple[int, int, int]] = []
    graph.collect(Odometry, f"{ns}/sim/ground_truth", fn=lambda m: truth.append(
        (stamp_ns(m.header.stamp), np.array([m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z]))))
    graph.collect(GaitMode, f"{ns}/gait_mode", fn=lambda m: modes.append((stamp_ns(m.header.stamp), m.mode, m.wall_index)))
    diags = {name: DiagnosticsWatch(graph, f"{ns}/{name}") for name in (*NODES, "sim_bridge")}
    bridge = NodeProcess("huhr_sim_bridge.bridge_node", tmp / "bridge.log", ns, {
        "scenario": str(scenario), "mode": "lockstep", "duration": DURATION, "lockstep_timeout": LOCKSTEP_TIMEOUT,
        "wait_for_controller": 0.0, "diagnostics_period": 0.5}, env)
    procs = [bridge]
    try:
        reset = graph.node.create_client(Trigger, f"{ns}/reset")
        up = graph.spin_until(lambda: (reset.service_is_ready() and graph.node.count_publishers(f"{ns}/imu") > 0) or not bridge.running(),
                              START_TIMEOUT)
        assert up and bridge.running(), bridge.output()
        nodes = {name: NodeProcess(module, tmp / f"{name}.log", ns,
                                   {"scenario": str(scenario), "diagnostics_period": 0.2, "use_sim_time": True}, env)
                 for name, module in NODES.items()}
        procs += nodes.values()
        ok = graph.spin_until(lambda: _ready(diags) or not all(p.running() for p in procs), START_TIMEOUT)
        assert ok and all(p.running() for p in procs), ({k: d.latest for k, d in diags.items()}, [p.output() for p in procs])
        graph.spin_for(1.0)  # the bridge's side of the discovery of the nodes' subscriptions
        truth.clear()
        modes.clear()
        t0 = time.monotonic()
        future = reset.call_async(Trigger.Request())
        assert graph.spin_until(future.done, 20.0) and future.result().success, bridge.output()
        done = graph.spin_until(lambda: not bridge.running(), RUN_TIMEOUT)
        wall = time.monotonic() - t0
        assert done, f"the run did not finish within {RUN_TIMEOUT} s\n{bridge.output()}"
        graph.spin_for(1.5)  # the last messages and diagnostics reports
        codes = {name: p.stop() for name, p in nodes.items()}
        yield {
            "truth": truth, "modes": modes, "wall": wall, "bridge_rc": bridge.proc.returncode, "codes": codes,
            "diag": {k: dict(v.latest) for k, v in diags.items()}, "logs": {k: p.output() for k, p in nodes.items()},
            "bridge_log": bridge.output(), "scenario": str(scenario),
        }
    finally:
        for p in procs:
            p.stop()
        graph.close()


def test_the_run_finishes_in_bounded_time(run) -> None:
    print(f"\nclosed loop over DDS: {DURATION:g} s of sim in {run['wall']:.1f} s wall "
          f"(real-time factor {DURATION / run['wall']:.2f})")
    for name in NODES:
        d = run["diag"][name]
        print(f"  {name}: {d.get('steps')} steps, step callback p50 {float(d.get('compute_p50_us', 'nan')):.0f} us, "
              f"p99 {float(d.get('compute_p99_us', 'nan')):.0f} us; thread CPU p50 {float(d.get('cpu_p50_us', 'nan')):.0f} us, "
              f"p99 {float(d.get('cpu_p99_us', 'nan')):.0f} us")
    print("  bridge:", run["bridge_log"].strip().splitlines()[-1])
    assert run["bridge_rc"] == 0, run["bridge_log"]
    assert all(code == 0 for code in run["codes"].values()), run["codes"]
    stamps = [s for s, _ in run["truth"]]
    assert stamps[-1] == round(DURATION * 1e9)
    assert run["wall"] < RUN_TIMEOUT


def test_every_step_is_computed_from_exactly_stamped_inputs(run) -> None:
    from huhr_core.params import load_params

    steps = round(DURATION / load_params().control.period)
    bridge = run["diag"]["sim_bridge"]
    assert int(bridge["steps"]) == steps
    assert int(bridge["lockstep_timeouts"]) == 0, (run["bridge_log"], run["diag"], run["logs"])
    assert int(bridge["rejected_total"]) == 0
    for name in NODES:
        d = run["diag"][name]
        assert int(d["steps"]) >= steps, (name, d)  # the last step (t = duration) is computed too
        assert int(d["rejected_total"]) == 0 and int(d["steps_dropped"]) == 0, (name, d)
        assert int(d["joined_within_tolerance"]) == 0 and int(d["nonfinite_outputs"]) == 0, (name, d)


def test_the_robot_reaches_the_wall_and_climbs_it(run) -> None:
    pos = np.array([p for _, p in run["truth"]])
    modes = run["modes"]
    start = next(s for s, mode, _ in modes if mode == 1)
    on_wall = [s for s, mode, k in modes if mode == 0 and k == 1]
    assert on_wall and on_wall[0] > start  # c1, then c2 onto the wall
    assert pos[:, 0].max() > WALL_AT - 0.5  # walked to the wall
    assert np.all(pos[:, 0] < WALL_AT)  # never through it
    climbed = pos[-1, 2] - pos[0, 2]
    print(f"\ntransition at {start / 1e9:.2f} s, on the wall at {on_wall[0] / 1e9:.2f} s, climbed {climbed:.2f} m")
    assert climbed >= 0.3 and math.isfinite(climbed)


def test_the_stack_reproduces_the_in_process_loop_bit_for_bit_on_one_machine(run) -> None:
    from huhr_core.params import load_params
    from huhr_core.scenario import load_scenario
    from huhr_eval.inprocess import run as run_in_process

    pos = np.array([p for _, p in run["truth"]])[:-1]  # the in-process trace holds steps 0 .. N-1
    reference = run_in_process(load_params(), load_scenario(run["scenario"])).position
    assert pos.shape == reference.shape
    diff = np.abs(pos - reference).max(axis=1)
    first = np.flatnonzero(diff > 0)
    assert not first.size, f"the trajectories part at step {first[0]} (by {diff[first[0]]:g} m), by {diff.max():g} m at most"
