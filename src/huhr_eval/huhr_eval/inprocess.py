"""The in-process reference loop: huhr_core's controller closing the loop on HuhrSim, no DDS.

The same logic the nodes run (GaitPlanner, pd_torque, ThrustPlanner, ModeSwitcher), in one
process and in the order the topics carry it, with the controller reading only the sensors
(IMU, encoders, range). Ground truth is recorded for evaluation. It is the tuning bench and the
performance reference of the node set.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from huhr_core.allocation import ThrustPlanner
from huhr_core.attitude import attitude_from_matrix, body_attitude, heading_rate
from huhr_core.depth import DepthModel
from huhr_core.errors import ScenarioError
from huhr_core.mode import SWIM, TRANSITION, ModeSwitcher
from huhr_core.params import Params
from huhr_core.pd import pd_torque
from huhr_core.planner import GaitPlanner
from huhr_core.scenario import Scenario
from huhr_core.swim import SwimController, phase_and_target
from huhr_sim_bridge.plant import Plant
from huhr_sim_bridge.sim import HuhrSim


@dataclass
class Trace:
    """Per control step records of a run (arrays after ``finish``)."""

    t: list = field(default_factory=list)
    position: list = field(default_factory=list)
    orientation: list = field(default_factory=list)
    pitch: list = field(default_factory=list)
    heading: list = field(default_factory=list)
    desired_yaw: list = field(default_factory=list)
    leg_wall_pitch: list = field(default_factory=list)
    tangential_force: list = field(default_factory=list)
    mode: list = field(default_factory=list)
    wall_index: list = field(default_factory=list)
    q_desired: list = field(default_factory=list)
    stance: list = field(default_factory=list)
    q: list = field(default_factory=list)
    effort: list = field(default_factory=list)
    thrust: list = field(default_factory=list)
    saturated: list = field(default_factory=list)
    in_contact: list = field(default_factory=list)
    normal_force: list = field(default_factory=list)
    slip: list = field(default_factory=list)

    def finish(self) -> Trace:
        for name in self.__dataclass_fields__:
            setattr(self, name, np.asarray(getattr(self, name)))
        return self


def run(params: Params, scenario: Scenario, duration: float | None = None, seed: int | None = None, use_range: bool = True,
        plant: Plant | None = None) -> Trace:
    """Run the closed loop for ``duration`` sim seconds (default: the scenario's); ``seed``
    defaults to the scenario's. Operator yaw commands are applied at their times. ``use_range``
    False: no range sensor (c1 from the pitch rise, Sec. IV); with one, the parameter
    ``switching.use_range`` 0 has the mode switcher leave its readings unused, as the node does,
    so that the sensors' noise is drawn as on the stack. ``plant``: the simulated robot's
    differences from ``params`` (huhr_sim_bridge.plant; default none); the controller sees
    ``params`` only."""
    if scenario.swim is not None and not use_range:
        raise ScenarioError(scenario.source, "swim", "needs the range sensor: its landing starts on the range (run it with one)")
    sim = HuhrSim.from_scenario(params, scenario, seed=seed, plant=plant)
    switcher = ModeSwitcher(params, scenario.pitches, scenario.swim)
    planner = GaitPlanner(params)
    thrusts = ThrustPlanner(params)
    swimmer = SwimController(params) if scenario.swim else None
    depth = DepthModel.from_params(params)
    m = params.hip_motor
    trace = Trace()
    steps = int(round((duration if duration is not None else scenario.duration) / params.control.period))
    period_ns = round(params.control.period * 1e9)
    for k in range(steps):
        t = k * period_ns / 1e9  # exact stamps, as the bridge counts them (not the summed sim.time)
        imu, joints = sim.imu(), sim.joints()
        rng = sim.wall_distance().range if use_range else None
        pressure = sim.depth().pressure  # every step, as the bridge publishes it (its own noise stream)
        level = body_attitude(imu.orientation_xyzw, 0.0, scenario.turn, switcher.past_vertical)
        pitch_now = level.pitch
        mode = switcher.update(t, pitch_now, rng)
        transition = mode.mode == TRANSITION
        # the cpg and the allocator measure the pitch with the mode's past_vertical (their GaitMode), as the nodes do
        ref = mode.reference_pitch(attitude_from_matrix(level.matrix, 0.0, mode.past_vertical).pitch)
        att = attitude_from_matrix(level.matrix, ref, mode.past_vertical)
        desired = scenario.desired_yaw_at(t)
        if mode.mode == SWIM and swimmer is not None:
            phase, target = phase_and_target(mode.c1, mode.wall_pitch)
            z = depth.base_z(pressure, imu.orientation_xyzw)
            out = swimmer.update(t, phase, level, imu.angular_velocity, z, math.inf if rng is None else rng, target, desired,
                                 joints.position)
            cpg = planner.swim(t, swimmer.hip_targets(phase), mode.leg_wall_pitch)
            tau = pd_torque(cpg.position, cpg.velocity, joints.position, joints.velocity, m.kp, m.kd, m.effort_limit)
            alloc = out
        else:
            rate = heading_rate(att.matrix, imu.angular_velocity, ref)
            cpg = planner.update(t, att.pitch, att.heading, desired, transition, mode.leg_wall_pitch, mode.from_pitch, rate)
            tau = pd_torque(cpg.position, cpg.velocity, joints.position, joints.velocity, m.kp, m.kd, m.effort_limit)
            alloc = thrusts.update(tau, joints.position, cpg.stance, att, mode.leg_wall_pitch, transition, cpg.heading_error,
                                   mode.wall_pitch - mode.from_pitch)
        sim.apply_efforts(tau)
        sim.apply_thrust(alloc.thrust)
        gt, contacts = sim.ground_truth(), sim.leg_contacts()
        trace.t.append(t)
        trace.position.append(gt.position)
        trace.orientation.append(gt.orientation_xyzw)
        trace.pitch.append(att.pitch)
        trace.heading.append(att.heading)
        trace.desired_yaw.append(desired)
        trace.leg_wall_pitch.append(mode.leg_wall_pitch)
        trace.tangential_force.append(contacts.tangential_force)
        trace.mode.append(mode.mode)
        trace.wall_index.append(mode.wall_index)
        trace.q_desired.append(cpg.position)
        trace.stance.append(cpg.stance)
        trace.q.append(joints.position)
        trace.effort.append(tau)
        trace.thrust.append(alloc.thrust)
        trace.saturated.append(alloc.saturated)
        trace.in_contact.append(contacts.in_contact)
        trace.normal_force.append(contacts.normal_force)
        trace.slip.append(contacts.slip_speed)
        sim.step()
    return trace.finish()
