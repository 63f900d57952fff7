"""The terrain figures from synthetic runs: each is written only where it applies, at its size, and
bad or empty inputs leave them drawable; the events they mark are the hand-made ones."""

from __future__ import annotations

import math
import struct
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from huhr_core.attitude import Attitude, quaternion_from_attitude
from huhr_core.mode import CLIMB, SWIM, TRANSITION
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_core.terrain import CONCAVE, CONVEX
from huhr_eval.figures import DPI
from huhr_eval.terrain_figures import SIZES, plane_of_heading, swim_events, transitions, write_terrain_figures

DT = 0.05
SCENARIOS = {
    "floor": "planes:\n  - {pitch_deg: 0.0, mu: 0.6}\n",
    "wall_top": "planes:\n  - {pitch_deg: 0.0, mu: 0.6, length: 1.5}\n  - {pitch_deg: 90.0, mu: 0.6, length: 1.0}\n"
                "  - {pitch_deg: 0.0, mu: 0.6}\n",
    "turned": "planes:\n  - {pitch_deg: 0.0, mu: 0.6}\n  - {pitch_deg: 90.0, distance: 2.0, mu: 0.6}\nturn_deg: 30.0\n",
    "swim": "planes:\n  - {pitch_deg: 0.0, mu: 0.6}\n  - {pitch_deg: 90.0, distance: 2.5, mu: 0.6}\nswim: {at: 1.0, to: 1}\n",
}


@pytest.fixture(scope="module")
def scenarios(tmp_path_factory):
    root = tmp_path_factory.mktemp("scenarios")
    out = {}
    for name, body in SCENARIOS.items():
        path = root / f"{name}.yaml"
        path.write_text(f"name: {name}\n{body}start: {{x: 0.0, y: 0.0, yaw: 0.0}}\ndesired_yaw: 0.0\nduration: 20.0\n")
        out[name] = load_scenario(str(path))
    return out


@pytest.fixture(scope="module")
def params():
    return load_params()


def run_of(mode: np.ndarray, wall: np.ndarray, pitch: np.ndarray, yaw: float = 0.0, contacts: np.ndarray | None = None) -> SimpleNamespace:
    """Per-step arrays at DT: base_link moving along +x at 0.1 m/s at 0.2 m height, the given mode,
    wall_index and pitch, three legs in stance contact (or ``contacts`` legs) slipping 0.01 m/s."""
    n = len(mode)
    t = np.arange(n) * DT
    position = np.c_[0.1 * t, np.zeros(n), np.full(n, 0.2)]
    n_contact = np.full(n, 3) if contacts is None else contacts
    in_contact = np.arange(6)[None, :] < n_contact[:, None]
    return SimpleNamespace(
        t=t, position=position, orientation=np.array([quaternion_from_attitude(Attitude(0.0, p, yaw)) for p in pitch]),
        mode=np.asarray(mode), wall_index=np.asarray(wall), in_contact=in_contact, stance=in_contact.copy(),
        slip=np.full((n, 6), 0.01),
    )


def wall_top_run() -> SimpleNamespace:
    """Floor 0-2 s, concave transition 2-3 s (onto plane 1), wall 3-4 s, convex transition 4-5 s (onto plane 2), top 5-6 s."""
    mode = np.r_[[CLIMB] * 40, [TRANSITION] * 20, [CLIMB] * 20, [TRANSITION] * 20, [CLIMB] * 20]
    wall = np.r_[[0] * 40, [1] * 40, [2] * 40]
    pitch = np.r_[np.zeros(40), np.linspace(0, math.pi / 2, 20), np.full(20, math.pi / 2), np.linspace(math.pi / 2, 0, 20), np.zeros(20)]
    return run_of(mode, wall, pitch)


def png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def expected_size(name: str) -> tuple[int, int]:
    w, h = SIZES[name]
    return round(w * DPI), round(h * DPI)


def test_wall_top_writes_profile_and_edges_at_their_size_with_nan_crossings(scenarios, tmp_path) -> None:
    table = {"transitions": [[2.0, math.nan], [4.0, 1.0], [math.nan, math.nan]], "concave_crossing_s": math.nan, "convex_crossing_s": 1.0}
    paths = write_terrain_figures(wall_top_run(), tmp_path, scenarios["wall_top"], table)
    assert [p.name for p in paths] == ["fig_profile.png", "fig_edges.png"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig_edges.png", "fig_profile.png"]
    for p in paths:
        assert png_size(p) == expected_size(p.name)


def test_transitions_take_the_table_times_and_the_edge_kind_of_the_plane_gone_to(scenarios) -> None:
    run, terrain = wall_top_run(), scenarios["wall_top"].terrain
    rows = transitions(run, {"transitions": [[2.0, 1.0], [4.0, 1.0]]}, terrain)
    assert rows == [(2.0, 1.0, CONCAVE), (4.0, 1.0, CONVEX)]
    # without the table: the mode's TRANSITION runs, first step to the step after the last
    assert transitions(run, {}, terrain) == [(2.0, pytest.approx(1.0), CONCAVE), (4.0, pytest.approx(1.0), CONVEX)]
    # entries that are not two numbers are left out; a NaN duration stays
    odd = transitions(run, {"transitions": [[math.nan, 1.0], ["x"], [2.0, math.nan], None]}, terrain)
    assert len(odd) == 1 and odd[0][0] == 2.0 and math.isnan(odd[0][1]) and odd[0][2] == CONCAVE


def test_empty_inputs_write_nothing_or_what_applies(scenarios, params, tmp_path) -> None:
    n = 60
    flat = run_of(np.full(n, CLIMB), np.zeros(n, dtype=int), np.zeros(n))
    # one plane: nothing applies
    assert write_terrain_figures(flat, tmp_path / "floor", scenarios["floor"], {}) == []
    # a run without steps writes nothing
    empty = run_of(np.zeros(0, dtype=int), np.zeros(0, dtype=int), np.zeros(0))
    assert write_terrain_figures(empty, tmp_path / "empty", scenarios["wall_top"], {}) == []
    assert not (tmp_path / "empty").exists()
    # a swim scenario whose run never swam, with an empty table: its figure is drawn (marked n/a)
    assert [p.name for p in write_terrain_figures(flat, tmp_path / "noswim", scenarios["swim"], {}, params)] == \
        ["fig_profile.png", "fig_swim.png"]
    events = swim_events(flat)
    assert sorted(events) == ["lift_off", "pressed", "take_off", "touchdown"] and all(math.isnan(v) for v in events.values())


def test_turned_wall_without_transition_writes_the_top_view_not_the_edges(scenarios, tmp_path) -> None:
    scenario = scenarios["turned"]
    n = 60
    run = run_of(np.full(n, CLIMB), np.zeros(n, dtype=int), np.zeros(n), yaw=scenario.turn)
    paths = write_terrain_figures(run, tmp_path, scenario, {"transitions": [], "concave_crossing_s": math.nan})
    assert [p.name for p in paths] == ["fig_profile.png", "fig_turn.png"]
    assert png_size(paths[-1]) == expected_size("fig_turn.png")


def test_heading_is_taken_on_the_nearer_plane_in_a_transition(scenarios) -> None:
    mode = np.r_[[CLIMB] * 40, [TRANSITION] * 20, [CLIMB] * 20]
    wall = np.r_[[0] * 40, [1] * 40]
    pitch = np.r_[np.zeros(40), np.linspace(0, math.pi / 2, 20), np.full(20, math.pi / 2)]
    planes = plane_of_heading(run_of(mode, wall, pitch), scenarios["turned"].pitches, pitch)
    assert (planes[:40] == 0).all() and (planes[60:] == 1).all()
    # in the transition: the floor while the body is pitched less than 45 degrees, then the wall
    assert (planes[40:60] == (pitch[40:60] > math.pi / 4)).all()


def test_swim_figure_and_its_events(scenarios, params, tmp_path) -> None:
    # floor 0-1 s; SWIM 1-5 s (on the legs to 1.5 s, free to 4 s, touching from 4 s); CLIMB on the wall from 5 s
    mode = np.r_[[CLIMB] * 20, [SWIM] * 80, [CLIMB] * 20]
    wall = np.r_[[0] * 20, [1] * 100]
    contacts = np.r_[[3] * 30, [0] * 50, [2] * 20, [6] * 20]
    pitch = np.r_[np.zeros(80), np.linspace(0, math.pi / 2, 20), np.full(20, math.pi / 2)]
    run = run_of(mode, wall, pitch, contacts=contacts)
    events = swim_events(run)
    assert events == pytest.approx({"take_off": 1.0, "lift_off": 1.5, "touchdown": 4.0, "pressed": 5.0})
    table = {"transitions": [], "landing_height_error_m": 0.01, "landing_distance_error_m": math.nan}
    paths = write_terrain_figures(run, tmp_path, scenarios["swim"], table, params)
    assert [p.name for p in paths] == ["fig_profile.png", "fig_swim.png"]
    assert png_size(paths[-1]) == expected_size("fig_swim.png")


def test_a_leg_brushing_the_floor_while_lifting_off_is_not_the_touchdown(scenarios, params) -> None:
    """With the scenario and the parameters, the touchdown is the first contact with base_link within
    twice the ride height of the target plane (the wall at x = 2.5 m), not a floor contact on the way."""
    mode = np.r_[[CLIMB] * 20, [SWIM] * 140, [CLIMB] * 20]
    wall = np.r_[[0] * 20, [1] * 160]
    contacts = np.r_[[3] * 30, [0] * 10, [1] * 5, [0] * 95, [2] * 20, [6] * 20]  # a brush at 2.0 s, the wall at 7.0 s
    run = run_of(mode, wall, np.zeros(180), contacts=contacts)
    run.position[:, 0] = np.r_[np.zeros(40), np.linspace(0.0, 2.3, 100), np.full(40, 2.3)]  # 0.2 m off the wall from 4.8 s
    assert swim_events(run)["touchdown"] == pytest.approx(2.0)  # without the terrain: the brush
    events = swim_events(run, scenarios["swim"], params)
    assert events["touchdown"] == pytest.approx(7.0) and events["lift_off"] == pytest.approx(1.5)
