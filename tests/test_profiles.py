"""The shipped profile ``paper_strict``: the paper's own controller, as an overlay of the parameter file.

- the profile holds exactly the keys that undo the shipped changes, each at the paper's value;
- the overlay selects each of them (the loaded Params differ from the file's in exactly its keys),
  found by name as installed and by path;
- 3 s of ``paper`` in process with it run the printed method: each step's theta_si is (19) of the
  raw heading error, a stance leg's target is (18) with sin(pi/2 u_i), the swing angle is the
  printed 2 pi - theta_si, the hip torque is (15) with k_p 10 and k_d 0, and c1 is never decided
  on the range. The same 3 s with the shipped defaults miss (18) by far more than the bound.

``huhr run --params-overlay`` writes the merged file to OUT/params.yaml and launches every node
with it (checked without starting the stack).

About 6 s (two 3 s closed-loop runs in process); the figures of whole runs are in docs/decisions.md.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from huhr_core.angles import wrap_to_pi
from huhr_core.gait import support_angle_from_error
from huhr_core.params import Params, load_params, overlay_file, params_to_flat, read_overlay
from huhr_core.planner import CpgOutput, GaitPlanner
from huhr_core.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "src/huhr_bringup/config/profiles/paper_strict.yaml"

PAPER_STRICT = {
    "hip_motor.kp": 10.0,  # k_p of (15), Sec. IV-A
    "hip_motor.kd": 0.0,  # k_d of (15), Sec. IV-A
    "gait.timing": 0,  # sin(pi/2 u_i) of (14)/(18)
    "gait.stance_hold": 0,  # theta_si of (19) at every step
    "gait.swing_average": 0,  # theta_ti = 2 pi - theta_si + k Delta theta_i, after (14)
    "gait.heading_filter": 0.0,  # "does not use any type of filtering measures", Sec. IV-A
    "gait.heading_gyro": 0,
    "allocation.yaw_gain": 0.0,  # (17) and the climbing thrust request no yaw moment
    "allocation.yaw_integral_gain": 0.0,
    "switching.use_range": 0,  # c1 from the pitch change, Sec. IV-A
}
BOUND = 1e-9
"""rad: how closely the targets of the run follow the printed formulas (they are computed by them)."""


def test_the_profile_holds_exactly_the_papers_keys() -> None:
    source, keys = read_overlay(SOURCE)
    assert keys == PAPER_STRICT
    assert all(type(keys[k]) is type(v) for k, v in PAPER_STRICT.items())  # 10.0, not 10: a ROS double


def test_the_profile_is_found_by_name_as_installed() -> None:
    found = overlay_file("paper_strict")
    assert found.read_text() == SOURCE.read_text()
    assert load_params(overlay="paper_strict") == load_params(overlay=found)


def test_the_overlay_changes_exactly_the_profiles_keys(params: Params) -> None:
    base, strict = params_to_flat(params), params_to_flat(load_params(overlay="paper_strict"))
    assert {k for k in base if base[k] != strict[k]} == set(PAPER_STRICT)  # every key is a change of the shipped defaults
    assert {k: strict[k] for k in PAPER_STRICT} == PAPER_STRICT


@pytest.mark.parametrize("key", sorted(PAPER_STRICT))
def test_the_overlay_selects_each_switch_alone(tmp_path: Path, params: Params, key: str) -> None:
    section, name = key.split(".")
    one = tmp_path / f"{name}.yaml"
    one.write_text(f"/**:\n  ros__parameters:\n    {section}:\n      {name}: {PAPER_STRICT[key]!r}\n")
    base, merged = params_to_flat(params), params_to_flat(load_params(overlay=one))
    assert {k for k in base if base[k] != merged[k]} == {key}


@pytest.fixture(scope="module")
def params() -> Params:
    return load_params()


def _run(params: Params, monkeypatch: pytest.MonkeyPatch) -> tuple[list[tuple[float, CpgOutput]], list, object]:
    """3 s of ``paper`` in process, seed 0; the planner's (heading error, output) per step, what c1 of
    each step was decided on (huhr_core.mode.Decision.what), and the trace."""
    from huhr_core.mode import ModeSwitcher
    from huhr_eval import inprocess

    steps: list[tuple[float, CpgOutput]] = []
    ranges: list = []

    class Planner(GaitPlanner):
        def update(self, t, pitch, heading, desired_heading, *args, **kwargs):  # type: ignore[override]
            out = super().update(t, pitch, heading, desired_heading, *args, **kwargs)
            steps.append((float(wrap_to_pi(heading - out.desired_heading)), out))
            return out

    class Switcher(ModeSwitcher):
        def update(self, t, pitch, distance):  # type: ignore[override]
            out = super().update(t, pitch, distance)
            ranges.append(self.last.c1.what)
            return out

    monkeypatch.setattr(inprocess, "GaitPlanner", Planner)
    monkeypatch.setattr(inprocess, "ModeSwitcher", Switcher)
    trace = inprocess.run(params, load_scenario("paper"), duration=3.0, seed=0)
    return steps, ranges, trace


def _miss_of_eq18(params: Params, steps: list[tuple[float, CpgOutput]]) -> tuple[float, float, float]:
    """The largest misses (rad) of each step's theta_si from (19), of the stance targets from (18),
    and of theta_ti from 2 pi - theta_si."""
    g = params.gait
    miss_s = miss_q = miss_t = 0.0
    for error, out in steps:
        ts = support_angle_from_error(error, g.theta_s0, g.k_psi, g.theta_s_min, g.theta_s_max)
        q = 0.5 * ts * np.sin(0.5 * math.pi * out.u / params.cpg.radius) + math.pi + 2 * math.pi * out.cycle
        miss_s = max(miss_s, float(np.max(np.abs(out.support_angle - ts))))
        miss_q = max(miss_q, float(np.max(np.abs(out.position - q)[out.stance])))
        miss_t = max(miss_t, float(np.max(np.abs(out.swing_angle - (2 * math.pi - ts)))))
    return miss_s, miss_q, miss_t


def test_paper_strict_runs_the_printed_method(monkeypatch: pytest.MonkeyPatch) -> None:
    strict = load_params(overlay="paper_strict")
    steps, ranges, trace = _run(strict, monkeypatch)
    assert len(steps) == 150 and all(out.delta_theta.max() == 0.0 for _, out in steps)  # 3 s on the floor: (18)
    assert max(_miss_of_eq18(strict, steps)) < BOUND
    m = strict.hip_motor
    error = np.asarray(wrap_to_pi(trace.q_desired - trace.q))  # q^d unwrapped, q modulo 2 pi (huhr_core.pd)
    np.testing.assert_allclose(trace.effort, np.clip(m.kp * error, -m.effort_limit, m.effort_limit), atol=1e-9)  # (15), k_d = 0
    assert ranges == ["pitch rise"] * 150  # c1 from the pitch change alone, the range sensor there and unused


def test_the_shipped_defaults_do_not_follow_the_printed_targets(params: Params, monkeypatch: pytest.MonkeyPatch) -> None:
    steps, ranges, _ = _run(params, monkeypatch)
    miss_s, miss_q, _ = _miss_of_eq18(params, steps)
    assert miss_s > 0.1 and miss_q > 0.05  # the filtered heading error, the hold, the uniform law
    assert ranges == ["crease distance s"] * 150  # c1 of (21) from the range


def test_huhr_run_gives_every_node_the_merged_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``huhr run --params-overlay``: OUT/params.yaml is the merged file and the params_file of the
    launch (every node's, and what ``huhr replay`` reads); the stack itself is not started here."""
    from huhr_bringup import cli, run

    got: dict[str, Params] = {}

    def fake_stack(params: Params, scenario, out: Path, **_kwargs) -> dict:
        got["params"] = params
        return {"success": True}

    monkeypatch.setattr(run, "run_stack", fake_stack)
    out = tmp_path / "run"
    assert cli.main(["run", "--params-overlay", "paper_strict", "--out", str(out), "--no-report"]) == 0
    written = out / "params.yaml"
    assert got["params"].source == str(written)
    assert params_to_flat(load_params(written)) == params_to_flat(load_params(overlay="paper_strict"))
    args = run.launch_args(got["params"], load_scenario("paper"), out, "/huhr")
    assert args["params_file"] == args["driver_params"] == str(written)
