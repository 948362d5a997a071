"""Where the legs put the whole robot's CoM: the planner's whole-body physics (no rclpy).

The torso is a rigid body; each leg (``RobotModel``: hip hip_drop below the torso CoM, thigh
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
  (kappa = RobotModel.leg_momentum_factor, exact for L1 = L2), so the ground's vertical
  force is M (g + (1 − kappa) z'').
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wheelleg_common.plan import PiecewiseCubic, cubic_from_ends

from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.jump_plan import JumpPlan


def com_offset(robot: RobotModel, wheel_x, wheel_z) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) [m] of the whole robot's CoM relative to the torso CoM for the wheel bottom
    at (wheel_x, wheel_z) [m] relative to the torso CoM (scalars or arrays, broadcast).

    ValueError if a pose is out of the leg's reach (hip-to-axle distance not in
    (|L1 − L2|, L1 + L2])."""
    L1, L2 = robot.thigh_length, robot.shank_length
    hip_z = -robot.hip_drop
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
    scale = 2.0 / robot.torso_and_legs_mass
    x = scale * (m_t * knee_x / 2.0 + m_s * (knee_x + ux) / 2.0 + m_w * ux)
    z = scale * (m_t * (hip_z + knee_z) / 2.0 + m_s * (knee_z + az) / 2.0 + m_w * az)
    return x, z


def stance_com_height(robot: RobotModel, torso_z: float, wheel_x: float) -> float:
    """Height [m] of the whole CoM above flat ground, the torso CoM at ``torso_z`` [m] and
    the wheels on the ground ``wheel_x`` [m] ahead of it."""
    return float(torso_z + com_offset(robot, wheel_x, -torso_z)[1])


#: Step in wheel_z [m] of the numerical derivatives of com_offset (central differences:
#: truncation ~h^2 |c'''| < 1e-9, rounding ~1e-16 / h^2 < 1e-8 for the second derivative).
DERIVATIVE_STEP = 1e-4

#: Hermite cubics per flight half (liftoff -> apex, apex -> touchdown) of the flight's
#: torso speed reference: 8 give < 1e-4 m/s of error against the exact speed for the
#: 0.25-0.515 m jumps (6.4e-5 m/s for 0.45 m, 9.7e-5 for max_jump_height 0.515 m;
#: wheelleg_planner/test/test_whole_body.py).
FLIGHT_SPEED_SEGMENTS = 8


def com_x_rates(robot: RobotModel, wheel_x: float, wheel_z, wheel_vz, wheel_az
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(c_x, dc_x/dt, d²c_x/dt²) [m, m/s, m/s²] of the whole CoM's x relative to the torso
    for the wheel at wheel_z [m] moving at wheel_vz [m/s] with wheel_az [m/s²] relative to
    the torso (wheel_x constant)."""
    wz = np.asarray(wheel_z, dtype=float)
    h = DERIVATIVE_STEP
    below, centre, above = (com_offset(robot, wheel_x, wz + dz)[0] for dz in (-h, 0.0, h))
    slope = (above - below) / (2.0 * h)
    curvature = (above - 2.0 * centre + below) / (h * h)
    vz, az = np.asarray(wheel_vz, dtype=float), np.asarray(wheel_az, dtype=float)
    return centre, slope * vz, curvature * vz * vz + slope * az


@dataclass(frozen=True)
class FlightHorizontal:
    """The horizontal motion of a jump's flight from the whole-body ballistics.

    No horizontal force acts in flight: the whole CoM keeps the speed it has at liftoff,
    v_com = v_lo + dc_x/dt(liftoff), where v_lo is the torso's (and the wheels') speed at
    liftoff and c_x the whole CoM's x relative to the torso. The torso then moves at
    v_com − dc_x/dt and the wheels (wheel_x fixed relative to the torso) with it:

        wheel x(τ) = x_lo + v_lo τ + shift(τ),  shift(τ) = dc_x/dt(lo) τ − (c_x(τ) − c_x(lo))

    (τ from liftoff). For the URDF robot's 0.45 m jump the legs still extend at v1 =
    2.72 m/s at liftoff and the knees swing back: dc_x/dt(lo) = −0.106 m/s, so the torso
    lands at v_lo − 0.106 m/s (dc_x/dt = 0 at touchdown, the leg's extension stopped). With
    massless legs (or ``whole_body_ballistics`` false) c_x is 0: the torso keeps v_lo.
    """

    times: np.ndarray  # τ from liftoff [s], uniform over the flight, both ends included
    shift: np.ndarray  # [m], see above (0 at liftoff)
    torso_speed_drop: np.ndarray  # v_lo − torso speed = dc_x/dt(τ) − dc_x/dt(lo) [m/s]
    torso_deceleration: np.ndarray  # −d(torso speed)/dt = d²c_x/dt² [m/s²]
    com_speed_offset: float  # v_com − v_lo = dc_x/dt(lo) [m/s]

    @classmethod
    def of(cls, wheel_x: float, wheel_z, wheel_vz, wheel_az, times,
           robot: RobotModel | None) -> FlightHorizontal:
        """From the wheel's reference relative to the torso at ``times`` (τ from liftoff,
        arrays); ``robot`` None: massless legs (the paper's model)."""
        times = np.asarray(times, dtype=float)
        if robot is None or robot.torso_and_legs_mass == robot.torso_mass:
            zero = np.zeros_like(times)
            return cls(times, zero, zero, zero, 0.0)
        c, dc, ddc = com_x_rates(robot, wheel_x, wheel_z, wheel_vz, wheel_az)
        return cls(times, dc[0] * times - (c - c[0]), dc - dc[0], ddc, float(dc[0]))


def flight_horizontal(plan: JumpPlan, robot: RobotModel | None, times) -> FlightHorizontal:
    """:class:`FlightHorizontal` of ``plan`` at ``times`` [s from liftoff] (``robot`` None:
    massless legs)."""
    wz, wvz, waz = plan.flight_wheel(times)
    return FlightHorizontal.of(plan.wheel_x, wz, wvz, waz, times, robot)


def flight_speed_pieces(plan: JumpPlan, robot: RobotModel | None, liftoff_speed: float,
                        segments: int = FLIGHT_SPEED_SEGMENTS) -> tuple[PiecewiseCubic, float]:
    """(the torso's forward speed reference [m/s] from liftoff on, the touchdown speed
    [m/s]): v_lo − (dc_x/dt(τ) − dc_x/dt(lo)) as cubic Hermite pieces (value and slope
    exact at ``segments`` + 1 nodes per flight half), then the touchdown speed v_com for
    ever. ``liftoff_speed`` v_lo [m/s]; ``robot`` None: massless legs (v_lo throughout)."""
    k = plan.keys
    nodes = np.concatenate([np.linspace(0.0, k.rise_duration, segments + 1),
                            np.linspace(k.rise_duration, k.flight_duration, segments + 1)[1:]])
    motion = flight_horizontal(plan, robot, nodes)
    speed = liftoff_speed - motion.torso_speed_drop
    slope = -motion.torso_deceleration
    # The apex node belongs to both halves: the extend cubic's rates start there (the
    # retract's end has the same wheel speed 0 but another acceleration).
    apex = segments
    slope_apex_left = -flight_horizontal(plan, robot, [k.rise_duration - 1e-9]).torso_deceleration[0]
    knots, coefficients = [], []
    for i in range(len(nodes) - 1):
        t0, t1 = nodes[i], nodes[i + 1]
        end_slope = slope_apex_left if i + 1 == apex else slope[i + 1]
        knots.append(plan.liftoff_time + t0)
        coefficients += cubic_from_ends(0.0, t1 - t0, speed[i], slope[i], speed[i + 1], end_slope)
    touchdown_speed = liftoff_speed + motion.com_speed_offset
    knots.append(plan.touchdown_time)
    coefficients += (touchdown_speed, 0.0, 0.0, 0.0)
    return PiecewiseCubic(tuple(float(t) for t in knots),
                          tuple(float(c) for c in coefficients)), touchdown_speed
