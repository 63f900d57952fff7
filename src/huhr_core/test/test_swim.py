"""The swim controller's pure parts (huhr_core.swim): directions, limits, non-finite inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_core.attitude import attitude_from_matrix
from huhr_core.frames import vector_to_ros
from huhr_core.geometry import thrust_matrix
from huhr_core.params import load_params
from huhr_core.restoring import restoring_wrench_from_up
from huhr_core.swim import Observer, SwimController, SwimPhase, attitude_error, contact_distance, desired_rotation

LEVEL = attitude_from_matrix(np.eye(3), 0.0)
STILL = np.zeros(3)


def steady(ctrl: SwimController, steps: int, phase: SwimPhase, z: float, range_: float, pitch: float = 0.0,
           target: float = 0.0, heading: float = 0.0, dt: float = 0.02):
    att = attitude_from_matrix(desired_rotation(pitch, heading), 0.0)
    out = None
    for k in range(steps):
        out = ctrl.update(k * dt, phase, att, STILL, z, range_, target, 0.0)
    return out


def translational(out, params, att=LEVEL) -> np.ndarray:
    """The wrench's force without the restoring part g(t) of (8), paper body frame."""
    return out.wrench[:3] + restoring_wrench_from_up(att.up_body, params.buoyancy, params.weight, np.zeros(3))[:3]


def test_below_the_cruise_height_it_pushes_up_and_toward_a_far_wall(params) -> None:
    ctrl = SwimController(params)
    out = steady(ctrl, 50, SwimPhase.CRUISE, z=0.2, range_=2.5)
    f = translational(out, params)
    assert f[1] > 1.0  # up (Y_p away from the floor): the reference rose 0.15 m above z
    assert f[0] > 1.0  # forward: 2.5 m to the wall, far beyond D_land
    assert np.all(np.abs(out.thrust) <= params.thrusters.limit)
    assert np.isfinite(out.wrench).all()


def test_above_the_cruise_height_it_pushes_down_and_at_the_landing_distance_it_brakes(params) -> None:
    ctrl = SwimController(params)
    # the range closes at 0.5 m/s from just above D_land: faster than approach_speed, so the law brakes
    s = params.swim
    att = LEVEL
    out = None
    for k in range(50):
        out = ctrl.update(k * 0.02, SwimPhase.CRUISE, att, STILL, 0.9, s.land_distance + 0.2 - 0.01 * k, 0.0, 0.0)
    f = translational(out, params)
    assert f[1] < -1.0
    assert f[0] < -1.0


def test_the_net_buoyancy_is_cancelled_at_rest_on_the_reference(params) -> None:
    """At the reference height, level, nothing ahead: the request is -g(t), (B - G) pushed down."""
    s = params.swim
    ctrl = SwimController(params)
    out = steady(ctrl, 5, SwimPhase.CRUISE, z=s.cruise_height, range_=math.inf)
    assert out.wrench[1] == pytest.approx(-(params.buoyancy - params.weight), abs=0.05)
    assert out.wrench[0] == pytest.approx(0.0, abs=1e-6)


def test_a_pitch_and_heading_error_give_the_restoring_moment(params) -> None:
    """Nose 0.1 rad up of a level reference: a nose-down moment (about paper Z_p, negative);
    heading 0.1 rad left of psi_d = 0: a moment turning right (about Y_p, negative)."""
    ctrl = SwimController(params)
    nose_up = attitude_from_matrix(desired_rotation(0.1, 0.0), 0.0)
    out = ctrl.update(0.0, SwimPhase.CRUISE, nose_up, STILL, 0.5, math.inf, 0.0, 0.0)
    ctrl2 = SwimController(params)
    ctrl2.update(0.0, SwimPhase.CRUISE, LEVEL, STILL, 0.5, math.inf, 0.0, 0.0)  # pitch reference starts level
    out = ctrl2.update(0.02, SwimPhase.CRUISE, nose_up, STILL, 0.5, math.inf, 0.0, 0.0)
    g = restoring_wrench_from_up(nose_up.up_body, params.buoyancy, params.weight, ctrl2.r_b)
    assert out.wrench[5] + g[5] < -1.0
    left = attitude_from_matrix(desired_rotation(0.0, 0.1), 0.0)
    ctrl3 = SwimController(params)
    out = ctrl3.update(0.0, SwimPhase.CRUISE, left, STILL, 0.5, math.inf, 0.0, 0.0)
    assert out.wrench[4] < -1.0


def test_attitude_error_is_the_sine_of_the_angle_about_the_axis() -> None:
    r = desired_rotation(0.3, 0.0)
    e = attitude_error(r, np.eye(3))
    assert e == pytest.approx([0.0, -math.sin(0.3), 0.0], abs=1e-12)  # nose up = negative about base_link +y
    assert attitude_error(r, r) == pytest.approx(np.zeros(3), abs=1e-15)


def test_desired_rotation_is_the_pose_on_a_wall() -> None:
    """At pitch pi/2, heading 0: the nose points up, the belly (legs, base_link -z) at the wall (+x)."""
    r = desired_rotation(math.pi / 2, 0.0)
    assert r[:, 0] == pytest.approx([0.0, 0.0, 1.0], abs=1e-12)
    assert -r[:, 2] == pytest.approx([1.0, 0.0, 0.0], abs=1e-12)


def test_landing_closes_in_then_presses_along_minus_n(params) -> None:
    """LAND on a wall (n = -x): at the approach pitch and 0.6 m away it pushes toward +x at a bounded
    speed; at the contact distance it latches touched and presses with press_force."""
    s = params.swim
    ctrl = SwimController(params)
    wall = math.pi / 2
    pitch = wall - s.approach_pitch_offset
    att = attitude_from_matrix(desired_rotation(pitch, 0.0), 0.0)
    h = 0.6
    out = None
    for k in range(100):
        out = ctrl.update(k * 0.02, SwimPhase.LAND, att, STILL, s.cruise_height, h / math.sin(s.approach_pitch_offset), wall, 0.0)
    world = att.matrix @ vector_to_ros(translational(out, params, att))
    assert not out.touched
    assert world[0] > 1.0  # toward the wall
    assert out.normal_distance == pytest.approx(h, abs=0.01)
    h_touch = contact_distance(params, s.approach_pitch_offset)
    for k in range(100, 100 + int(s.press_ramp / 0.02) + 50):  # the observer settles, then the ramp
        out = ctrl.update(k * 0.02, SwimPhase.LAND, att, STILL, s.cruise_height, h_touch / math.sin(s.approach_pitch_offset),
                          wall, 0.0)
    assert out.touched
    g = restoring_wrench_from_up(att.up_body, params.buoyancy, params.weight, ctrl.r_b)
    world = att.matrix @ vector_to_ros(out.wrench[:3] + g[:3])
    assert world[0] == pytest.approx(s.press_force, rel=0.02)  # along -n = +x, into the wall
    assert (out.wrench[:3] + g[:3])[1] < -0.9 * s.press_force  # mostly along -Y_p: the legs' side
    assert np.all(np.abs(out.thrust) <= params.thrusters.limit)


def test_contact_distance_is_the_ride_height_when_parallel(params) -> None:
    assert contact_distance(params, 0.0) == pytest.approx(params.ride_height)
    assert contact_distance(params, 0.35) > params.ride_height * math.cos(0.35)


@pytest.mark.parametrize("bad", ["t", "attitude", "gyro", "pitch"])
def test_non_finite_inputs_hold_the_last_output(params, bad: str) -> None:
    ctrl = SwimController(params)
    good = ctrl.update(0.0, SwimPhase.CRUISE, LEVEL, STILL, 0.3, 2.0, 0.0, 0.0)
    nan_att = attitude_from_matrix(np.full((3, 3), np.nan), 0.0) if bad == "attitude" else LEVEL
    out = ctrl.update(math.nan if bad == "t" else 0.02, SwimPhase.CRUISE, nan_att,
                      np.array([np.nan, 0, 0]) if bad == "gyro" else STILL, 0.3, 2.0, math.nan if bad == "pitch" else 0.0, 0.0)
    assert out.held
    assert np.array_equal(out.thrust, good.thrust)
    fresh = SwimController(params).update(math.nan, SwimPhase.CRUISE, LEVEL, STILL, 0.3, 2.0, 0.0, 0.0)
    assert fresh.held and not fresh.thrust.any() and np.isfinite(fresh.wrench).all()


def test_a_missing_z_or_range_is_no_nan(params) -> None:
    ctrl = SwimController(params)
    for k in range(20):
        out = ctrl.update(k * 0.02, SwimPhase.CRUISE if k < 10 else SwimPhase.LAND, LEVEL, STILL,
                          math.nan if k % 3 else 0.3, math.nan if k % 2 else math.inf, math.pi / 2, 0.0)
        assert np.isfinite(out.wrench).all() and np.isfinite(out.thrust).all() and not out.held


def test_huge_errors_stay_within_the_thrust_limit(params) -> None:
    ctrl = SwimController(params)
    upside = attitude_from_matrix(desired_rotation(1.4, 2.5), 0.0)
    for k in range(200):
        out = ctrl.update(k * 0.02, SwimPhase.CRUISE, upside, np.array([3.0, -3.0, 3.0]), -50.0, 0.01, 0.0, 0.0)
        assert np.all(np.abs(out.thrust) <= params.thrusters.limit + 1e-9)
    b = thrust_matrix(params)
    assert np.isfinite(b @ out.thrust).all()


def test_hip_targets_stow_cruising_and_point_at_the_plane_landing(params) -> None:
    ctrl = SwimController(params)
    assert ctrl.hip_targets(SwimPhase.CRUISE) == pytest.approx([params.swim.stow_angle] * 6)
    assert ctrl.hip_targets(SwimPhase.LAND) == pytest.approx([params.swim.land_angle] * 6)
    tau = ctrl.hip_efforts(SwimPhase.LAND, [params.swim.land_angle - 0.1] * 6, [0.0] * 6)
    assert tau == pytest.approx([params.hip_motor.kp * 0.1] * 6)


def test_observer_tracks_a_ramp_without_lag() -> None:
    obs = Observer(8.0)
    for k in range(200):
        obs.update(0.02, 0.1 * k * 0.02)
    assert obs.v == pytest.approx(0.1, rel=1e-3)
    assert obs.x == pytest.approx(0.1 * 199 * 0.02, abs=1e-4)


def test_a_parameter_file_without_the_swim_section_takes_the_installed_one(tmp_path) -> None:
    """A recorded bag's copy of the parameter file, written before the swim section existed, still loads:
    the section comes from the installed file (params.OPTIONAL_SECTIONS), while a partial section is an error."""
    import yaml

    from huhr_core.errors import ParameterError
    from huhr_core.params import default_params_file

    doc = yaml.safe_load(default_params_file().read_text())
    node = next(iter(doc))
    swim = doc[node]["ros__parameters"].pop("swim")
    old = tmp_path / "old.yaml"
    old.write_text(yaml.safe_dump(doc))
    assert load_params(old).swim == load_params().swim
    doc[node]["ros__parameters"]["swim"] = {"cruise_height": swim["cruise_height"]}
    partial = tmp_path / "partial.yaml"
    partial.write_text(yaml.safe_dump(doc))
    with pytest.raises(ParameterError, match="swim.lift_rate"):
        load_params(partial)
