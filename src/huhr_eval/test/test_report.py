"""`huhr report`: figures, KPI table beside the paper's and MuJoCo snapshots from a short in-process run."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from huhr_core.command import main_with
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_eval import inprocess, kpis, report


def main(argv: list[str]) -> int:
    """``huhr ARGV`` with this package's subcommands (huhr_core.command: one line and exit 2 on a mistake)."""
    return main_with([report.add_parser], argv)

SCENARIO = """\
name: report_smoke
planes:
  - {pitch_deg: 0, mu: 0.6}
  - {pitch_deg: 90, distance: 1.0, mu: 0.6}
start: {yaw: 0.0}
desired_yaw: 0.0
duration: 14.0
expect: {transition_duration_s: 10.0, climb_height_m: 0.2}
"""
FIGURES = ("fig13_trajectory", "fig14_yaw_pitch", "fig15_hip_targets", "fig16_thrusts", "fig_contacts", "fig_saturation")
SNAPSHOTS = ("snapshot_floor", "snapshot_transition", "snapshot_wall")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    """A run directory as `huhr run` leaves it: run.npz, scenario.yaml and params.yaml."""
    d = tmp_path_factory.mktemp("run")
    (d / "scenario.yaml").write_text(SCENARIO)
    params = load_params()
    shutil.copyfile(params.source, d / "params.yaml")
    trace = inprocess.run(params, load_scenario(str(d / "scenario.yaml")))
    np.savez_compressed(d / "run.npz", **{k: getattr(trace, k) for k in trace.__dataclass_fields__})
    return d


def _non_trivial(path: Path, min_size: tuple[int, int]) -> np.ndarray:
    image = np.asarray(Image.open(path).convert("RGB"))
    h, w, _ = image.shape
    assert w >= min_size[0] and h >= min_size[1], (path.name, w, h)
    colours = len(np.unique(image.reshape(-1, 3), axis=0))
    assert colours > 50 and image.std() > 10.0, (path.name, colours, image.std())  # not blank
    return image


def test_report_writes_the_figures_snapshots_and_the_kpi_table(run_dir: Path, capsys) -> None:
    assert main(["report", str(run_dir)]) == 0
    out = run_dir / "report"
    assert f"wrote {out / 'report.md'}" in capsys.readouterr().out
    for name in FIGURES:
        _non_trivial(out / f"{name}.png", (600, 300))
    for name in SNAPSHOTS:
        image = _non_trivial(out / f"{name}.png", (640, 480))
        r, g, b = (image[..., k].astype(int) for k in range(3))
        hull = (r > 150) & (g > 70) & (b < 90)  # the orange hull, yellow where it faces the light: the robot is in the picture
        assert hull.sum() > 800, (name, int(hull.sum()))

    params, scenario = load_params(str(run_dir / "params.yaml")), load_scenario(str(run_dir / "scenario.yaml"))
    with np.load(run_dir / "run.npz") as npz:
        table = kpis.compute(type("Run", (), {k: npz[k] for k in npz.files}), params, scenario)
    assert table["success"] is True and 2.0 < table["transition_start_s"] < 10.0
    md = (out / "report.md").read_text()
    assert "# HUHR run report: report_smoke" in md
    for key, unit in (("yaw_error_final_rad", "rad"), ("transition_duration_s", "s"), ("climb_height_m", "m")):
        assert f"(`{key}`) | {table[key]:.3f} {unit} |" in md, key
    assert "| within +-0.2 rad |" in md and "| 6 s |" in md and "| 34 s |" in md and "| 1.8 m up the wall |" in md
    assert f"| <= 10 | {'yes' if table['transition_duration_s'] <= 10 else '**no**'} |" in md
    assert "Every bound of the scenario is met." in md
    for name in FIGURES + SNAPSHOTS:
        assert f"({name}.png)" in md
    assert "MUJOCO_GL=osmesa" in md


def test_a_gif_of_the_run(run_dir: Path, tmp_path: Path) -> None:
    gif = tmp_path / "run.gif"
    proc = subprocess.run(
        [sys.executable, "-m", "huhr_eval.snapshots", "--run", str(run_dir / "run.npz"), "--scenario",
         str(run_dir / "scenario.yaml"), "--params", str(run_dir / "params.yaml"), "--out", str(tmp_path),
         "--gif", str(gif), "--gif-frames", "4"],
        capture_output=True, text=True, timeout=240, env=dict(os.environ, MUJOCO_GL="osmesa"),
    )
    assert proc.returncode == 0, proc.stderr
    with Image.open(gif) as im:
        assert im.n_frames == 4 and im.size == (320, 240)


def test_bad_run_directories_are_one_line_and_exit_2(tmp_path: Path, capsys) -> None:
    assert main(["report", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err
    assert "missing: not a run directory" in err and len(err.strip().splitlines()) == 1
    (tmp_path / "empty").mkdir()
    assert main(["report", str(tmp_path / "empty")]) == 2
    assert "holds neither run.npz nor trace.npz" in capsys.readouterr().err
    np.savez(tmp_path / "empty" / "run.npz", t=np.arange(3.0))
    assert main(["report", str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err
    assert "run.npz: array 'position' is missing" in err and "Traceback" not in err
    np.savez(tmp_path / "empty" / "run.npz", **{k: np.zeros((3, 8)) for k in ("t", "position", "orientation", "mode", "wall_index",
             "desired_yaw", "q", "q_desired", "stance", "in_contact", "normal_force", "tangential_force", "slip", "thrust", "saturated")})
    assert main(["report", str(tmp_path / "empty")]) == 2
    assert "no scenario.yaml and no logs/sim_bridge.log naming one; pass --scenario" in capsys.readouterr().err
