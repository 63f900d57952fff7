"""Allocation (7), (16), (17): physical meaning on the floor and the wall, and saturation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from huhr_core import frames
from huhr_core.allocation import Allocator, wrench_request
from huhr_core.attitude import Attitude, quaternion_from_attitude
from huhr_core.geometry import TRIPOD_A, thrust_matrix

STANCE_A = np.isin(np.arange(6), TRIPOD_A)


def _request(params, theta: float, phi: float, pitches, transition: bool = False, tau=None):
    tau = np.full(6, 3.0) if tau is None else tau
    return wrench_request(
        tau=tau,
        q=np.full(6, math.pi),
        stance=STANCE_A,
        theta=theta,
        phi=phi,
        leg_wall_pitch=pitches,
        transition=transition,
        l_r=params.legs.radius,
        mu=params.allocation.mu,
        margin=params.allocation.normal_force_margin,
        min_normal_force=params.allocation.min_normal_force,
        k_phi=params.control.k_phi,
        buoyancy=params.buoyancy,
        weight=params.weight,
        r_b=frames.vector_to_paper(params.hydro.center_of_buoyancy),
    )


def _world_force(params, theta: float, thrust: np.ndarray) -> np.ndarray:
    """The force the thrusts produce, in ENU, for a robot at pitch theta facing +x."""
    body_force = frames.vector_to_ros((thrust_matrix(params) @ thrust)[:3])
    q = quaternion_from_attitude(Attitude(roll=0.0, pitch=theta, yaw=0.0))
    return Rotation.from_quat(q).apply(body_force)


def test_on_the_floor_allocation_presses_onto_the_floor(params) -> None:
    alloc = Allocator(thrust_matrix(params), params.thrusters.limit)
    res = alloc.allocate(_request(params, 0.0, 0.0, np.zeros(6)))
    f = _world_force(params, 0.0, res.thrust)
    # three stance legs, each needs margin * (3 / (2 l_r)) / mu N (4), plus the net buoyancy B - G
    a = params.allocation
    per_leg = a.normal_force_margin * (3.0 / (2 * params.legs.radius)) / a.mu
    assert f[2] == pytest.approx(-(3 * per_leg + params.buoyancy - params.weight), rel=1e-9)
    assert abs(f[0]) < 1e-9 and abs(f[1]) < 1e-9
    assert np.all(res.thrust[:4] > 0)  # vertical thrusters push down
    np.testing.assert_allclose(res.unallocated, 0.0, atol=1e-9)


def test_on_a_vertical_wall_allocation_presses_onto_the_wall(params) -> None:
    alloc = Allocator(thrust_matrix(params), params.thrusters.limit)
    theta = math.pi / 2
    res = alloc.allocate(_request(params, theta, 0.0, np.full(6, theta)))
    f = _world_force(params, theta, res.thrust)
    a = params.allocation
    per_leg = a.normal_force_margin * (3.0 / (2 * params.legs.radius)) / a.mu
    # the wall faces -x; pressing onto it is +x. Net buoyancy (B - G, up) is cancelled: f_z < 0.
    assert f[0] == pytest.approx(3 * per_leg, rel=1e-9)
    assert f[2] == pytest.approx(-(params.buoyancy - params.weight), abs=1e-9)
    assert np.all(res.thrust[:4] > 0)


def test_transition_adds_the_roll_moment_of_eq16(params) -> None:
    phi = 0.1
    climb = _request(params, 0.0, phi, np.zeros(6), transition=False)
    trans = _request(params, 0.0, phi, np.zeros(6), transition=True)
    assert trans[3] - climb[3] == pytest.approx(-params.control.k_phi * phi)
    np.testing.assert_allclose(np.delete(trans - climb, 3), 0.0, atol=1e-12)


def test_unconstrained_allocation_is_the_pseudo_inverse(params) -> None:
    c = thrust_matrix(params)
    alloc = Allocator(c, 1e6)
    w = np.array([1.0, -3.0, 0.5, 0.2, -0.1, 0.3])
    res = alloc.allocate(w)
    np.testing.assert_allclose(res.thrust, np.linalg.pinv(c) @ w, atol=1e-12)
    np.testing.assert_allclose(c @ res.thrust, w, atol=1e-12)
    assert not res.saturated.any()


def test_saturation_preserves_direction_and_reports_the_rest(params) -> None:
    c = thrust_matrix(params)
    limit = params.thrusters.limit
    alloc = Allocator(c, limit)
    w = np.array([0.0, -400.0, 0.0, 2.0, 0.0, 1.0])  # far beyond 4 x 40 N of vertical thrust
    res = alloc.allocate(w)
    assert np.all(np.abs(res.thrust) <= limit)
    assert res.saturated.any()
    produced = c @ res.thrust
    force = produced[:3]
    # the force part is scaled as a whole: parallel to the request, same sense
    cos = force @ w[:3] / (np.linalg.norm(force) * np.linalg.norm(w[:3]))
    assert cos == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(res.unallocated, w - produced, atol=1e-9)
    assert np.linalg.norm(res.unallocated) > 0


def test_preset_thrust_on_t3_t4_comes_first(params) -> None:
    c = thrust_matrix(params)
    alloc = Allocator(c, params.thrusters.limit)
    preset = np.zeros(8)
    preset[[2, 3]] = params.allocation.transition_rear_thrust
    res = alloc.allocate(np.zeros(6), preset=preset)
    np.testing.assert_allclose(res.thrust, preset)
    np.testing.assert_allclose(res.requested, c @ preset)


def test_non_finite_requests_are_refused(params) -> None:
    alloc = Allocator(thrust_matrix(params), params.thrusters.limit)
    with pytest.raises(ValueError, match="finite"):
        alloc.allocate([0, float("nan"), 0, 0, 0, 0])
    with pytest.raises(ValueError, match="6 x n"):
        Allocator(np.zeros((5, 8)), 1.0)


def test_random_requests_never_exceed_limits(params) -> None:
    rng = np.random.default_rng(0)
    alloc = Allocator(thrust_matrix(params), params.thrusters.limit)
    for _ in range(500):
        res = alloc.allocate(rng.normal(scale=200.0, size=6))
        assert np.all(np.abs(res.thrust) <= params.thrusters.limit)
        assert np.all(np.isfinite(res.thrust))


def test_hip_reaction_compensation_requests_a_nose_down_pitch_moment(params) -> None:
    tau = np.array([2.0, 1.0, 1.0, 2.0, 2.0, 1.0])
    base = _request(params, 0.0, 0.0, np.zeros(6), tau=tau)
    kwargs = dict(
        tau=tau, q=np.full(6, math.pi), stance=STANCE_A, theta=0.0, phi=0.0, leg_wall_pitch=np.zeros(6),
        transition=False, l_r=params.legs.radius, mu=params.allocation.mu,
        margin=params.allocation.normal_force_margin, min_normal_force=params.allocation.min_normal_force,
        k_phi=params.control.k_phi, buoyancy=params.buoyancy, weight=params.weight,
        r_b=frames.vector_to_paper(params.hydro.center_of_buoyancy),
    )
    comp = wrench_request(**kwargs, hip_reaction_gain=1.0)
    # only the stance legs 1, 4, 5 count; Z_p points right, so -6 N m is nose-down
    np.testing.assert_allclose(comp - base, [0, 0, 0, 0, 0, -6.0], atol=1e-12)


@pytest.mark.parametrize("pitch", [0.0, math.pi / 4, math.pi / 2])
def test_yaw_moment_turns_the_heading_back_about_the_plane_normal(params, pitch: float) -> None:
    """yaw_gain: -gain * heading error about the plane's outward normal, outside transitions only."""
    from huhr_core.attitude import body_attitude

    att = body_attitude(quaternion_from_attitude(Attitude(roll=0.0, pitch=pitch, yaw=0.0)), pitch)
    walls = np.full(6, pitch)
    normals = np.array([att.normal_in_body(pitch)] * 6)
    kwargs = dict(
        tau=np.full(6, 1.0), q=np.full(6, math.pi), stance=STANCE_A, theta=pitch, phi=0.0, leg_wall_pitch=walls,
        l_r=params.legs.radius, mu=params.allocation.mu, margin=params.allocation.normal_force_margin,
        min_normal_force=params.allocation.min_normal_force, k_phi=params.control.k_phi, buoyancy=params.buoyancy,
        weight=params.weight, r_b=frames.vector_to_paper(params.hydro.center_of_buoyancy), up_body=att.up_body,
        leg_normals=normals,
    )
    base = wrench_request(**kwargs, transition=False)
    turned = wrench_request(**kwargs, transition=False, yaw_gain=2.0, heading_error=0.3)
    np.testing.assert_allclose(turned - base, np.concatenate([np.zeros(3), -0.6 * normals[0]]), atol=1e-12)
    np.testing.assert_allclose(normals[0], [0.0, 1.0, 0.0], atol=1e-12)  # flat on its plane: about Y_p (away from it)
    # in REP-103 the moment is about base_link +z: negative for a positive error, so the heading turns back
    assert frames.vector_to_ros((turned - base)[3:])[2] == pytest.approx(-0.6)
    assert np.array_equal(wrench_request(**kwargs, transition=True, yaw_gain=2.0, heading_error=0.3),
                          wrench_request(**kwargs, transition=True))  # (17) in a transition, as printed


def test_the_yaw_integral_fills_against_a_steady_offset_and_not_in_a_turn(params) -> None:
    """ThrustPlanner's yaw integral (beyond the paper): it grows by gain * clipped error * period per
    step, saturates at its limit, holds through a transition and restarts on the next plane."""
    from dataclasses import replace

    from huhr_core.allocation import YAW_INTEGRAL_BAND, ThrustPlanner
    from huhr_core.attitude import body_attitude

    p = replace(params, allocation=replace(params.allocation, yaw_integral_gain=2.0, yaw_integral_limit=0.5))
    planner = ThrustPlanner(p)
    att = body_attitude(quaternion_from_attitude(Attitude(roll=0.0, pitch=0.0, yaw=0.0)), 0.0)
    floor = np.zeros(6)

    def step(error: float, transition: bool = False, walls=floor):
        return planner.update(np.zeros(6), np.full(6, math.pi), STANCE_A, att, walls, transition, heading_error=error)

    step(0.01)
    assert planner.yaw_integral == pytest.approx(2.0 * 0.01 * p.control.period)
    step(1.0)  # a commanded turn: only the band counts
    assert planner.yaw_integral == pytest.approx(2.0 * (0.01 + YAW_INTEGRAL_BAND) * p.control.period)
    for _ in range(1000):
        step(0.04)
    assert planner.yaw_integral == pytest.approx(0.5)  # the limit
    held = step(0.04, transition=True)
    assert planner.yaw_integral == pytest.approx(0.5)
    base = ThrustPlanner(p).update(np.zeros(6), np.full(6, math.pi), STANCE_A, att, floor, True, heading_error=0.04)
    assert np.array_equal(held.requested, base.requested)  # and does not act in it, as (17) is printed
    step(0.0, walls=np.full(6, math.pi / 2))
    assert planner.yaw_integral == 0.0  # a new plane


def test_without_the_yaw_integral_the_request_is_the_proportional_one(params) -> None:
    """yaw_integral_gain = 0 leaves the request as it was before the integral existed, bit for bit."""
    from dataclasses import replace

    from huhr_core.allocation import ThrustPlanner
    from huhr_core.attitude import body_attitude

    p = replace(params, allocation=replace(params.allocation, yaw_integral_gain=0.0))
    planner = ThrustPlanner(p)
    att = body_attitude(quaternion_from_attitude(Attitude(roll=0.0, pitch=0.0, yaw=0.0)), 0.0)
    for _ in range(50):
        result = planner.update(np.zeros(6), np.full(6, math.pi), STANCE_A, att, np.zeros(6), False, heading_error=0.2)
    assert planner.yaw_integral == 0.0
    normal = att.normal_in_body(0.0)
    alone = wrench_request(tau=np.zeros(6), q=np.full(6, math.pi), stance=STANCE_A, theta=att.pitch, phi=att.roll,
                           leg_wall_pitch=np.zeros(6), transition=False, l_r=p.legs.radius, mu=p.allocation.mu,
                           margin=p.allocation.normal_force_margin, min_normal_force=p.allocation.min_normal_force,
                           k_phi=p.control.k_phi, buoyancy=p.buoyancy, weight=p.weight, r_b=planner.r_b, up_body=att.up_body,
                           leg_normals=np.array([normal] * 6), hip_reaction_gain=p.allocation.hip_reaction_gain,
                           yaw_gain=p.allocation.yaw_gain, heading_error=0.2)
    assert np.array_equal(result.requested, alone)
