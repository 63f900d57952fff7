"""The huhr command: user mistakes give one clear line and exit 2, never a traceback."""

from __future__ import annotations

import csv
import math
import subprocess
import sys
from pathlib import Path

import pytest

from huhr_bringup.cli import main


def test_params_prints_every_key(capsys) -> None:
    assert main(["params"]) == 0
    out = capsys.readouterr().out
    assert "gait.theta_s0" in out and "0.78" in out
    assert "legs.radius" in out


def test_missing_parameter_file_is_one_line_and_exit_2(capsys, tmp_path: Path) -> None:
    assert main(["params", str(tmp_path / "missing.yaml")]) == 2
    err = capsys.readouterr().err
    assert "missing.yaml" in err and "no such file" in err
    assert "Traceback" not in err


def test_bad_value_from_a_subprocess_has_no_traceback(tmp_path: Path) -> None:
    bad = tmp_path / "bad.params.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    hull: {mass: -1.0}\n")
    proc = subprocess.run(
        [sys.executable, "-m", "huhr_bringup.cli", "params", str(bad)], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 2
    assert "hull.mass" in proc.stderr and "must be > 0" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_demo_dry_run_numbers(tmp_path: Path, capsys) -> None:
    """20 s of the open-loop core: the gait turns each hip omega * t times, limits hold."""
    assert main(["demo", "--out", str(tmp_path), "--duration", "20"]) == 0
    with (tmp_path / "dryrun.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1000
    qd = [float(rows[-1][f"qd_{i}"]) - float(rows[0][f"qd_{i}"]) for i in range(1, 7)]
    # 20 s at 0.5 Hz = 10 cycles of 2 pi each, less the support-angle steering of (19)
    assert qd == pytest.approx([10 * 2 * math.pi] * 6, abs=1.0)
    thrusts = [abs(float(r[f"T{j}"])) for r in rows for j in range(1, 9)]
    efforts = [abs(float(r[f"tau_{i}"])) for r in rows for i in range(1, 7)]
    assert max(thrusts) <= 40.0 and max(efforts) <= 8.0
    # on the floor the vertical thrusters press down: T1..T4 stay positive
    assert all(float(r[f"T{j}"]) > 0 for r in rows for j in range(1, 5))
