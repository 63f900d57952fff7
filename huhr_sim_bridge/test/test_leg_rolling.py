"""(2) against the simulated semicircle: one C-leg of the MJCF rolling on a plane.

The leg is the MJCF's (huhr_sim_bridge.mjcf): ``legs.segments`` capsules of radius
``legs.capsule_radius`` along huhr_core.geometry.arc_points(``legs.radius``). Its hip rides on a
carriage that slides along and normal to the plane but cannot turn (the body kept level, Fig. 5);
the carriage's weight presses the leg on the plane, and a stiff position servo turns the hip
slowly through one stance, q from pi - theta_s / 2 to pi + theta_s / 2 (Sec. II-B). The
carriage's travel is the hip's l_x and l_y of (2).

Tolerances. The capsule chain rolls like the polygon of its arc points, offset by r_c: while the
arc rolls, the hip rides up to l_r (1 - cos(pi / (2 segments))) lower than on the smooth arc
(1.06 mm with 10 segments), and the stride is 0.12 mm short of the smooth arc's at theta_s = 0.78
rad (src/huhr_core/test/test_leg_rolling_geometry.py computes both); at q = pi and on the tip
the chain is exact. The soft contact sinks the leg about 0.4 mm into the plane under the
carriage's weight, and MuJoCo's soft friction lets the contact creep by up to 0.3 mm and back
over the stance. Hence SINK_TOL = 0.6 mm on the heights where the chain is exact (l_y, the height
at q = pi), SINK_TOL plus the polygon's sag along the whole path, and 0.5 mm on the travel; the
thickness term theta_s r_c (9.4 mm at 0.78 rad) and the hip's excursion l_y (12.9 mm) are many
times these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
import pytest

from huhr_core.geometry import arc_points
from huhr_core.leg import capsule_hip_displacement, hip_displacement, hip_on_plane
from huhr_core.params import Params, load_params

CARRIAGE_MASS = 2.0
"""kg: the load on the leg (about 20 N), chosen: enough to keep the leg on the plane against the servo."""
SLIDE_DAMPING = 2.0
"""N s/m on the carriage's slides, chosen: settles its bounce on the soft contact within SETTLE_S."""
FRICTION = 1.0
"""chosen: ample for the slow stance (the servo's torque needs |f| / N below 0.1), so the leg rolls without slip."""
SETTLE_S, STANCE_S = 0.3, 2.0
"""s: the leg settles on the plane at position 1, then turns through the stance (quasi-static, a
smooth start and stop) and settles again at position 2 for SETTLE_S."""
KP, KV = 2000.0, 2.0
"""N m/rad, N m s/rad: the stiff servo that turns the hip (its lag under the load stays below 1 mrad); a
larger kv makes MuJoCo's soft friction creep (5 mm over the stance at kv = 40)."""
SINK_TOL, TRAVEL_TOL = 0.6e-3, 0.5e-3
"""m: see the module note."""


def path_height_tol(p: Params) -> float:
    """m: SINK_TOL plus the sag of the capsule chain below the smooth arc (module note)."""
    return SINK_TOL + p.legs.radius * (1.0 - math.cos(0.5 * math.pi / p.legs.segments))


def one_leg_mjcf(p: Params, r_c: float) -> str:
    """A plane, a carriage on slides x (along) and z (normal), and the C-leg on a hinge about +y."""
    pts = arc_points(p.legs.radius, p.legs.segments)
    segs = "\n".join(
        f'        <geom type="capsule" size="{r_c:.9g}" fromto="{" ".join(f"{v:.9g}" for v in (*pts[s], *pts[s + 1]))}"/>'
        for s in range(p.legs.segments)
    )
    return f"""<mujoco model="one_leg">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{p.sim.timestep:.9g}" integrator="implicitfast" cone="elliptic" impratio="{p.sim.impratio:.9g}"/>
  <worldbody>
    <geom name="plane" type="plane" size="5 5 0.1" friction="{FRICTION} {p.sim.friction_torsion:.9g} {p.sim.friction_rolling:.9g}"/>
    <body name="carriage" pos="0 0 {p.leg_reach:.9g}">
      <joint name="along" type="slide" axis="1 0 0" damping="{SLIDE_DAMPING}"/>
      <joint name="normal" type="slide" axis="0 0 1" damping="{SLIDE_DAMPING}"/>
      <geom type="sphere" size="0.01" mass="{CARRIAGE_MASS}" contype="0" conaffinity="0"/>
      <body name="leg">
        <joint name="hip" type="hinge" axis="0 1 0" damping="{p.hip_motor.damping:.9g}" armature="{p.hip_motor.armature:.9g}"/>
        <inertial pos="0 0 {-p.legs.radius:.9g}" mass="{p.legs.mass:.9g}" diaginertia="1e-3 1e-3 1e-3"/>
{segs}
      </body>
    </body>
  </worldbody>
  <actuator><position joint="hip" kp="{KP}" kv="{KV}"/></actuator>
</mujoco>
"""


@dataclass
class Stance:
    phi: np.ndarray  # leg angle q - pi, rad
    x: np.ndarray  # hip travel along the plane from position 1, m
    h: np.ndarray  # hip height above the plane, m
    tip_contact: np.ndarray  # the leg touches the plane within r_c of its tip
    creep: float  # the largest distance the leg's contact point has slid along the plane, m


def roll_stance(p: Params, theta_s: float, r_c: float) -> Stance:
    model = mujoco.MjModel.from_xml_string(one_leg_mjcf(p, r_c))
    data = mujoco.MjData(model)
    start = -0.5 * theta_s
    data.qpos[:] = [0.0, hip_on_plane(start, p.legs.radius, r_c)[1] - p.leg_reach, start]
    data.ctrl[0] = start
    for _ in range(int(SETTLE_S / model.opt.timestep)):
        mujoco.mj_step(model, data)
    x0 = data.qpos[0]
    tip_local = arc_points(p.legs.radius, p.legs.segments)[-1]
    leg = model.body("leg").id
    phi, x, h, tip, slid, creep = [], [], [], [], 0.0, 0.0
    steps, hold = int(STANCE_S / model.opt.timestep), int(SETTLE_S / model.opt.timestep)
    for k in range(steps + hold + 1):
        data.ctrl[0] = start + theta_s * 0.5 * (1.0 - math.cos(math.pi * min(k / steps, 1.0)))
        mujoco.mj_step(model, data)
        phi.append(data.qpos[2])
        x.append(data.qpos[0] - x0)
        h.append(data.xpos[leg][2])
        tip_world = data.xmat[leg].reshape(3, 3) @ tip_local + data.xpos[leg]
        tip.append(data.ncon > 0 and all(np.linalg.norm(data.contact[i].pos - tip_world) < 1.5 * r_c for i in range(data.ncon)))
        if data.ncon:
            # velocity of the leg's material point at the contact: carriage velocity + omega x r
            r = data.contact[0].pos - data.xpos[leg]
            v = np.array([data.qvel[0], 0.0, data.qvel[1]]) + np.cross([0.0, data.qvel[2], 0.0], r)
            slid += v[0] * model.opt.timestep
            creep = max(creep, abs(slid))
    return Stance(np.array(phi), np.array(x), np.array(h), np.array(tip), creep)


@pytest.fixture(scope="module")
def params() -> Params:
    return load_params()


@pytest.fixture(scope="module")
def paper_stance(params: Params) -> Stance:
    return roll_stance(params, params.gait.theta_s0, params.legs.capsule_radius)


def test_the_leg_reaches_its_stance_end_without_slip(params: Params, paper_stance: Stance) -> None:
    assert paper_stance.phi[-1] == pytest.approx(0.5 * params.gait.theta_s0, abs=0.01)
    assert paper_stance.creep < 0.5e-3  # m, against a stride of 141 mm


def test_the_simulated_stride_is_eq2_plus_the_thickness(params: Params, paper_stance: Stance) -> None:
    theta_s, l_r, r_c = params.gait.theta_s0, params.legs.radius, params.legs.capsule_radius
    l_x, l_y = capsule_hip_displacement(theta_s, l_r, r_c)
    assert paper_stance.x[-1] == pytest.approx(l_x, abs=TRAVEL_TOL)
    assert paper_stance.h.max() - paper_stance.h.min() == pytest.approx(l_y, abs=SINK_TOL)
    # (2) as printed misses the thickness term theta_s r_c, far outside the tolerance
    assert paper_stance.x[-1] - hip_displacement(theta_s, l_r)[0] == pytest.approx(theta_s * r_c, abs=TRAVEL_TOL)


def test_the_hip_stands_2_lr_plus_rc_high_at_q_pi(params: Params, paper_stance: Stance) -> None:
    mid = int(np.argmin(np.abs(paper_stance.phi)))
    assert paper_stance.h[mid] == pytest.approx(params.leg_reach, abs=SINK_TOL)
    assert paper_stance.h.max() == pytest.approx(params.leg_reach, abs=SINK_TOL)


def test_the_hip_follows_the_rolling_path(params: Params, paper_stance: Stance) -> None:
    l_r, r_c = params.legs.radius, params.legs.capsule_radius
    x_ref = np.array([hip_on_plane(f, l_r, r_c)[0] for f in paper_stance.phi])
    h_ref = np.array([hip_on_plane(f, l_r, r_c)[1] for f in paper_stance.phi])
    x_start = hip_on_plane(paper_stance.phi[0], l_r, r_c)[0]
    np.testing.assert_allclose(paper_stance.x, x_ref - x_start, atol=TRAVEL_TOL)
    np.testing.assert_allclose(paper_stance.h, h_ref, atol=path_height_tol(params))


def test_the_leg_stands_on_its_arc_before_q_pi_and_on_its_tip_after(params: Params, paper_stance: Stance) -> None:
    # the last capsule lies flat on the plane at phi = -pi / (2 segments): the chain's tip takes over there
    edge = -0.5 * math.pi / params.legs.segments
    before = paper_stance.phi < edge - 0.02
    after = paper_stance.phi > 0.02
    assert before.sum() > 100 and after.sum() > 100
    assert not paper_stance.tip_contact[before].any()
    assert paper_stance.tip_contact[after].all()


def test_a_thin_leg_rolls_by_eq2_as_printed(params: Params) -> None:
    theta_s, l_r, r_thin = params.gait.theta_s0, params.legs.radius, 1e-3
    thin = roll_stance(params, theta_s, r_thin)
    l_x, l_y = hip_displacement(theta_s, l_r)
    assert thin.x[-1] == pytest.approx(l_x, abs=TRAVEL_TOL + theta_s * r_thin)  # 0.8 mm of it the thin leg's thickness
    assert thin.h.max() - thin.h.min() == pytest.approx(l_y, abs=SINK_TOL)
    assert thin.h.max() == pytest.approx(2.0 * l_r + r_thin, abs=SINK_TOL)
