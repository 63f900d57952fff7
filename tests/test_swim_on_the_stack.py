"""Swimming on the stack: `huhr run` of swim_to_wall, the mode switcher, cpg and allocator
processes taking the robot off the floor, across the water and onto the wall in mode SWIM over the
same topics as walking, gives the in-process loop's run step for step (one machine, one process
pair: the two runs share its CPU's arithmetic)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

from huhr_core.mode import CLIMB, SWIM
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario, resolve
from huhr_eval.inprocess import run

DURATION_S = 16.0
"""sim seconds: the landing is pressed at about 13.4 s, then the climb begins."""


def test_swim_to_wall_on_the_stack_is_the_in_process_run(tmp_path: Path) -> None:
    doc = yaml.safe_load(resolve("swim_to_wall").read_text())
    doc["duration"], doc["name"] = DURATION_S, "swim_to_wall_short"
    doc.pop("expect")  # the climb of the shipped scenario's bounds needs its 30 s
    scenario_file = tmp_path / "swim_to_wall_short.yaml"
    scenario_file.write_text(yaml.safe_dump(doc))
    out = tmp_path / "run"
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    proc = subprocess.run([sys.executable, "-m", "huhr_bringup.cli", "run", "--scenario", str(scenario_file), "--out", str(out),
                           "--no-record", "--no-report"], capture_output=True, text=True, timeout=240, env=env)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    kpis = json.loads((out / "kpis.json").read_text())
    stack = np.load(out / "run.npz")

    scenario, params = load_scenario(str(scenario_file)), load_params()
    local = run(params, scenario)
    n = len(local.t)
    assert len(stack["t"]) >= n and np.array_equal(stack["t"][:n], local.t)
    # the modes: walking, then SWIM from the take-off, then CLIMB on the wall once pressed
    mode, wall = stack["mode"][:n], stack["wall_index"][:n]
    swim = np.flatnonzero(mode == SWIM)
    assert swim.size and local.t[swim[0]] == scenario.swim[0] and np.all(wall[swim] == 1)
    assert np.all(mode[swim[-1] + 1:] == CLIMB) and np.all(wall[swim[-1] + 1:] == 1)
    for key in ("mode", "wall_index", "position", "q_desired", "thrust", "stance", "in_contact"):
        assert np.array_equal(stack[key][:n], getattr(local, key)), key
    assert kpis["landing_height_error_m"] < 0.02 and kpis["landing_all_legs_s"] < 1.5  # m, s; measured 0.004, 0.84
    assert kpis["final_plane"] == 1 and kpis["fell_off"] is False
