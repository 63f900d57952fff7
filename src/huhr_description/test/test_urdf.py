"""The URDF: ROS's parser reads it, and MuJoCo compiles it into the simulator's robot.

The simulator's robot is huhr_sim_bridge.mjcf's MJCF of the same parameter file; the URDF's hips,
legs, sensor and thruster frames, and masses agree with it to 1e-9, with the URDF's joint at the
paper's hip angle q and the MJCF's at qpos = q - pi. MuJoCo's URDF importer fuses fixed joints
into their parent unless told not to: the test adds ``<mujoco><compiler fusestatic="false"/></mujoco>``
to the text it compiles (the shipped URDF stays plain URDF, which ROS's parser reads without
warning an unknown tag). MuJoCo keeps the collision geoms only (discardvisual, its default for a
URDF), which are the legs' cylinders and spheres and the hull's box.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
import urdf_parser_py.xml_reflection as xml_reflection
from urdf_parser_py.urdf import URDF
from urdf_parser_py.xml_reflection import core as xml_core

from huhr_core.command import main_with
from huhr_core.params import PARAMS_ENV, Params, default_params_file, load_params
from huhr_core.terrain import Terrain
from huhr_description.cli import add_parser
from huhr_description.model import HIP_AXIS, axis_rotation, rotation_matrix, sensor_frames
from huhr_description.urdf import build_urdf
from huhr_sim_bridge.mjcf import build_mjcf

TOL = 1e-9
URDF_FILE = Path(__file__).resolve().parents[1] / "urdf" / "huhr.urdf"
SITES = {"imu": "imu", "range_sensor": "range_sensor", "depth_sensor": "depth_sensor", **{f"thruster_{j}": f"T{j}" for j in range(1, 9)}}
"""URDF frame link -> MJCF site."""
LEGS = [f"leg_{i}" for i in range(1, 7)]


@pytest.fixture(scope="module")
def params() -> Params:
    return load_params()


def modified_params_file(tmp: Path) -> Path:
    """The shipped parameter file with other hips and thruster spacings."""
    text = default_params_file().read_text(encoding="utf-8")
    for key, value in {"hip_x": "0.25", "l1": "0.36", "l3": "0.44"}.items():
        text, n = re.subn(rf"(\n\s+{key}:\s*)[0-9.]+", rf"\g<1>{value}", text)
        assert n == 1, key
    path = tmp / "modified.params.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def parse(text: str) -> Any:
    """The URDF as ROS's parser reads it; any warning of the parser (an unknown tag or attribute) fails."""
    def fail(message: str) -> None:
        raise AssertionError(f"urdf_parser_py: {message}")

    modules = (xml_reflection, xml_core)  # urdf_parser_py.urdf calls the package's binding, the reflection core its own
    saved = [m.on_error for m in modules]
    for m in modules:
        m.on_error = fail
    try:
        return URDF.from_xml_string(text)
    finally:
        for m, handler in zip(modules, saved):
            m.on_error = handler


def compile_urdf(text: str) -> mujoco.MjModel:
    tag = '<robot name="huhr">'
    assert tag in text
    return mujoco.MjModel.from_xml_string(text.replace(tag, tag + '<mujoco><compiler fusestatic="false"/></mujoco>', 1))


def compile_mjcf(p: Params) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(build_mjcf(p, Terrain.from_lists([0.0], [0.0], [0.6])))


class Posed:
    """A model at hip angles q (the URDF's joint values; the MJCF's qpos is q - offset), seen from base_link."""

    def __init__(self, model: mujoco.MjModel, q: np.ndarray, offset: float) -> None:
        self.m, self.d = model, mujoco.MjData(model)
        for i, qi in enumerate(q):
            self.d.qpos[model.jnt_qposadr[model.joint(f"hip_{i + 1}").id]] = qi - offset
        mujoco.mj_kinematics(model, self.d)
        mujoco.mj_comPos(model, self.d)
        base = model.body("base_link").id
        self.p0, self.r0 = self.d.xpos[base].copy(), self.d.xmat[base].reshape(3, 3).copy()

    def pos(self, world: np.ndarray) -> np.ndarray:
        return self.r0.T @ (np.asarray(world) - self.p0)

    def rot(self, xmat: np.ndarray) -> np.ndarray:
        return self.r0.T @ np.asarray(xmat).reshape(3, 3)

    def body(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        b = self.m.body(name).id
        return self.pos(self.d.xpos[b]), self.rot(self.d.xmat[b])

    def site(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        s = self.m.site(name).id
        return self.pos(self.d.site_xpos[s]), self.rot(self.d.site_xmat[s])

    def geoms(self, body: str, kind: int) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """(centre, rotation, size) of the body's geoms of one type, in order."""
        b = self.m.body(body).id
        for g in range(self.m.ngeom):
            if self.m.geom_bodyid[g] == b and self.m.geom_type[g] == kind:
                yield self.pos(self.d.geom_xpos[g]), self.rot(self.d.geom_xmat[g]), self.m.geom_size[g].copy()

    def inertia(self, body: str) -> tuple[float, np.ndarray, np.ndarray]:
        """Mass, centre of mass and inertia tensor about it, in base_link."""
        b = self.m.body(body).id
        r = self.rot(self.d.ximat[b])
        return float(self.m.body_mass[b]), self.pos(self.d.xipos[b]), r @ np.diag(self.m.body_inertia[b]) @ r.T


def assert_agrees_with_mjcf(p: Params, q: np.ndarray) -> None:
    """The URDF of ``p`` at hip angles q is the MJCF of ``p`` at qpos = q - pi, to 1e-9."""
    urdf, mjcf = Posed(compile_urdf(build_urdf(p)), q, 0.0), Posed(compile_mjcf(p), q, math.pi)
    for i, leg in enumerate(LEGS):
        (pu, ru), (pm, rm) = urdf.body(leg), mjcf.body(leg)
        np.testing.assert_allclose(pu, pm, atol=TOL, err_msg=f"{leg} position")
        # the link frame at q is the MJCF's leg body (built at q = pi, posed at q - pi) turned by pi about the hinge
        np.testing.assert_allclose(ru, rm @ axis_rotation(HIP_AXIS, math.pi), atol=TOL, err_msg=f"{leg} rotation")
        ju, jm = urdf.m.joint(f"hip_{i + 1}"), mjcf.m.joint(f"hip_{i + 1}")
        np.testing.assert_allclose(urdf.r0.T @ urdf.d.xaxis[ju.id], mjcf.r0.T @ mjcf.d.xaxis[jm.id], atol=TOL, err_msg=f"hip_{i + 1} axis")
        assert urdf.m.jnt_type[ju.id] == mjcf.m.jnt_type[jm.id] == mujoco.mjtJoint.mjJNT_HINGE
        assert urdf.m.dof_damping[ju.dofadr[0]] == pytest.approx(mjcf.m.dof_damping[jm.dofadr[0]], abs=TOL)
        # the leg's chain: URDF cylinders are the MJCF's capsules, its spheres their ends
        capsules = list(mjcf.geoms(leg, mujoco.mjtGeom.mjGEOM_CAPSULE))
        cylinders = list(urdf.geoms(leg, mujoco.mjtGeom.mjGEOM_CYLINDER))
        spheres = list(urdf.geoms(leg, mujoco.mjtGeom.mjGEOM_SPHERE))
        assert len(capsules) == len(cylinders) == p.legs.segments and len(spheres) == p.legs.segments + 1
        for s, ((cu, ru, su), (cm, rm, sm)) in enumerate(zip(cylinders, capsules)):
            np.testing.assert_allclose(cu, cm, atol=TOL, err_msg=f"{leg} segment {s} centre")
            np.testing.assert_allclose(su[:2], sm[:2], atol=TOL, err_msg=f"{leg} segment {s} radius, half-length")
            # the arc's points: the capsule's two ends (MuJoCo's fromto frame has z from the end to the start), which
            # the URDF's spheres close, from the hip outwards
            ends = [cm + sm[1] * rm[:, 2], cm - sm[1] * rm[:, 2]]
            for end, sign in ((s, -1.0), (s + 1, 1.0)):
                np.testing.assert_allclose(cu + sign * su[1] * ru[:, 2], ends[end - s], atol=TOL, err_msg=f"{leg} point {end}")
                np.testing.assert_allclose(spheres[end][0], ends[end - s], atol=TOL, err_msg=f"{leg} point {end}")
        mu, cu, iu = urdf.inertia(leg)
        mm, cm, im = mjcf.inertia(leg)
        assert mu == pytest.approx(mm, abs=TOL) and mu == pytest.approx(p.legs.mass, abs=TOL)
        np.testing.assert_allclose(cu, cm, atol=TOL, err_msg=f"{leg} centre of mass")
        np.testing.assert_allclose(iu, im, atol=TOL * 1e-3, err_msg=f"{leg} inertia")  # ~1e-3 kg m^2: 1e-12 is 1e-9 relative
    for link, site in SITES.items():
        pu, ru = urdf.body(link)
        pm, rm = mjcf.site(site)
        np.testing.assert_allclose(pu, pm, atol=TOL, err_msg=f"{link} position")
        np.testing.assert_allclose(ru, rm, atol=TOL, err_msg=f"{link} rotation")
    mu, cu, iu = urdf.inertia("base_link")
    mm, cm, im = mjcf.inertia("base_link")
    assert mu == pytest.approx(mm, abs=TOL) and mu == pytest.approx(p.hull.mass, abs=TOL)
    np.testing.assert_allclose(cu, cm, atol=TOL)
    np.testing.assert_allclose(iu, im, atol=TOL)
    assert urdf.m.body_mass.sum() == pytest.approx(p.total_mass, abs=TOL)


def test_ros_parser_reads_the_tree_and_the_limits(params: Params) -> None:
    robot = parse(build_urdf(params))
    assert robot.name == "huhr" and robot.get_root() == "base_link"
    hips = {j.name: j for j in robot.joints if j.type == "continuous"}
    assert sorted(hips) == [f"hip_{i}" for i in range(1, 7)]
    for i, name in enumerate(sorted(hips), 1):
        j = hips[name]
        assert (j.parent, j.child) == ("base_link", f"leg_{i}")
        assert j.limit.effort == params.hip_motor.effort_limit and j.limit.velocity == params.hip_motor.velocity_limit
        assert j.dynamics.damping == params.hip_motor.damping
        assert j.axis == [0.0, 1.0, 0.0]
    fixed = {j.child: j.parent for j in robot.joints if j.type == "fixed"}
    assert fixed == {name: "base_link" for name in SITES}
    assert len(robot.links) == 1 + 6 + len(SITES)
    masses = {link.name: link.inertial.mass for link in robot.links if link.inertial is not None}
    assert masses == {"base_link": params.hull.mass, **{leg: params.legs.mass for leg in LEGS}}


def test_hips_frames_and_masses_agree_with_the_mjcf(params: Params) -> None:
    assert_agrees_with_mjcf(params, np.full(6, math.pi))


@pytest.mark.parametrize("q", [0.0, 0.7, math.pi / 2, 4.0, 2 * math.pi - 0.3])
def test_legs_at_hip_angle_q_are_the_mjcfs_at_q_minus_pi(params: Params, q: float) -> None:
    assert_agrees_with_mjcf(params, q + 0.1 * np.arange(6))


@pytest.mark.parametrize(("q", "up"), [(math.pi, -1.0), (0.0, 1.0)])
def test_the_diameter_points_down_at_mid_stance_and_up_at_mid_swing(params: Params, q: float, up: float) -> None:
    """The paper's q: at q = pi (mid-stance) the leg's far end is 2 l_r straight below the hip, at q = 0 above it."""
    urdf = Posed(compile_urdf(build_urdf(params)), np.full(6, q), 0.0)
    for leg in LEGS:
        hip, _ = urdf.body(leg)
        far_end = list(urdf.geoms(leg, mujoco.mjtGeom.mjGEOM_SPHERE))[-1][0]
        np.testing.assert_allclose(far_end - hip, [0.0, 0.0, up * 2 * params.legs.radius], atol=TOL)


def test_sensor_frames_are_the_mjcf_sites(params: Params) -> None:
    """model.sensor_frames (which the bag's TF writer takes) is where the MJCF has its sites, in its axes."""
    mjcf = Posed(compile_mjcf(params), np.full(6, math.pi), math.pi)
    frames = sensor_frames(params)
    assert [f.name for f in frames] == list(SITES) and {f.parent for f in frames} == {"base_link"}
    for f in frames:
        pos, rot = mjcf.site(SITES[f.name])
        np.testing.assert_allclose(f.xyz, pos, atol=TOL, err_msg=f.name)
        np.testing.assert_allclose(rotation_matrix(f.quat_xyzw), rot, atol=TOL, err_msg=f.name)
    by_name = {f.name: f for f in frames}
    np.testing.assert_allclose(rotation_matrix(by_name["range_sensor"].quat_xyzw)[:, 2], [1.0, 0.0, 0.0], atol=TOL)
    np.testing.assert_allclose(rotation_matrix(by_name["thruster_1"].quat_xyzw)[:, 2], [0.0, 0.0, -1.0], atol=TOL)


def test_a_modified_parameter_file_moves_the_urdf(tmp_path: Path, params: Params) -> None:
    p = load_params(modified_params_file(tmp_path))
    assert (p.legs.hip_x, p.thrusters.l1, p.thrusters.l3) == (0.25, 0.36, 0.44)
    robot = parse(build_urdf(p))
    origins = {j.name: j.origin.xyz for j in robot.joints}
    assert origins["hip_1"] == [0.25, p.legs.hip_y, p.legs.hip_z] and origins["hip_6"][0] == -0.25
    assert origins["thruster_1_joint"] == [p.thrusters.l2 / 2, 0.18, 0.0]  # T1 front-left: +l2/2, +l1/2
    assert origins["thruster_5_joint"][0] == 0.22  # T5 front: +l3/2
    assert build_urdf(p) != build_urdf(params)
    assert_agrees_with_mjcf(p, 0.5 + np.arange(6))


def test_the_shipped_urdf_is_the_parameter_files(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(PARAMS_ENV, raising=False)
    expected = build_urdf(load_params(default_params_file()))
    assert URDF_FILE.read_text(encoding="utf-8") == expected, (
        f"{URDF_FILE} is not the URDF of {default_params_file()}: regenerate it with "
        "`huhr urdf -o src/huhr_description/urdf/huhr.urdf`"
    )


def test_huhr_urdf_writes_the_file_and_stdout(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = modified_params_file(tmp_path)
    out = tmp_path / "robot.urdf"
    assert main_with([add_parser], ["urdf", "--params", str(source), "-o", str(out)]) == 0
    assert out.read_text(encoding="utf-8") == build_urdf(load_params(source))
    assert capsys.readouterr().out == ""
    assert main_with([add_parser], ["urdf", "--params", str(source)]) == 0
    assert capsys.readouterr().out == out.read_text(encoding="utf-8")


@pytest.mark.parametrize("case", ["missing params", "unwritable output"])
def test_huhr_urdf_bad_input_is_one_line_and_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str) -> None:
    if case == "missing params":
        argv, named = ["urdf", "--params", str(tmp_path / "nope.yaml")], "nope.yaml"
    else:
        argv, named = ["urdf", "-o", str(tmp_path / "no_such_dir" / "robot.urdf")], "no_such_dir"
    assert main_with([add_parser], argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("huhr: error: ") and named in lines[0], captured.err
    assert captured.out == ""
