"""The huhr command: user mistakes give one clear line and exit 2, never a traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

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


