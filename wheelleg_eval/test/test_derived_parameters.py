"""Every size-dependent planner and controller value derived from the URDF.

The default robot reproduces the tuned figures exactly; geometrically scaled copies
(lengths x s, masses x s^3, inertias x s^5, efforts x s^4) get the dynamically similar
values; a robot changed otherwise gets values from its own masses and limits; a URDF the
cores cannot control is refused with the reason. No simulation: fast."""

from __future__ import annotations

import dataclasses
import math

import pytest

from wheelleg_common.params import read_project_params
from wheelleg_common.settings import load_shared_settings
from wheelleg_control.controller_parameters import (controller_configs_for,
                                                    controller_parameters,
                                                    load_derived_controller)
from wheelleg_description.files import urdf_path
from wheelleg_description.robot_model import RobotModel
from wheelleg_description.scaling import scale_urdf
from wheelleg_eval.metrics import fall_height
from wheelleg_eval.robot_check import describe, main as robot_check_main
from wheelleg_planner.parameters import planner_config_for, planner_parameters
from wheelleg_planner.planner import JumpPlanner, JumpRequest

URDF = urdf_path().read_text()
SETTINGS = load_shared_settings()


def _derive(text: str):
    robot_model = RobotModel.from_urdf(text)
    envelope = robot_model.envelope(SETTINGS.envelope, SETTINGS.gravity)
    planner = planner_config_for(planner_parameters(read_project_params("planner")),
                                 robot_model, envelope, SETTINGS.ground_friction)
    return robot_model, planner, load_derived_controller(robot_model)


def test_default_robot_gets_the_tuned_values_exactly():
    """The derivation gives the default robot the figures tuned by hand before (==, not
    approx): H0 0.85, H1 1.0, H_s 0.8, buffer 0.65, jumps 0.25-0.515 m, 3 / 2.5 m/s, ramp
    0.8 m/s^2 / 1.6 m/s^3; contact 60 / 20 N, f_z_max 1500 N, height 8000 / 800, roll
    300 / 20, pitch 200 / 15, speed 50 1/s and 10 kg, feet 2000 / 60 and 4000 / 150, yaw
    40 / 50 / 40, legs 4000 / 250, lean 20 / 10; start pose 0.85 m, axle 0.032 m."""
    _, p, d = _derive(URDF)
    assert (p.stand_height, p.liftoff_height, p.retracted_height,
            p.min_buffer_torso_height, p.buffer_dip) == (0.85, 1.0, 0.8, 0.65, 0.17)
    assert (p.min_jump_height, p.max_jump_height, p.max_forward_speed, p.max_jump_speed,
            p.min_timed_jump_speed) == (0.25, 0.515, 3.0, 2.5, 0.3)
    assert (p.max_forward_acceleration, p.max_forward_jerk, p.max_yaw_rate,
            p.max_yaw_acceleration, p.wheel_height_tracking_error) == (0.8, 1.6, 1.5, 0.8, 0.013)
    c = d.controller
    assert (c.gravity, c.estimator.contact_on, c.estimator.contact_off, c.qp.f_z_max) == (
        9.81, 60.0, 20.0, 1500.0)
    w = c.wrench
    assert (w.height_kp, w.height_kd, w.roll_kp, w.roll_kd, w.pitch_kp, w.pitch_kd) == (
        8000.0, 800.0, 300.0, 20.0, 200.0, 15.0)
    assert (w.speed_lambda, w.speed_gain, w.switching_gain, w.switching_gain_max,
            w.switching_rate) == (50.0, 10.0, 20.0, 60.0, 20.0)
    f = c.flight
    assert (f.foot_kp_x, f.foot_kd_x, f.foot_kp_z, f.foot_kd_z, f.min_flight_time) == (
        2000.0, 60.0, 4000.0, 150.0, 0.05)
    assert (c.yaw.rate_gain, c.yaw.integral_gain, c.yaw.moment_max,
            c.yaw.inertia_pose_height) == (40.0, 50.0, 40.0, 0.85)
    assert (c.legs.stiffness, c.legs.damping, c.lean.kp, c.lean.kd,
            c.traction.torque_allowance) == (4000.0, 250.0, 20.0, 10.0, 1.0)
    assert (d.plan_limits.max_yaw_acceleration, d.plan_limits.max_flight_time) == (38.0, 1.2)
    assert RobotModel.from_urdf(URDF).balanced_wheel_x(0.85) == 0.032
    assert fall_height(RobotModel.from_urdf(URDF)) == 0.45


@pytest.mark.parametrize("s", [0.5, 0.7, 1.3])
def test_scaled_robot_gets_the_dynamically_similar_values(s):
    """Lengths x s, speeds x sqrt(s), rates x 1/sqrt(s), times x sqrt(s), forces x s^3,
    stiffnesses: linear x s^2, angular x s^4; accelerations unchanged (to the derived
    values' 6 significant digits)."""
    _, p0, d0 = _derive(URDF)
    _, p, d = _derive(scale_urdf(URDF, s))
    r = s ** 0.5
    for name, k in (("stand_height", s), ("liftoff_height", s), ("retracted_height", s),
                    ("min_buffer_torso_height", s), ("buffer_dip", s),
                    ("min_jump_height", s), ("max_jump_height", s),
                    ("max_forward_speed", r), ("max_jump_speed", r),
                    ("max_forward_acceleration", 1.0), ("max_forward_jerk", 1 / r),
                    ("max_yaw_rate", 1 / r)):
        assert getattr(p, name) == pytest.approx(getattr(p0, name) * k, rel=2e-5), name
    c, c0 = d.controller, d0.controller
    for get, k in ((lambda x: x.estimator.contact_on, s ** 3), (lambda x: x.qp.f_z_max, s ** 3),
                   (lambda x: x.wrench.height_kp, s ** 2), (lambda x: x.wrench.height_kd, s ** 2.5),
                   (lambda x: x.wrench.pitch_kp, s ** 4), (lambda x: x.wrench.roll_kd, s ** 4.5),
                   (lambda x: x.wrench.speed_lambda, 1 / r), (lambda x: x.wrench.speed_gain, s ** 3),
                   (lambda x: x.flight.foot_kp_z, s ** 2), (lambda x: x.flight.min_flight_time, r),
                   (lambda x: x.yaw.rate_gain, s ** 4.5), (lambda x: x.legs.stiffness, s ** 2),
                   (lambda x: x.lean.kp, 1 / s), (lambda x: x.traction.torque_allowance, s ** 4)):
        assert get(c) == pytest.approx(get(c0) * k, rel=2e-5)
    assert d.stop.stand_height == p.stand_height and d.plan_limits.max_yaw_rate == p.max_yaw_rate


def test_heavier_torso_lowers_the_jump_range_to_the_torque_rule():
    """Torso x 1.5 (60 kg, same knees): max_jump_height is lowered from 0.515 to the
    highest H_pt the knee torque rule passes; above it the planner refuses with the reason;
    the height gains follow the torso mass and f_z_max the knee, not the mass."""
    robot_model, p, d = _derive(scale_urdf(URDF, 1.0, torso_mass=1.5))
    assert 0.25 < p.max_jump_height < 0.4
    assert d.controller.wrench.height_kp == pytest.approx(12000.0)
    assert d.controller.qp.f_z_max == 1500.0
    planner = JumpPlanner(p, robot_model)
    ok = planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0,
                                          wheel_clearance=p.max_jump_height), 1.0)
    assert ok.accepted, ok.reason
    planner = JumpPlanner(p, robot_model)
    no = planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=0.45), 1.0)
    assert not no.accepted and "max_jump_height" in no.reason


def test_unequal_links_and_the_start_pose_balance():
    """Thigh x 1.2, shank x 0.8: heights and the knee-held force from the new links; the
    derived start pose puts the whole CoM over the axles within 0.5 mm."""
    text = scale_urdf(URDF, 1.0, thigh=1.2, shank=0.8)
    robot_model, p, d = _derive(text)
    assert (robot_model.thigh_length, robot_model.shank_length) == pytest.approx((0.6, 0.4))
    assert p.stand_height == pytest.approx(0.85)
    x = robot_model.balanced_wheel_x(p.stand_height)
    com = robot_model.whole_com(p.stand_height, x)
    assert abs(com[0] - x) < 5e-4
    assert d.knee_force_at_stand != pytest.approx(1000.0)


def test_an_explicit_value_overrides_the_derivation():
    """A config value other than 0 wins over the derived one: an envelope's stand height
    (planner and controller alike: one source), a controller gain."""
    robot_model = RobotModel.from_urdf(URDF)
    settings = dataclasses.replace(SETTINGS.envelope, stand_height=0.82)
    envelope = robot_model.envelope(settings, SETTINGS.gravity)
    p = planner_config_for(planner_parameters(read_project_params("planner")), robot_model,
                           envelope, SETTINGS.ground_friction)
    assert p.stand_height == 0.82 and p.liftoff_height == 1.0
    controller, limits, stop = controller_parameters(read_project_params("controller"))
    wrench = dataclasses.replace(controller.wrench, height_kp=5000.0)
    d = controller_configs_for(dataclasses.replace(controller, wrench=wrench), limits, stop,
                               robot_model, envelope, SETTINGS.ground_friction)
    assert d.controller.wrench.height_kp == 5000.0 and d.controller.wrench.height_kd == 800.0
    assert d.stop.stand_height == 0.82  # the envelope's (overridden) H0


def _joint(text: str, name: str, old: str, new: str) -> str:
    start = text.index(f'<joint name="{name}"')
    end = text.index("</joint>", start)
    assert old in text[start:end]
    return text[:start] + text[start:end].replace(old, new, 1) + text[end:]


@pytest.mark.parametrize("change, reason", [
    (lambda t: t.replace('name="right_wheel"', 'name="right_tyre"'), "no wheel joint: right_wheel"),
    (lambda t: _joint(t, "left_knee", '<axis xyz="0 1 0"/>', '<axis xyz="1 0 0"/>'),
     "'left_knee' must turn about \\+y"),
    (lambda t: _joint(t, "right_wheel", 'xyz="0 0 -0.5"', 'xyz="0 0 -0.55"'),
     "asymmetric legs: shank_length"),
    (lambda t: _joint(t, "right_hip", 'xyz="0 -0.15 -0.10"', 'xyz="0.05 -0.15 -0.10"'),
     "asymmetric legs: the hips"),
    (lambda t: _joint(t, "left_knee", 'type="revolute"', 'type="prismatic"'),
     "'left_knee' must be revolute"),
    (lambda t: t[:40], "not XML"),
])
def test_a_urdf_it_cannot_control_is_refused_with_the_reason(change, reason):
    """Joint names, axes, a missing wheel, asymmetric legs, not XML: ValueError naming it."""
    with pytest.raises(ValueError, match=reason):
        RobotModel.from_urdf(change(URDF))


def test_robot_check_prints_the_derivation_or_refuses(tmp_path, capsys):
    """robot_check: exit 0 with heights, jump range (torque rule) and gains; exit 2 and the
    reason for a knee range too short for the stand height."""
    text = describe(scale_urdf(URDF, 0.7))
    assert "stand H0 0.595 m" in text and "torque rule allows up to 0.3605 m" in text
    assert "height kp" in text and "f_z_max" in text
    stiff = tmp_path / "stiff_knee.urdf"
    stiff.write_text(URDF.replace('lower="0.0" upper="2.8"', 'lower="0.0" upper="1.5"'))
    assert robot_check_main([str(stiff)]) == 2
    err = capsys.readouterr().err
    assert "refused" in err and "knee angle" in err and "outside its limits" in err


def test_scaled_copy_scales_every_quantity():
    """scale_urdf at s = 0.7: lengths x s, masses x s^3, wheel inertia x s^5, efforts
    x s^4, velocity limits x s^-1/2."""
    g0, g = RobotModel.from_urdf(URDF), RobotModel.from_urdf(scale_urdf(URDF, 0.7))
    assert g.thigh_length == pytest.approx(0.35) and g.wheel_radius == pytest.approx(0.105)
    assert g.total_mass == pytest.approx(g0.total_mass * 0.343)
    assert g.wheel_inertia == pytest.approx(g0.wheel_inertia * 0.7 ** 5)
    assert g.effort_limits == pytest.approx([e * 0.7 ** 4 for e in g0.effort_limits])
    assert g.velocity_limits == pytest.approx([v / math.sqrt(0.7) for v in g0.velocity_limits])


def test_start_pose_for_the_simulator():
    """SimConfig.with_start_pose (config/sim.yaml's start pose is 0 = derived): the
    default robot's is 0.85 m, 0.032 m; a 1.3x robot's is the in-process loop's (H0
    1.105 m, axles 41.6 mm ahead: the CoM over them)."""
    from wheelleg_eval.in_process_loop import LoopConfig
    from wheelleg_sim.world import SimConfig

    raw = SimConfig.from_params(read_project_params("simulator"))
    assert (raw.initial_torso_height, raw.initial_wheel_x) == (0.0, 0.0)  # derived
    sim = SimConfig.from_files()
    assert (sim.initial_torso_height, sim.initial_wheel_x) == (0.85, 0.032)
    text = scale_urdf(URDF, 1.3)
    big = RobotModel.from_urdf(text)
    stand = big.envelope(SETTINGS.envelope, SETTINGS.gravity).stand_height
    pose = raw.with_start_pose(big, stand)
    height, x = pose.initial_torso_height, pose.initial_wheel_x
    assert (height, x) == pytest.approx((1.105, 0.0416))
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "big.urdf"
        path.write_text(text)
        loop = LoopConfig.from_files(urdf=path)
    assert (loop.sim.initial_torso_height, loop.sim.initial_wheel_x) == (height, x)
