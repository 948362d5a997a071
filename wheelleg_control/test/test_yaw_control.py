"""yaw_control.py: N_z of Eq. 12 on the whole robot, as opposite wheel torques."""

import math

import pytest

from wheelleg_description.robot_model import RobotModel
from wheelleg_control.yaw_control import YawControl, YawGains, yaw_inertias
from wheelleg_description.files import urdf_path

GAINS = YawGains(rate_gain=15.0, integral_gain=50.0, moment_max=40.0, inertia_pose_height=0.85)


def test_moment_is_feedforward_plus_pd_and_clamped_integral():
    """N_z = I w'_d + k_w (w_d - w) + k_i int e: 2 * 0.5 + 15 * (0.3 - 0.1) + 50 * 0.2 * 0.01
    = 1 + 3 + 0.1 = 4.1 N m; not grounded, the integral holds; |N_z| <= 40 N m."""
    yaw = YawControl(GAINS, yaw_inertia=2.0, torso_yaw_inertia=0.5, track_width=0.3,
                     wheel_radius=0.15)
    assert yaw.moment(0.3, 0.5, 0.1, dt=0.01, grounded=True) == pytest.approx(4.1)
    assert yaw.moment(0.3, 0.5, 0.1, dt=0.01, grounded=False) == pytest.approx(4.1)
    assert yaw.moment(10.0, 0.0, 0.0, dt=0.01, grounded=True) == 40.0
    for _ in range(1000):
        yaw.moment(10.0, 0.0, 0.0, dt=0.01, grounded=True)
    assert yaw.integral == 40.0  # anti-windup
    yaw.reset()
    assert yaw.integral == 0.0


def test_wheel_torque_makes_the_moment_at_the_contacts():
    """R N_z / b on the right wheel, minus that on the left: the contacts, b apart, get
    +-N_z / b of traction, whose moment about the middle is N_z."""
    yaw = YawControl(GAINS, 2.0, 0.5, track_width=0.3, wheel_radius=0.15)
    tau = yaw.wheel_torque(6.0)
    traction = tau / 0.15
    assert traction * 0.15 - (-traction) * (-0.15) == pytest.approx(0.0)  # no net F_x
    assert 2 * traction * 0.3 / 2 == pytest.approx(6.0)


def test_yaw_inertias_from_the_urdf():
    """The whole robot's yaw inertia is at least the torso box's (m (a^2 + b^2) / 12) plus
    the two legs' masses at the hips' 0.15 m; the torso's share is its own box, moved
    (parallel axes) to the common CoM, which the bent legs put a few cm off the torso's."""
    urdf = urdf_path().read_text()
    g = RobotModel.from_urdf(urdf)
    whole, torso = yaw_inertias(g, 0.85, 0.0)
    a, b = g.torso_size[0], g.torso_size[1]
    torso_box = g.torso_mass * (a * a + b * b) / 12.0
    legs = (g.total_mass - g.torso_mass) * 0.15 ** 2
    assert torso_box <= torso <= torso_box + g.torso_mass * 0.05 ** 2
    assert torso_box + legs < whole < torso_box + legs + 1.0
    assert math.isfinite(whole)


def test_refuses_bad_geometry():
    for args in ((0.0, 0.0, 0.3, 0.15), (1.0, 2.0, 0.3, 0.15), (1.0, 0.5, 0.0, 0.15)):
        with pytest.raises(ValueError):
            YawControl(GAINS, *args)
    with pytest.raises(ValueError):
        YawGains(rate_gain=-1.0, integral_gain=0.0, moment_max=1.0, inertia_pose_height=0.85)
