"""huhr sweep: the grid's scenarios carry each cell's friction, wall pitch and current, and the
table reports the KPIs of every cell."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml

from huhr_core.command import main_with
from huhr_eval import sweep as sweep_command
from huhr_eval.sweep import Cell, SweepError, cell_scenario, sweep


def main(argv: list[str]) -> int:
    """``huhr ARGV`` with this package's subcommands (huhr_core.command: one line and exit 2 on a mistake)."""
    return main_with([sweep_command.add_parser], argv)


def test_a_cell_sets_friction_pitch_and_current() -> None:
    base = {"name": "b", "planes": [{"pitch_deg": 0, "mu": 0.6}, {"pitch_deg": 90, "distance": 3.0, "mu": 0.6}], "duration": 5,
            "expect": {"climb_height_m": 1.8, "max_stance_slip_ratio": 0.05}}
    doc = cell_scenario(base, Cell(0.4, 45.0, 0.1))
    assert [p["mu"] for p in doc["planes"]] == [0.4, 0.4]
    assert doc["planes"][-1]["pitch_deg"] == 45.0 and doc["planes"][0]["pitch_deg"] == 0
    assert doc["current"] == [0.0, 0.1, 0.0] and doc["expect"] == {"climb_height_m": 1.8}  # the base's bounds, slip not gated
    assert base["planes"][0]["mu"] == 0.6  # the base is left alone


def test_a_floor_only_base_is_refused() -> None:
    with pytest.raises(SweepError, match="at least one more plane"):
        cell_scenario({"name": "flat", "planes": [{"pitch_deg": 0, "mu": 0.6}]}, Cell(0.6, 90.0, 0.0))


def test_sweep_runs_each_cell_and_tables_its_kpis(tmp_path: Path) -> None:
    base = tmp_path / "near_wall.yaml"
    base.write_text("name: near_wall\nplanes:\n  - {pitch_deg: 0, mu: 0.6}\n  - {pitch_deg: 90, distance: 1.0, mu: 0.6}\n"
                    "start: {yaw: 0.0}\ndesired_yaw: 0.0\nduration: 14.0\nexpect: {climb_height_m: 1.8}\n")
    rows = sweep(str(base), [0.8], [45.0, 90.0], [0.0], tmp_path / "out", jobs=2)
    assert [(r["mu"], r["pitch_deg"]) for r in rows] == [(0.8, 45.0), (0.8, 90.0)]
    for r in rows:
        assert math.isfinite(r["transition_duration_s"]) and r["fell_off"] is False  # reached the wall, stayed on
        assert r["success"] == (not r["failures"])
        assert any("climb_height_m" in f for f in r["failures"])  # 14 s is too short to climb the paper's 1.8 m
    cell = yaml.safe_load((tmp_path / "out" / "cells" / "mu0p8_pitch45_current0.yaml").read_text())
    assert cell["planes"][-1]["pitch_deg"] == 45.0
    assert json.loads((tmp_path / "out" / "sweep.json").read_text()) == rows
    assert "0 of 2 cells succeed" in (tmp_path / "out" / "sweep.md").read_text()


def test_a_missing_base_scenario_is_a_one_line_error(tmp_path: Path, capsys) -> None:
    code = main(["sweep", "--base", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "o")])
    assert code == 2
    err = capsys.readouterr().err
    assert "missing.yaml" in err and "Traceback" not in err
