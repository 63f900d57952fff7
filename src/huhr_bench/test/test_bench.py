"""``huhr bench --quick``: every figure of the table comes out, finite and positive, with its
ratios consistent, so the bench cannot rot. No figure is compared with a target: tests never
assert on time (the machine, not the code, sets those numbers).

Needs the colcon environment (``make test`` sources it through tools/env.sh).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
FIGURES = [
    "pingpong_one_way_p50_us", "pingpong_one_way_p99_us",
    "graph_floor_lockstep_rtf", "graph_floor_sensor_to_command_p50_us", "graph_floor_sensor_to_command_p99_us",
    "physics_rtf",
    "inprocess_rtf",
    "lockstep_rtf", "lockstep_recorded_rtf",
    *[f"realtime_sensor_to_{k}_{p}_us" for k in ("command", "hip_efforts", "thrust") for p in ("p50", "p99")],
    *[f"node_{n}_compute_{p}_us" for n in ("mode_switcher", "cpg", "hip_pd", "allocator") for p in ("p50", "p99")],
    *[f"node_{n}_cpu_p99_us" for n in ("mode_switcher", "cpg", "hip_pd", "allocator")],
    *[f"node_{n}_cpu_only_{p}_us" for n in ("mode_switcher", "cpg", "hip_pd", "allocator") for p in ("p50", "p99")],
    "recorder_cpu_share", "recorder_cpu_fraction_of_stack", "recorder_lossless_msg_per_s", "recorder_lossless_mb_per_s",
    "replay_speed", "replay_in_process_speed",
]
RATIOS = [
    "lockstep_rtf_vs_inprocess", "lockstep_recorded_rtf_vs_inprocess", "inprocess_rtf_vs_physics",
    "lockstep_rtf_vs_graph_floor", "realtime_sensor_to_command_p50_vs_graph_floor", "realtime_sensor_to_command_p99_vs_graph_floor",
    *[f"realtime_sensor_to_{k}_{p}_per_hop_vs_pingpong" for k in ("command", "hip_efforts", "thrust") for p in ("p50", "p99")],
]


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    env = {**os.environ, "HUHR_GOLDEN_DIR": str(ROOT / "bags" / "golden")}
    proc = subprocess.run([sys.executable, "-m", "huhr_bringup.cli", "bench", "--quick", "--out", str(out)],
                          capture_output=True, text=True, timeout=600, env=env, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    return out, json.loads((out / "bench.json").read_text()), (out / "bench.md").read_text()


def test_every_figure_is_finite_and_positive(bench) -> None:
    _, doc, _ = bench
    figures = doc["figures"]
    assert sorted(figures) == sorted(FIGURES)
    for key, f in figures.items():
        assert math.isfinite(f["value"]) and f["value"] > 0, (key, f)
        assert f["label"] and 1 <= f["item"] <= 8, (key, f)


def test_ratios_are_the_figures_over_their_floors(bench) -> None:
    _, doc, _ = bench
    figures, ratios = doc["figures"], doc["ratios"]
    assert sorted(ratios) == sorted(RATIOS)
    for key, r in ratios.items():
        expected = figures[r["of"]]["value"] / (r["per"] * figures[r["to"]]["value"])
        assert r["value"] == pytest.approx(expected, rel=1e-12), key
        assert math.isfinite(r["value"]) and r["value"] > 0, key
    assert ratios["realtime_sensor_to_thrust_p50_per_hop_vs_pingpong"]["per"] == 5
    assert ratios["realtime_sensor_to_hip_efforts_p50_per_hop_vs_pingpong"]["per"] == 4
    assert ratios["lockstep_rtf_vs_inprocess"]["to"] == "inprocess_rtf"
    assert ratios["lockstep_rtf_vs_graph_floor"]["to"] == "graph_floor_lockstep_rtf"


def test_the_null_graph_is_the_stacks_graph(bench) -> None:
    """The floor's graph (graph.json) is read off the four nodes: each one's joined inputs, its
    outputs in publish order, and its subscriptions with their QoS, /clock twice (the time source's
    best effort one and the watchdog's raw one), the cpg's watchdog-only inputs raw."""
    out, doc, _ = bench
    spec = json.loads((out / "graph_floor" / "graph.json").read_text())
    ns, nodes = spec["namespace"], spec["nodes"]
    rel = lambda topics: [t.removeprefix(ns + "/") for t in topics]  # noqa: E731
    assert {n: rel(v["join"]) for n, v in nodes.items()} == {
        "mode_switcher": ["imu", "wall_distance"], "cpg": ["imu", "gait_mode"], "hip_pd": ["joint_states", "hip_targets"],
        "allocator": ["imu", "joint_states", "gait_mode", "cpg_state", "hip_efforts", "depth"]}  # depth: optional, joined while published
    assert {n: rel(o["topic"] for o in v["outputs"]) for n, v in nodes.items()} == {
        "mode_switcher": ["gait_mode"], "cpg": ["hip_targets", "cpg_state"], "hip_pd": ["hip_efforts"], "allocator": ["thrust"]}
    from huhr_ros import qos

    def spec_of(profile):
        return {k: getattr(profile, k).name for k in ("history", "reliability", "durability")} | {"depth": profile.depth}

    inputs, operator = spec_of(qos.INPUT), spec_of(qos.keep_all(qos.OPERATOR))
    for name, node in nodes.items():
        clocks = sorted((s["raw"], s["qos"]["reliability"], s["qos"]["depth"]) for s in node["subs"] if s["topic"] == "/clock")
        assert clocks == [(False, "BEST_EFFORT", 1), (True, "RELIABLE", qos.INPUT.depth)], name  # rclpy's time source, the watchdog
        for s in node["subs"]:
            if s["topic"] != "/clock":
                want = operator if s["topic"].endswith("/desired_yaw") else inputs
                assert s["qos"] == want and want["history"] == "KEEP_ALL", (name, s)  # huhr_ros.qos: subscriptions keep all
    raw = {rel([s["topic"]])[0] for s in nodes["cpg"]["subs"] if s["raw"] and s["topic"] != "/clock"}
    assert raw == {"joint_states", "thrust"}
    detail = doc["details"]["graph_floor"]
    assert detail["subscriptions"] == {n: len(v["subs"]) for n, v in nodes.items()}
    assert detail["lockstep_steps"] == 100 and detail["paced_steps"] == 60  # QUICK's floor_steps and floor_paced


def test_a_nodes_own_cpu_time_is_within_its_cpu_time_with_publish(bench) -> None:
    """cpu_only is the thread CPU time of the step callback less that inside publish: never more
    than the whole, at each percentile."""
    figures = bench[1]["figures"]
    for n in ("mode_switcher", "cpg", "hip_pd", "allocator"):
        own, whole = figures[f"node_{n}_cpu_only_p99_us"]["value"], figures[f"node_{n}_cpu_p99_us"]["value"]
        assert 0 < own <= whole, (n, own, whole)
        assert figures[f"node_{n}_cpu_only_p50_us"]["value"] <= own, n


def test_the_markdown_table_has_every_figure(bench) -> None:
    out, doc, md = bench
    assert md.startswith("# huhr bench") and "huhr bench --quick" in md
    for key in FIGURES:
        assert f"`{key}`" in md, key
    assert doc["meta"]["cpus"] == os.cpu_count()
    assert (out / "lockstep" / "kpis.json").is_file() and (out / "realtime" / "latency.csv").is_file()


def test_a_bad_out_is_one_line_and_exit_2(tmp_path: Path) -> None:
    not_a_dir = tmp_path / "file"
    not_a_dir.write_text("x")
    proc = subprocess.run([sys.executable, "-m", "huhr_bringup.cli", "bench", "--quick", "--out", str(not_a_dir)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "not a directory" in proc.stderr and "Traceback" not in proc.stderr
