"""The terrain of finite planes (huhr_core.terrain): the profile's geometry, the boxes the simulator
builds, and the checks that name an impossible sequence."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from huhr_core.errors import ScenarioError
from huhr_core.geometry import thrust_matrix
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_core.terrain import (
    BEHIND,
    CONCAVE,
    CONVEX,
    OPEN_LENGTH,
    PLANE_THICKNESS,
    Plane,
    Terrain,
    check_robot,
    overhang_pull,
    plane_box,
    press_capacity,
)


def test_the_wall_top_profile_steps_up_and_over() -> None:
    s = load_scenario("wall_top")
    t = s.terrain
    assert np.array([(p.start, p.height) for p in t.planes]) == pytest.approx(np.array([(0.0, 0.0), (1.5, 0.0), (1.5, 1.0)]))
    assert [t.edge_kind(k) for k in range(2)] == [CONCAVE, CONVEX]
    assert t.change(1) == pytest.approx(-math.pi / 2)
    # the top's outward normal is up, the wall's faces back toward the floor
    assert t.world_normal(2) == pytest.approx([0.0, 0.0, 1.0])
    assert t.world_normal(1) == pytest.approx([-1.0, 0.0, 0.0], abs=1e-12)


def test_the_legacy_distance_places_planes_as_before() -> None:
    """``distance`` (along x from where the plane before begins) gives the anchors of the infinite
    planes this replaces: z_k = z_(k-1) + (x_k - x_(k-1)) tan(theta_bar^(k-1))."""
    s = load_scenario("ramp_then_wall")
    assert np.array(s.anchors) == pytest.approx(np.array([(0.0, 0.0), (2.0, 0.0), (3.5, 1.5)]))
    assert s.planes[1].length == pytest.approx(1.5 * math.sqrt(2.0))
    assert math.isinf(s.planes[2].length)
    lists = Terrain.from_lists(s.pitches, s.starts, s.frictions)
    assert np.array(lists.anchors) == pytest.approx(np.array(s.anchors))
    assert [p.length for p in lists.planes][:2] == pytest.approx([2.0, 1.5 * 2 ** 0.5])


def test_a_turned_terrain_rotates_the_profile_about_world_z() -> None:
    s = load_scenario("turned_wall")
    t = s.terrain
    assert t.turn == pytest.approx(math.radians(30.0))
    base = t.world_point(t.planes[1].start, 0.0)
    assert base == pytest.approx([2.0 * math.cos(t.turn), 2.0 * math.sin(t.turn), 0.0])
    assert t.world_normal(1) == pytest.approx([-math.cos(t.turn), -math.sin(t.turn), 0.0], abs=1e-12)
    p = base + np.array([0.0, 0.0, 0.7]) - 0.3 * t.axis  # 0.3 m in front of the wall, 0.7 m up
    assert t.height_above(1, p) == pytest.approx(0.3) and t.along(1, p) == pytest.approx(0.7)
    assert t.profile_point(p)[:2] == pytest.approx((1.7, 0.7))


def test_each_box_has_its_plane_as_its_top_face() -> None:
    t = load_scenario("up_and_down").terrain
    for k, plane in enumerate(t.planes):
        centre, (half_l, _, half_t) = plane_box(t, k)
        top = centre + half_t * t.world_normal(k)
        start, end = top - half_l * t.world_direction(k), top + half_l * t.world_direction(k)
        back = BEHIND if k == 0 else 0.0
        assert t.height_above(k, top) == pytest.approx(0.0, abs=1e-12) and 2 * half_t == pytest.approx(PLANE_THICKNESS)
        assert t.along(k, start) == pytest.approx(-back)
        length = plane.length if math.isfinite(plane.length) else OPEN_LENGTH
        assert t.along(k, end) == pytest.approx(length)
        if k + 1 < len(t.planes):  # it ends where the next one begins
            nxt = t.planes[k + 1]
            assert t.profile_point(end)[:2] == pytest.approx((nxt.start, nxt.height))


def test_the_nearest_plane_and_the_distance_to_a_finite_surface() -> None:
    t = load_scenario("wall_top").terrain
    on_top = t.world_point(2.0, 1.184)
    assert t.nearest(on_top) == 2 and t.segment_distance(2, on_top) == pytest.approx(0.184)
    on_wall = t.world_point(1.5 - 0.184, 0.6)
    assert t.nearest(on_wall) == 1
    # beyond the top of the wall's surface the distance is to its end, not to its infinite extension
    above = t.world_point(1.5 - 0.184, 1.5)
    assert t.height_above(1, above) == pytest.approx(0.184) and t.segment_distance(1, above) == pytest.approx(math.hypot(0.184, 0.5))


def test_an_overhang_needs_the_thrusters_only_when_the_robot_sinks() -> None:
    p = load_params()
    press = press_capacity(np.linalg.pinv(thrust_matrix(p))[:, 1], p.thrusters.limit)
    assert press > 4 * p.thrusters.limit * 0.9  # four vertical thrusters, nearly all along the pressing axis
    g, b = p.weight, p.buoyancy
    assert overhang_pull(0.0, g, b) == pytest.approx(b - g)  # the buoyant robot floats off a floor
    assert overhang_pull(math.pi, g, b) == pytest.approx(g - b)  # and up against a ceiling
    t = Terrain((Plane(0.0, 0.0, 0.6, length=2.0), Plane(math.pi / 2, 2.0, 0.6, length=1.0), Plane(2.0, 2.0, 0.6, 1.0)))
    check_robot(t, "x.yaml", p.hip_span, press, g, b, 6 * p.allocation.min_normal_force)
    with pytest.raises(ScenarioError, match=r"planes\[2\].pitch_deg.*more than the thrusters'"):
        check_robot(t, "x.yaml", p.hip_span, press, 20 * g, b, 6 * p.allocation.min_normal_force)  # a sinking robot


def test_a_plane_between_two_edges_shorter_than_the_hip_span_is_named() -> None:
    p = load_params()
    t = Terrain((Plane(0.0, 0.0, 0.6, length=2.0), Plane(0.5, 2.0, 0.6, length=0.3), Plane(0.0, 2.3, 0.6)))
    with pytest.raises(ScenarioError, match=r"planes\[1\].length.*shorter than the hip span L = 0.44 m"):
        check_robot(t, "x.yaml", p.hip_span, 100.0, p.weight, p.buoyancy, 0.0)


@pytest.mark.parametrize("name", ["wall_top", "up_and_down", "turned_wall", "swim_to_wall", "overhang"])
def test_the_shipped_scenarios_beyond_the_paper_load(name: str, tmp_path: Path) -> None:
    s = load_scenario(name)
    assert s.planes[0].pitch == 0.0 and s.expect
    assert all(abs(b.pitch - a.pitch) <= math.pi / 2 + 1e-12 for a, b in zip(s.planes, s.planes[1:]))
