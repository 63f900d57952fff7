"""Two shallow rises in a row on the multi-process stack, with the bridge simulating the `realistic`
plant (huhr_sim_bridge/plants/realistic.yaml): the controllers run from the parameter file, over
DDS in lockstep, while the robot they drive is heavier, trimmed off, with unequal thrusters, a
biased gyro and offset encoders on slipperier planes. The in-process loop covers every scenario
over seeds (tests/test_slopes_inprocess.py, `huhr seeds`); this is the same capability through
the nodes and the bridge's ``plant`` parameter."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

SCENARIO = """\
name: stack_rises
planes:
  - {pitch_deg: 0, mu: 0.6}
  - {pitch_deg: 15, distance: 1.0, mu: 0.6}
  - {pitch_deg: 30, distance: 1.2, mu: 0.6}
start: {yaw: 0.0}
desired_yaw: 0.0
duration: 24.0
expect: {yaw_error_final_rad: 0.1, transition_duration_s: 6.0, climb_height_m: 0.3}
"""


def test_two_shallow_rises_on_the_stack_with_the_realistic_plant(tmp_path: Path) -> None:
    scenario = tmp_path / "stack_rises.yaml"
    scenario.write_text(SCENARIO)
    out = tmp_path / "run"
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    proc = subprocess.run([sys.executable, "-m", "huhr_bringup.cli", "run", "--scenario", str(scenario), "--out", str(out),
                           "--plant", "realistic", "--no-record", "--no-report"], capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    kpis = json.loads((out / "kpis.json").read_text())
    assert kpis["plant"] == "realistic" and "plant 'realistic'" in (out / "logs" / "sim_bridge.log").read_text()
    assert kpis["success"] is True, kpis["failures"]
    transitions = kpis["transitions"]
    assert len(transitions) == 2  # 0 -> 15 and 15 -> 30 degrees: each a 15-degree change, each seen once
    assert transitions[0][0] < transitions[1][0]
    assert all(1.5 < duration < 6.0 for _, duration in transitions)  # s (3.2-3.3 in process on this plant)
    assert kpis["climb_height_m"] > 0.3  # m up the 30-degree plane (0.56 in process)
    assert kpis["fell_off"] is False and kpis["yaw_error_final_rad"] < 0.1
