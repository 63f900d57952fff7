"""The MJCF of HUHR, generated from the one parameter file and a scenario.

Nothing here is a number of its own: sizes, masses, limits, positions and directions come from
huhr_core.params and huhr_core.geometry (converted to REP-103 by huhr_core.frames), the planes
from the scenario, and any difference of the simulated robot from the file from its plant
(huhr_sim_bridge.plant; none by default). Layout, in the Menagerie style: default classes (``hull``, ``leg``,
``plane``, ``hip``, ``thruster``), named bodies ``base_link`` and ``leg_1`` .. ``leg_6``, hinges
``hip_1`` .. ``hip_6``, sites ``imu``, ``center_of_buoyancy``, ``range_sensor``, ``T1`` .. ``T8``,
and named sensors and actuators.

C-leg: a semicircular arc of radius l_r with the hip S at one end, built as a chain of
``legs.segments`` capsules (convex, so MuJoCo does not fill a concave mesh). The hinge axis is
base_link +y; the body is built in the q = pi pose (diameter SM pointing down, arc bulging
backwards), so the paper's hip angle is q = qpos + pi. Legs collide with the planes only, never
with each other or the hull (mujoco-feasibility: same-side legs would jam).

Planes: where every edge is concave (the pitch rises from plane to plane, the paper's case) and the
last plane is open-ended, the free space is the intersection of the half-spaces above the planes,
so each plane is an infinite MuJoCo plane through the line where it begins: MuJoCo's analytic
plane contact. Otherwise (a convex edge, a plane that ends) each plane is a box whose top face is
its finite surface, from the line where it begins to where the next begins (huhr_core.terrain
.plane_box): at a concave edge two boxes overlap inside the material, at a convex edge their top
faces meet at the edge and a wedge below it stays empty, out of reach. Box-capsule contact slips a
little more than plane-capsule contact (the realistic plant's worst stance slip on `paper`, seeds
0-7: 0.053 on boxes, 0.048 on planes), hence planes wherever they are exact. Plane friction wins
over the legs' (geom priority).

Contacts: elliptic friction cones with ``sim.impratio``, so that a loaded leg holds still under
a tangential force inside its cone instead of creeping (pyramidal cones creep by about 2 mm/s at
|f|/N = 0.4 with the default impedance).

Water: MuJoCo's inertia-box fluid model (density, viscosity) with the current as the medium
velocity (``option/wind``), and the ``implicitfast`` integrator. Buoyancy B is the actuator
``buoyancy``: a site actuator at ``center_of_buoyancy`` whose gear is expressed in the world
frame (``refsite``), held at B by the simulator. It acts at r_B, never at the centre of mass, so
it produces the real righting moment (no gravcomp).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from huhr_core import frames
from huhr_core.geometry import N_LEGS, arc_points, hip_positions, thruster_layout
from huhr_core.params import Params
from huhr_core.terrain import Terrain, plane_box
from huhr_sim_bridge.plant import Plant, added_inertia, hull_mass, true_buoyancy

LEG_PLANE_GROUP = 2
"""contype bit of the robot's geoms and conaffinity bit of the planes: robot-plane only."""


def _v(values: Sequence[float]) -> str:
    return " ".join(f"{float(x):.9g}" for x in values)


def initial_height(p: Params) -> float:
    """Height of base_link above a plane when the stance legs stand at q = pi (mid-stance)."""
    return 2.0 * p.legs.radius + p.legs.capsule_radius - p.legs.hip_z


def _hull_inertial(p: Params, plant: Plant) -> str | None:
    """base_link's ``<inertial>`` when the plant changes the hull's mass, inertia or centre of mass
    (else None: MuJoCo takes them from the hull geom, a uniform box of ``hull.mass``). The added
    mass (huhr_sim_bridge.plant) rides on it: its isotropic mass and its moments of inertia, each
    capped where it would break the triangle inequality of a body's inertia (MuJoCo refuses it)."""
    if plant.mass_scale == 1.0 and plant.inertia_scale == (1.0, 1.0, 1.0) and plant.com_offset == (0.0, 0.0, 0.0) \
            and not plant.added_mass:
        return None
    m = hull_mass(p, plant)
    x, y, z = p.hull.size
    box = np.array([y * y + z * z, x * x + z * z, x * x + y * y]) * m / 12.0
    m_a, i_a = added_inertia(p, plant)
    diag = box * np.asarray(plant.inertia_scale) + np.asarray(i_a)
    for c in range(3):  # the water's inertia is not a rigid body's: keep the sum a body's (A + B >= C), capping the excess
        diag[c] = min(diag[c], diag[(c + 1) % 3] + diag[(c + 2) % 3])
    return f'      <inertial pos="{_v(plant.com_offset)}" mass="{m + m_a:.9g}" diaginertia="{_v(diag)}"/>'


def build_mjcf(
    p: Params,
    terrain: Terrain,
    current: Sequence[float] = (0.0, 0.0, 0.0),
    plant: Plant | None = None,
) -> str:
    """The MJCF text of the robot on a terrain of finite planes (huhr_core.terrain).

    ``current`` is the water velocity in world frame.
    ``plant``: how the simulated robot differs from ``p`` (huhr_sim_bridge.plant; default: not at all).
    """
    plant = plant or Plant()
    legs, hull, motor = p.legs, p.hull, p.hip_motor
    seg_mass = legs.mass / legs.segments
    sim = p.sim
    out: list[str] = []
    add = out.append
    add('<mujoco model="huhr">')
    add('  <compiler angle="radian" autolimits="true"/>')
    add(
        f'  <option timestep="{sim.timestep:.9g}" integrator="implicitfast" cone="elliptic" impratio="{sim.impratio:.9g}"'
        f' gravity="0 0 {-p.hydro.gravity:.9g}"'
        f' density="{p.hydro.water_density:.9g}" viscosity="{p.hydro.water_viscosity:.9g}" wind="{_v(current)}"/>'
    )
    add('  <visual><global offwidth="640" offheight="480"/></visual>')
    add("  <default>")
    add(f'    <default class="hull"><geom type="box" contype="{LEG_PLANE_GROUP}" conaffinity="0" rgba="0.9 0.6 0.1 1"/></default>')
    add(
        f'    <default class="leg"><geom type="capsule" size="{legs.capsule_radius:.9g}" contype="{LEG_PLANE_GROUP}"'
        f' conaffinity="0" condim="3" mass="{seg_mass:.9g}" rgba="0.2 0.2 0.2 1"/></default>'
    )
    add(
        f'    <default class="plane"><geom contype="0" conaffinity="{LEG_PLANE_GROUP}" condim="3"'
        ' priority="1" rgba="0.5 0.6 0.7 1"/></default>'
    )
    add(
        f'    <default class="hip"><joint type="hinge" axis="0 1 0" damping="{motor.damping:.9g}"'
        f' armature="{motor.armature:.9g}"/></default>'
    )
    add('    <default class="thruster"><site type="cylinder" size="0.02 0.01" rgba="0.1 0.4 0.9 1"/></default>')
    add("  </default>")
    add("  <worldbody>")
    add('    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true"/>')
    add('    <site name="world_origin" size="0.01"/>')
    exact = all(terrain.change(k) > 0.0 for k in range(len(terrain.planes) - 1)) and not math.isfinite(terrain.planes[-1].length)
    for k, plane in enumerate(terrain.planes):
        friction = f' friction="{plane.mu * plant.friction_scale:.9g} {sim.friction_torsion:.9g} {sim.friction_rolling:.9g}"/>'
        if exact:  # every edge concave: the half-spaces above the infinite planes are the free space
            start = terrain.world_point(plane.start, plane.height)
            add(f'    <geom name="plane_{k}" class="plane" type="plane" size="20 20 0.1" pos="{_v(start)}"'
                f' zaxis="{_v(terrain.world_normal(k))}"' + friction)
        else:
            centre, half = plane_box(terrain, k)
            add(f'    <geom name="plane_{k}" class="plane" type="box" size="{_v(half)}" pos="{_v(centre)}"'
                f' xyaxes="{_v(terrain.world_direction(k))} {_v(terrain.lateral)}"' + friction)
    m_added = added_inertia(p, plant)[0]
    # the water that moves with the hull has no weight in water: gravcomp lifts exactly its share of
    # base_link's mass, at base_link's centre of mass (where MuJoCo applies gravity too)
    gravcomp = f' gravcomp="{m_added / (hull_mass(p, plant) + m_added):.9g}"' if m_added else ""
    add(f'    <body name="base_link" pos="0 0 {initial_height(p):.9g}"{gravcomp}>')
    add('      <freejoint name="root"/>')
    fluid = ' fluidshape="ellipsoid"' if plant.added_mass else ""
    add(f'      <geom name="hull" class="hull" size="{_v(np.asarray(hull.size) / 2)}" mass="{hull.mass:.9g}"{fluid}/>')
    inertial = _hull_inertial(p, plant)
    if inertial:
        add(inertial)
    add('      <site name="imu" size="0.01"/>')
    r_b = np.asarray(p.hydro.center_of_buoyancy) + np.asarray(plant.cob_offset)
    add(f'      <site name="center_of_buoyancy" pos="{_v(r_b)}" size="0.012" rgba="0 1 0 1"/>')
    add('      <site name="range_sensor" zaxis="1 0 0" size="0.01"/>')
    add(f'      <site name="depth_sensor" pos="{_v(p.sensors.depth_sensor_position)}" size="0.01" rgba="1 0 1 1"/>')
    layout = thruster_layout(p)
    for j, (pos, d) in enumerate(zip(frames.vector_to_ros(layout.positions), frames.vector_to_ros(layout.directions))):
        add(f'      <site name="T{j + 1}" class="thruster" pos="{_v(pos)}" zaxis="{_v(d)}"/>')
    pts = arc_points(legs.radius, legs.segments)
    for i, hip in enumerate(frames.vector_to_ros(hip_positions(p))):
        add(f'      <body name="leg_{i + 1}" pos="{_v(hip)}">')
        add(f'        <joint name="hip_{i + 1}" class="hip"/>')
        for s in range(legs.segments):
            add(f'        <geom name="leg_{i + 1}_seg_{s}" class="leg" fromto="{_v(pts[s])} {_v(pts[s + 1])}"/>')
        add("      </body>")
    add("    </body>")
    add("  </worldbody>")
    add("  <actuator>")
    for i in range(N_LEGS):
        add(f'    <motor name="hip_{i + 1}_motor" joint="hip_{i + 1}" ctrlrange="{-motor.effort_limit:.9g} {motor.effort_limit:.9g}"/>')
    lag = p.thrusters.time_constant if plant.time_constant is None else plant.time_constant
    dyn = f' dyntype="filterexact" dynprm="{lag:.9g}"' if lag > 0 else ""
    for j in range(len(layout.positions)):
        add(
            f'    <general name="T{j + 1}_thrust" site="T{j + 1}" gear="0 0 {plant.thrust_gain[j]:.9g} 0 0 0"{dyn}'
            f' ctrlrange="{-p.thrusters.limit:.9g} {p.thrusters.limit:.9g}"/>'
        )
    # Buoyancy: a constant force B along world +z (refsite = world) acting at the centre of
    # buoyancy, so MuJoCo applies it and its righting moment inside every physics step.
    add(
        f'    <general name="buoyancy" site="center_of_buoyancy" refsite="world_origin" gear="0 0 1 0 0 0"'
        f' ctrlrange="0 {2 * true_buoyancy(p, plant):.9g}"/>'
    )
    add("  </actuator>")
    add("  <sensor>")
    add('    <framequat name="imu_orientation" objtype="site" objname="imu"/>')
    add('    <gyro name="imu_gyro" site="imu"/>')
    add('    <accelerometer name="imu_accel" site="imu"/>')
    for i in range(N_LEGS):
        add(f'    <jointpos name="hip_{i + 1}_pos" joint="hip_{i + 1}"/>')
        add(f'    <jointvel name="hip_{i + 1}_vel" joint="hip_{i + 1}"/>')
    add('    <rangefinder name="wall_range" site="range_sensor"/>')
    add('    <framepos name="gt_position" objtype="body" objname="base_link"/>')
    add('    <framelinvel name="gt_linvel" objtype="body" objname="base_link"/>')
    add("  </sensor>")
    add("</mujoco>")
    return "\n".join(out) + "\n"


