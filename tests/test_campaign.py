"""huhr campaign: a spec's cells run on a local Ray cluster, each stored once by its id; a rerun runs
none of them again, a worker killed mid-campaign loses no cell and runs none twice, and a bad spec
is one line naming its key.

Cost on 2 cores: the Ray cluster starts once for the module (about 8 s); the 6-cell campaign about
6 s, the 4-cell one with a killed worker about 5 s (a 9 s base scenario, about 1 s a cell).
"""

from __future__ import annotations

import csv
import functools
import json
import math
import os
import signal
import sys
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import ray

from huhr_core.command import main_with
from huhr_eval import campaign
from huhr_eval.campaign import CampaignError, Cell, run_campaign, run_cell, spec_from_dict

BASE = """name: near_wall
planes:
  - {pitch_deg: 0, mu: 0.6}
  - {pitch_deg: 90, distance: 0.8, mu: 0.6}
start: {yaw: 0.0}
desired_yaw: 0.0
duration: 9.0
expect: {transition_duration_s: 6.0, climb_height_m: 0.3, max_stance_slip_ratio: 0.05}
"""
"""A short base: 0.8 m of floor to a wall, 9 s: the transition and half a metre of climb."""


@pytest.fixture(scope="module")
def cluster() -> Iterator[None]:
    """A local Ray cluster of 2 CPUs for the module; this module's runners travel to it by value."""
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="WARNING")
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def base(tmp_path_factory: pytest.TempPathFactory) -> str:
    path = tmp_path_factory.mktemp("base") / "near_wall.yaml"
    path.write_text(BASE)
    return str(path)


def spec(base: str, factors: dict[str, Any], **extra: Any) -> campaign.Spec:
    return spec_from_dict({"campaign": {"base": base, "factors": factors, **extra}}, "test-spec.yaml")


def marking_runner(marks: Path, victim: str, cell: Cell) -> dict[str, Any]:
    """run_cell, leaving a start and a done marker per attempt; the victim cell's first attempt SIGKILLs its worker."""
    (marks / f"start-{cell.id}-{uuid.uuid4().hex}").touch()
    if cell.id == victim:
        guard = marks / "killed"
        if not guard.exists():
            guard.touch()
            os.kill(os.getpid(), signal.SIGKILL)
    result = run_cell(cell)
    (marks / f"done-{cell.id}-{uuid.uuid4().hex}").touch()
    return result


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def test_a_6_cell_campaign_runs_each_cell_once_and_a_rerun_none(cluster: None, base: str, tmp_path: Path) -> None:
    s = spec(base, {"mu": {"values": [0.4, 0.8]}, "pitch_deg": {"values": [45, 70, 90]}})
    out = tmp_path / "out"
    lines: list[str] = []
    first = run_campaign(s, out, progress=False, log=lines.append)
    assert (first.cells, first.ran, first.skipped, first.lost) == (6, 6, 0, [])
    rows = read_csv(out / "results.csv")
    assert [(float(r["mu"]), float(r["pitch_deg"])) for r in rows] == [(m, p) for m in (0.4, 0.8) for p in (45, 70, 90)]
    for r in rows:
        assert (out / "cells" / f"{r['cell_id']}.json").is_file()
        assert 0.0 < float(r["transition_duration_s"]) < 6.0 and float(r["climb_height_m"]) > 0.3  # reached the wall and climbed it
        assert r["fell_off"] == "False"
        assert float(r["max_stance_slip_ratio"]) > 0.0
        causes = {f.split(" = ")[0] for f in r["failures"].split("; ") if f}
        assert r["success"] == str(not causes) and causes <= {"max_stance_slip_ratio"}  # only the slip can fail here
    # the KPIs are the cell's, as one process computes them
    cell = s.cells()[4]  # mu 0.8, pitch 70
    assert json.loads((out / "cells" / f"{cell.id}.json").read_text())["kpis"]["climb_height_m"] == run_cell(cell)["kpis"]["climb_height_m"]
    # each cell ran its own factors: the feet slip more on the slicker wall at every pitch (2.7-3.4 times here), and the
    # vertical wall is met earlier than the one tilted back to 45 deg (0.9 s here)
    kpi = {(float(r["mu"]), float(r["pitch_deg"])): r for r in rows}
    for pitch in (45, 70, 90):
        assert float(kpi[(0.4, pitch)]["max_stance_slip_ratio"]) > 1.5 * float(kpi[(0.8, pitch)]["max_stance_slip_ratio"])
    for mu in (0.4, 0.8):
        assert float(kpi[(mu, 45)]["transition_start_s"]) > float(kpi[(mu, 90)]["transition_start_s"]) + 0.5
    assert (out / "success_map.png").stat().st_size > 10_000 and (out / "distributions.png").is_file()
    assert (out / "failure_causes.png").is_file() and "of 6 cells succeed" in (out / "summary.md").read_text()

    lines.clear()
    again = run_campaign(spec(base, {"mu": {"values": [0.4, 0.8]}, "pitch_deg": {"values": [45, 70, 90]}},
                              not_gated=["max_stance_slip_ratio"]), out, progress=False, log=lines.append)
    assert (again.ran, again.skipped) == (0, 6) and "6 finished already, skipped; 0 to run" in lines[0]
    assert again.succeeded == 6  # the slip bound not gated: the stored cells are judged again, not run
    assert [r["cell_id"] for r in read_csv(out / "results.csv")] == [r["cell_id"] for r in rows]


def test_a_killed_worker_loses_no_cell_and_runs_none_twice(cluster: None, base: str, tmp_path: Path) -> None:
    s = spec(base, {"pitch_deg": {"values": [60, 90]}, "seed": {"values": [0, 1]}})
    cells = s.cells()
    marks = tmp_path / "marks"
    marks.mkdir()
    victim = cells[1].id
    outcome = run_campaign(s, tmp_path / "out", runner=functools.partial(marking_runner, marks, victim), progress=False,
                           log=lambda _: None)
    assert (marks / "killed").is_file()  # the victim's worker did die
    assert (outcome.ran, outcome.lost) == (4, [])
    starts = {c.id: len(list(marks.glob(f"start-{c.id}-*"))) for c in cells}
    dones = {c.id: len(list(marks.glob(f"done-{c.id}-*"))) for c in cells}
    assert dones == {c.id: 1 for c in cells}
    assert starts == {c.id: 2 if c.id == victim else 1 for c in cells}
    rows = read_csv(tmp_path / "out" / "results.csv")
    assert sorted(r["cell_id"] for r in rows) == sorted(c.id for c in cells)
    assert all(math.isfinite(float(r["transition_duration_s"])) for r in rows)


def test_draws_are_stratified_within_their_ranges_and_stable(base: str) -> None:
    factors = {"mu": {"range": [0.4, 0.8]}, "current": {"range": [0.0, 0.1]}, "seed": {"choice": [0, 1, 2, 3]},
               "plant.contact.friction_scale": {"values": [0.85, 1.0]}}
    cells = spec(base, factors, samples=40, sampling={"seed": 3}).cells()
    assert len(cells) == 80 and len({c.id for c in cells}) == 80
    assert [c.id for c in cells] == [c.id for c in spec(base, factors, samples=40, sampling={"seed": 3}).cells()]
    mu = sorted(c.factors["mu"] for c in cells[:40])
    assert all(0.4 + 0.01 * k <= m < 0.4 + 0.01 * (k + 1) for k, m in enumerate(mu))  # one draw per fortieth of the range
    assert sorted(c.factors["seed"] for c in cells[:40]) == sorted([0, 1, 2, 3] * 10)
    assert [c.factors["mu"] for c in cells[:40]] == [c.factors["mu"] for c in cells[40:]]  # the same draws at each grid point
    assert {c.plant["plant"]["contact"]["friction_scale"] for c in cells} == {0.85, 1.0}
    assert all(c.scenario["current"][1] == c.factors["current"] and c.scenario["planes"][1]["mu"] == c.factors["mu"] for c in cells)


@pytest.mark.parametrize(("body", "key"), [
    ({"factors": {"friction": {"values": [0.4]}}}, "campaign.factors.friction"),
    ({"factors": {"mu": {"range": [0.8, 0.4]}}, "samples": 5}, "campaign.factors.mu.range"),
    ({"factors": {"mu": {"range": [0.4, 0.8]}}}, "campaign.samples"),
    ({"factors": {"pitch_deg": {"values": [45, 95]}}}, "campaign.factors.pitch_deg"),
    ({"factors": {"plant.hull.mass": {"values": [1.1]}}}, "campaign.factors.plant.hull.mass"),
    ({"factors": {"mu": {"values": [0.5]}}, "plant": "heavy"}, "campaign.plant"),
    ({"factors": {"mu": {"values": [0.5]}}, "jobs": 3}, "campaign.jobs"),
])
def test_a_bad_spec_is_one_line_naming_the_key(base: str, tmp_path: Path, capsys: pytest.CaptureFixture[str], body: dict[str, Any],
                                               key: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(json.dumps({"campaign": {"base": base, **body}}))
    assert main_with([campaign.add_parser], ["campaign", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"campaign key '{key}'" in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "o").exists()  # nothing ran


def test_a_refused_cell_names_its_values(base: str) -> None:
    refused = r"gives 95, which the scenario key 'planes\[1\]\.pitch_deg' refuses: it rises 95 deg from the plane before: "
    with pytest.raises(CampaignError, match=refused + r"one edge changes the pitch by at most 90 deg"):
        spec(base, {"pitch_deg": {"values": [45, 95]}}).cells()
    with pytest.raises(CampaignError, match=r"'campaign.factors.mu' gives 0.0, which the scenario key 'planes\[0\]\.mu' refuses"):
        spec(base, {"mu": {"range": [0.0, 0.5]}}, samples=3).cells()
