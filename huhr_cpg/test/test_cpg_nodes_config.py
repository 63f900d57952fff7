"""The huhr_cpg nodes on a bad configuration: a bad parameter file, a bad override or an
unknown scenario ends the node with exit code 2 and one log line that names the source, the key
and the rule, without a traceback; ``--help`` prints the node's topics and parameters."""

from __future__ import annotations

import subprocess
import sys

import pytest

from huhr_core.params import default_params_file
from huhr_ros.testing import NodeProcess, ros_test_env

NODES = ("huhr_cpg.cpg_node", "huhr_cpg.hip_pd_node", "huhr_cpg.mode_switcher_node")


def _check(proc: NodeProcess, *needles: str) -> None:
    assert proc.wait(timeout=30) == 2, proc.output()
    out = proc.output()
    errors = [line for line in out.splitlines() if "ERROR" in line]
    assert len(errors) == 1, out
    for needle in needles:
        assert needle in errors[0], out
    assert "Traceback" not in out


def test_bad_configurations_exit_2_with_one_line(tmp_path) -> None:
    env = ros_test_env()
    bad = tmp_path / "bad.params.yaml"
    bad.write_text(default_params_file().read_text().replace("theta_s0: 0.78", "theta_s0: 1.5"))
    cases = [(NodeProcess(m, tmp_path / f"{m}.log", None, {"params_file": str(bad)}, env),
              (str(bad), "gait.theta_s0", "[gait.theta_s_min, gait.theta_s_max]")) for m in NODES]
    cases.append((NodeProcess("huhr_cpg.hip_pd_node", tmp_path / "override.log", None, {"hip_motor.kp": -2.0}, env),
                  ("hip_motor.kp", "must be >= 0 N m/rad, got -2")))
    cases.append((NodeProcess("huhr_cpg.mode_switcher_node", tmp_path / "scenario.log", None, {"scenario": "no_such_scenario"}, env),
                  ("no_such_scenario", "not a known scenario")))
    broken = tmp_path / "broken.params.yaml"
    broken.write_text(default_params_file().read_text().replace("omega: 0.5", "omega: [0.5"))
    cases.append((NodeProcess("huhr_cpg.cpg_node", tmp_path / "yaml.log", None, {"params_file": str(broken)}, env),
                  (str(broken), "not valid YAML")))
    cases.append((NodeProcess("huhr_cpg.cpg_node", tmp_path / "missing.log", None, {"params_file": str(tmp_path / "none.yaml")}, env),
                  ("none.yaml", "no such file")))
    try:
        for proc, needles in cases:
            _check(proc, *needles)
    finally:
        for proc, _ in cases:
            proc.stop()


@pytest.mark.parametrize("module", NODES)
def test_help(module: str) -> None:
    out = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "Topics" in out.stdout and "params_file" in out.stdout and "stamp_tolerance" in out.stdout
