"""Where the legs put the whole robot's CoM: the planner's whole-body physics (no rclpy).

The torso is a rigid body; each leg (``PlannerRobot``: hip h/2 below the torso CoM, thigh
L1, shank L2, wheel on the axle, link CoMs mid-link) is posed by the wheel bottom's
position relative to the torso CoM, (wheel_x, wheel_z) of the reference, with the knee
bent forward. Both legs take the same pose (the sagittal plane). With the torso at the
origin,

    c = 2 (m_thigh (hip + knee) / 2 + m_shank (knee + axle) / 2 + m_wheel axle) / M

is the whole CoM relative to the torso CoM. It is what flies ballistically (no external
force but gravity in flight) and what the ground reaction accelerates in stance:

- in flight, x_com moves at a constant speed, so the torso's x is x_com − c_x(t): the
  legs swinging relative to the torso change the torso's (and the wheels') horizontal
  speed; wheel x = x_com + wheel_x − c_x(t);
- on the ground, with the wheel still, z_com = z + c_z(−z) = (1 − kappa) z + const
  (kappa = PlannerRobot.leg_momentum_factor, exact for L1 = L2), so the ground's vertical
  force is M (g + (1 − kappa) z'').
"""

from __future__ import annotations

import numpy as np

from .config import PlannerRobot


def com_offset(robot: PlannerRobot, wheel_x, wheel_z) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) [m] of the whole robot's CoM relative to the torso CoM for the wheel bottom
    at (wheel_x, wheel_z) [m] relative to the torso CoM (scalars or arrays, broadcast).

    ValueError if a pose is out of the leg's reach (hip-to-axle distance not in
    (|L1 − L2|, L1 + L2])."""
    L1, L2 = robot.thigh_length, robot.shank_length
    hip_z = -robot.torso_height / 2.0
    ax = np.asarray(wheel_x, dtype=float)
    az = np.asarray(wheel_z, dtype=float) + robot.wheel_radius
    ux, uz = np.broadcast_arrays(ax, az - hip_z)  # hip -> axle
    d = np.hypot(ux, uz)
    if np.any(d > L1 + L2 + 1e-12) or np.any(d <= abs(L1 - L2)):
        raise ValueError(f"wheel pose out of the leg's reach: hip-to-axle {d.min():.4f}-"
                         f"{d.max():.4f} m, reach ({abs(L1 - L2)}, {L1 + L2}] m")
    along = (L1 * L1 - L2 * L2 + d * d) / (2.0 * d)  # knee's projection on hip -> axle
    across = np.sqrt(np.maximum(L1 * L1 - along * along, 0.0))
    # Unit vector along hip -> axle and its normal pointing forward (+x for a leg
    # hanging straight down): the knee bends forward.
    ex, ez = ux / d, uz / d
    nx, nz = -ez, ex
    knee_x = along * ex + across * nx
    knee_z = hip_z + along * ez + across * nz
    m_t, m_s, m_w = robot.thigh_mass, robot.shank_mass, robot.wheel_mass
    scale = 2.0 / robot.total_mass
    x = scale * (m_t * knee_x / 2.0 + m_s * (knee_x + ux) / 2.0 + m_w * ux)
    z = scale * (m_t * (hip_z + knee_z) / 2.0 + m_s * (knee_z + az) / 2.0 + m_w * az)
    return x, z


def stance_com_height(robot: PlannerRobot, torso_z: float, wheel_x: float) -> float:
    """Height [m] of the whole CoM above flat ground, the torso CoM at ``torso_z`` [m] and
    the wheels on the ground ``wheel_x`` [m] ahead of it."""
    return float(torso_z + com_offset(robot, wheel_x, -torso_z)[1])
