"""The MJCF's planes (huhr_sim_bridge.mjcf, huhr_core.terrain): infinite planes where every edge is
concave, boxes cut at their edges otherwise, each surface where the scenario puts it (rays cast in
the compiled model)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_sim_bridge.mjcf import LEG_PLANE_GROUP, build_mjcf


def _model(name: str) -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = mujoco.MjModel.from_xml_string(build_mjcf(load_params(), load_scenario(name).terrain))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def _ray(model: mujoco.MjModel, data: mujoco.MjData, origin, direction) -> tuple[float, int]:
    """Distance along the unit ``direction`` to the first plane geom, and which."""
    geomid = np.zeros(1, dtype=np.int32)
    groups = np.zeros(6, dtype=np.uint8)
    groups[0] = 1  # the planes are in geom group 0; the robot's geoms too, but rays start clear of it
    body = model.body("base_link").id
    d = mujoco.mj_ray(model, data, np.asarray(origin, float), np.asarray(direction, float), groups, 1, body, geomid)
    return float(d), int(geomid[0])


def test_concave_profiles_are_infinite_planes_and_the_others_boxes() -> None:
    for name, kind in (("paper", mujoco.mjtGeom.mjGEOM_PLANE), ("ramp_then_wall", mujoco.mjtGeom.mjGEOM_PLANE),
                       ("turned_wall", mujoco.mjtGeom.mjGEOM_PLANE), ("wall_top", mujoco.mjtGeom.mjGEOM_BOX),
                       ("up_and_down", mujoco.mjtGeom.mjGEOM_BOX)):
        model, _ = _model(name)
        planes = [g for g in range(model.ngeom) if model.geom(g).name.startswith("plane_")]
        assert len(planes) == len(load_scenario(name).planes)
        assert all(model.geom_type[g] == kind and model.geom_conaffinity[g] == LEG_PLANE_GROUP for g in planes), name


def test_the_wall_tops_surfaces_are_where_the_scenario_puts_them() -> None:
    model, data = _model("wall_top")
    t = load_scenario("wall_top").terrain
    # from above the top (s = 2.5 m, past the wall's box, 0.5 m thick), down: the top at z = 1 m, plane 2
    d, g = _ray(model, data, [2.5, 0.0, 3.0], [0.0, 0.0, -1.0])
    assert (d, model.geom(g).name) == (pytest.approx(2.0, abs=1e-9), "plane_2")
    # in front of the wall, toward it: its face at s = 1.5 m, plane 1, below its top only
    d, g = _ray(model, data, [0.5, 0.0, 0.6], [1.0, 0.0, 0.0])
    assert (d, model.geom(g).name) == (pytest.approx(1.0, abs=1e-9), "plane_1")
    # above the wall's top edge, toward +x, the ray passes over the top: nothing
    assert _ray(model, data, [0.5, 0.0, 1.05], [1.0, 0.0, 0.0])[0] == -1.0
    # down onto the floor in front of the wall
    d, g = _ray(model, data, [1.0, 0.0, 0.5], [0.0, 0.0, -1.0])
    assert (d, model.geom(g).name) == (pytest.approx(0.5, abs=1e-9), "plane_0")
    assert t.planes[2].height == pytest.approx(1.0)


def test_down_the_ramp_the_surface_falls_at_its_pitch() -> None:
    model, data = _model("up_and_down")
    t = load_scenario("up_and_down").terrain
    ramp = t.planes[3]
    s = ramp.start + 0.5 * ramp.length * math.cos(ramp.pitch)  # halfway down the ramp
    z = ramp.height + 0.5 * ramp.length * math.sin(ramp.pitch)
    d, g = _ray(model, data, [s, 0.0, z + 1.0], [0.0, 0.0, -1.0])
    assert (d, model.geom(g).name) == (pytest.approx(1.0, abs=1e-9), "plane_3")
