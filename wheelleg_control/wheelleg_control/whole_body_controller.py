"""The whole-body torque controller of Xin et al. 2023 (paper §3, Fig. 3).

Stance (both wheels on the ground; planner phases stance, takeoff, buffer):
  virtual torso wrench (Eq. 12) -> force distribution QP (Eqs. 11, 13, 14)
  -> leg torques by the axle-rooted leg dynamics (Eq. 15).
Flight (wheels off the ground):
  swing legs: hip/knee torques C + G + J_s^T F_s, F_s a PD on the foot position
  relative to the torso, torso frame (Eqs. 16, 17); wheels as flywheels:
  tau_w = -k N_y (Eq. 19).
The mode follows the planner's phase and the estimated wheel contact, so that an early
or a late touchdown is handled. Torques are clamped to the URDF's effort limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from wheelleg_common.params import spec
from wheelleg_common.settings import shared_field
from wheelleg_description.robot_model import RobotModel
from wheelleg_common.reference import BodyReferenceSample, Phase
from wheelleg_control.estimator import EstimatedState, EstimatorConfig, Measurements, StateEstimator
from wheelleg_control.lean_balance import LeanGains, lean_balance_torque
from wheelleg_control.payload_estimator import PayloadConfig, PayloadEstimator
from wheelleg_control.leg_symmetry import SymmetryGains, scissor_force
from wheelleg_control.roll_balance import com_in_natural_frame, lateral_moment, turn_lean
from wheelleg_control.traction import TractionConfig, wheel_torque_limit
from wheelleg_control.force_distribution import ForceDistributionQP, QPConfig, QPResult, wrench_map
from wheelleg_control.stance_leg_model import StanceLegModel
from wheelleg_control.torso_frame_model import TorsoFrameModel
from wheelleg_control.virtual_wrench import VirtualWrenchLaw, WrenchGains, WrenchTargets, torso_frame_b
from wheelleg_control.yaw_control import YawControl, YawGains, yaw_inertias

LEFT, RIGHT = 0, 1  # LEG_SIDES indices
_JOINTS = {LEFT: (0, 1, 2), RIGHT: (3, 4, 5)}  # hip, knee, wheel in JOINT_NAMES


@dataclass(frozen=True)
class FlightGains:
    """Eq. 17 foot PD [N/m, N s/m] (natural frame x and z) and the Eq. 19 flywheel gain k [-]
    (flywheel=False sets tau_w = 0 in flight, to reproduce the paper's Fig. 12 comparison);
    min_flight_time: a touchdown is believed only this long after liftoff [s], and only
    once the planned torso is past its apex."""

    foot_kp_x: float = spec(
        "foot PD stiffness along the torso's x; 0 = derived from the URDF", "N/m", low=0.0)
    foot_kd_x: float = spec("foot PD damping along x; 0 = derived from the URDF", "N s/m", low=0.0)
    foot_kp_z: float = spec(
        "foot PD stiffness along the torso's z; 0 = derived from the URDF", "N/m", low=0.0)
    foot_kd_z: float = spec("foot PD damping along z; 0 = derived from the URDF", "N s/m", low=0.0)
    flywheel: bool = spec("Eq. 19 on (false: tau_w = 0 in flight, paper Fig. 12)")
    flywheel_gain: float = spec("k of tau_w = -k N_y", "", low=0.0)
    min_flight_time: float = spec(
        "contact believed only this long after liftoff; 0 = derived from the URDF", "s", low=0.0)


@dataclass(frozen=True)
class ControllerConfig:
    """All parameters of the controller (``controller.*`` of config/controller.yaml)."""

    gravity: float = shared_field("gravity")
    ground_friction: float = shared_field("ground_friction")
    estimator: EstimatorConfig
    wrench: WrenchGains
    qp: QPConfig
    flight: FlightGains
    lean: LeanGains
    yaw: YawGains
    legs: SymmetryGains
    traction: TractionConfig
    payload: PayloadConfig


@dataclass(frozen=True)
class ControlOutput:
    """What one tick computed."""

    torques: np.ndarray  # JOINT_NAMES order [N m], within the effort limits
    mode: Phase  # STANCE-like (the planner phase) or FLIGHT
    estimate: EstimatedState
    virtual_wrench: np.ndarray  # (F, N) of Eq. 12, natural frame, without gravity
    leg_wrenches: np.ndarray  # x of Eq. 14: [W1 (right), W2 (left)], torso frame
    qp: QPResult | None  # None in flight
    saturated: bool  # a torque hit its limit
    qp_failures: int = 0
    flight_pitch_moment: float = 0.0  # N_y used by the flywheel law [N m]
    payload_mass: float = 0.0  # the payload estimate the tick used [kg] (payload_estimator)
    notes: tuple[str, ...] = field(default=())


class WholeBodyController:
    """Estimator + Eq. 12-19; call :meth:`update` once per control period."""

    def __init__(self, config: ControllerConfig, robot: RobotModel) -> None:
        """The controller of ``robot`` (read from its URDF: its Pinocchio models are built
        from ``robot.urdf_xml``)."""
        self.config = config
        self.robot = robot
        g = robot
        self.body_model = TorsoFrameModel(robot.urdf_xml, g.wheel_radius)
        self.leg_model = StanceLegModel(robot.urdf_xml)
        self.estimator = StateEstimator(config.estimator, self.body_model, config.gravity,
                                        g.torso_mass)
        self.wrench_law = VirtualWrenchLaw(config.wrench, g.torso_mass)
        self.payload = PayloadEstimator(config.payload, g.total_mass, g.torso_mass,
                                        config.gravity)
        self._torso_mass, self._total_mass = g.torso_mass, g.total_mass  # + the payload
        left_hip, right_hip = g.hip_offsets  # LEG_SIDES order: left, right
        self.qp = ForceDistributionQP(config.qp, wrench_map(right_hip, left_hip),
                                      config.ground_friction)
        # the wheels stand below the hips (URDF): the track is the hips' spacing
        whole_zz, torso_zz = yaw_inertias(robot, config.yaw.inertia_pose_height, 0.0)
        self.yaw = YawControl(config.yaw, whole_zz, torso_zz, left_hip[1] - right_hip[1],
                              g.wheel_radius)
        self.effort_limits = np.asarray(g.effort_limits)
        self._low = (-self.effort_limits).tolist()
        self._high = self.effort_limits.tolist()
        self._last_time: float | None = None
        self._liftoff_time = 0.0
        self._last_ref_phase = Phase.STANCE
        self._mode = Phase.STANCE
        self._foot_x_offset: list[float] | None = None

    def reset(self) -> None:
        """Back to the state at construction."""
        self.estimator.reset()
        self.payload.reset()
        self._carry(0.0)
        self.qp.reset()
        self.wrench_law.switching_gain = self.config.wrench.switching_gain
        self.yaw.reset()
        self._last_time = None
        self._liftoff_time = 0.0
        self._last_ref_phase = Phase.STANCE
        self._mode = Phase.STANCE

    def update(self, m: Measurements, ref: BodyReferenceSample) -> ControlOutput:
        """Torques for sensor sample ``m`` tracking reference ``ref``."""
        dt = 0.0 if self._last_time is None else m.time - self._last_time
        self._last_time = m.time
        est = self.estimator.update(m)
        mode = self._select_mode(ref, est, m.time)
        self._carry(self.payload.update(
            dt, (float(est.wheel_load[0]), float(est.wheel_load[1])),
            mode == Phase.STANCE and est.contact[0] and est.contact[1],
            ref.phase != Phase.STANCE, ref.torso_vertical_acceleration, est.vertical_velocity))
        targets = WrenchTargets(
            speed_ref=ref.forward_speed, accel_ref=ref.forward_acceleration,
            speed=est.forward_speed, accel=est.forward_acceleration,
            height_ref=ref.torso_height, height_rate_ref=ref.torso_vertical_velocity,
            height_accel_ref=ref.torso_vertical_acceleration,
            height=est.height, height_rate=est.vertical_velocity,
            roll_ref=ref.roll + turn_lean(ref.forward_speed, ref.yaw_rate, self.config.gravity),
            roll=est.roll, roll_rate=est.roll_rate,
            pitch_ref=ref.pitch, pitch=est.pitch, pitch_rate=est.pitch_rate,
            yaw_rate_ref=ref.yaw_rate, yaw_rate=est.yaw_rate,
        )
        stance = mode != Phase.FLIGHT
        wrench = self.wrench_law.wrench(targets, dt, adapt=stance)
        wrench[5] = self.yaw.moment(ref.yaw_rate, ref.yaw_acceleration, est.yaw_rate, dt,
                                    grounded=stance)
        if stance:
            wrench[3] += self._lateral_moment(est, ref.forward_speed * ref.yaw_rate)
            tau, x, result = self._stance(m, est, wrench, ref.forward_acceleration)
            n_y = 0.0
        else:
            tau, n_y = self._flight(m, est, ref, wrench)
            x, result = np.zeros(6), None
        clamped = [min(max(t, low), high) for t, low, high in zip(tau, self._low, self._high)]
        saturated = any(c != t for c, t in zip(clamped, tau))  # NaN != NaN: saturated
        return ControlOutput(
            torques=np.array(clamped), mode=mode, estimate=est, virtual_wrench=wrench,
            leg_wrenches=x, qp=result, saturated=saturated, qp_failures=self.qp.failures,
            flight_pitch_moment=n_y, payload_mass=self.payload.mass,
        )

    def _carry(self, payload: float) -> None:
        """The torso's mass is the URDF's plus ``payload`` [kg] from now on (at the
        torso's CoM): the CoM estimate, the wrench's feedforward, the balance."""
        self._torso_mass = self.robot.torso_mass + payload
        self._total_mass = self.robot.total_mass + payload
        self.estimator.torso_mass = self._torso_mass
        self.wrench_law.torso_mass = self._torso_mass

    # -- phases -----------------------------------------------------------------------

    def _select_mode(self, ref: BodyReferenceSample, est: EstimatedState, t: float) -> Phase:
        """The planner's phase, except that flight lasts from the planner's liftoff until
        a wheel touches down (early: stance control with the buffer at once; late: flight
        control until the wheels are down, whatever the planner says)."""
        entering_flight = ref.phase == Phase.FLIGHT and self._last_ref_phase != Phase.FLIGHT
        self._last_ref_phase = ref.phase
        if entering_flight:
            self._mode, self._liftoff_time = Phase.FLIGHT, t
            self._foot_x_offset = None  # latched by the first flight tick
        elif self._mode == Phase.FLIGHT:
            airborne_for = t - self._liftoff_time
            descending = ref.phase != Phase.FLIGHT or ref.torso_vertical_velocity < 0.0
            if ((est.contact[0] or est.contact[1]) and descending
                    and airborne_for >= self.config.flight.min_flight_time):
                self.qp.reset()
                self._mode = Phase.STANCE if ref.phase == Phase.STANCE else Phase.BUFFER
        elif ref.phase == Phase.FLIGHT:
            self._mode = Phase.BUFFER  # touched down before the planner's p3
        else:
            self._mode = ref.phase
        return self._mode

    def _lateral_moment(self, est: EstimatedState, lateral_acceleration: float) -> float:
        """roll_balance.lateral_moment of the present pose: N_x_ff [N m]."""
        g = self.robot
        model = self.body_model
        com, _ = model.com_position_velocity(self._torso_mass)
        left, right = model.leg_kinematics(LEFT).axle, model.leg_kinematics(RIGHT).axle
        rel = [c - 0.5 * (a + b) for c, a, b in zip(com.tolist(), left, right)]
        y_c, z_c = com_in_natural_frame(rel[0], rel[1], rel[2], est.roll, est.pitch)
        return lateral_moment(self._total_mass, self.config.gravity, y_c, z_c + g.wheel_radius,
                              lateral_acceleration)

    def _stance(self, m: Measurements, est: EstimatedState, wrench: np.ndarray,
                axle_acceleration: float):
        """Eq. 13-15: QP over the leg wrenches, then the axle-rooted leg dynamics.

        The base acceleration of Eq. 15 is the reference forward acceleration, not the
        measured one: fed back through the wheel torque, the measured axle acceleration
        closes an algebraic loop that is unstable (a +-33 m/s^2 limit cycle with the
        wheel torque saturating, measured in the in-process loop)."""
        b = torso_frame_b(wrench, est.pitch, self._torso_mass, self.config.gravity)
        n_z = float(b[5])
        b[5] = 0.0  # the legs carry the torso along (leg_symmetry): no differential f_x
        result = self.qp.solve(b)
        x = result.x
        c, s = math.cos(est.pitch), math.sin(est.pitch)
        g = self.robot
        balance = lean_balance_torque(
            self.config.lean, est.lean, est.lean_rate, est.com_height, axle_acceleration,
            self._total_mass, g.wheel_radius, self.config.gravity)
        q, dq, legs_x = m.q.tolist(), m.dq.tolist(), x.tolist()
        tau = [0.0] * 6
        model = self.body_model
        left_leg, right_leg = model.leg_kinematics(LEFT), model.leg_kinematics(RIGHT)
        f_right = scissor_force(self.config.legs, right_leg.axle[0], left_leg.axle[0],
                                right_leg.axle_velocity[0], left_leg.axle_velocity[0])
        yaw_torque = self.yaw.wheel_torque(n_z)
        for side, (w_x, w_z, w_n) in ((RIGHT, legs_x[0:3]), (LEFT, legs_x[3:6])):
            hip, knee, wheel = _JOINTS[side]
            legs = self.leg_model.torques(
                pitch=est.pitch, q_hip=q[hip], q_knee=q[knee], pitch_rate=est.pitch_rate,
                dq_hip=dq[hip], dq_knee=dq[knee], axle_acceleration=axle_acceleration,
                # torso frame -> world-aligned sagittal axes: v_nat = Ry(pitch) v_torso
                wrench=(c * w_x + s * w_z, -s * w_x + c * w_z, w_n),
            )
            leg, f_axle, turn = ((right_leg, f_right, yaw_torque) if side == RIGHT
                                 else (left_leg, -f_right, -yaw_torque))
            jac_x = leg.jacobian[0]  # axle x row over (hip, knee, wheel)
            tau[hip] = legs.hip + jac_x[0] * f_axle
            tau[knee] = legs.knee + jac_x[1] * f_axle
            tau[wheel] = legs.wheel + balance + turn
            if self.config.traction.enabled:
                slipping = bool(getattr(est, "slip", (False, False))[side])
                cap = wheel_torque_limit(self.config.traction, self.config.ground_friction,
                                         g.wheel_radius, float(est.wheel_load[side]), slipping)
                tau[wheel] = min(max(tau[wheel], -cap), cap)
        return tau, x, result

    def _flight(self, m: Measurements, est: EstimatedState, ref: BodyReferenceSample,
                wrench: np.ndarray):
        """Eq. 16-17 on hips and knees, Eq. 19 on the wheels."""
        f = self.config.flight
        model = self.body_model
        bias = model.bias_torques().tolist()
        tau = [0.0] * 6
        # The foot PD works in the torso frame (the paper's natural frame "always
        # coincides with the body frame"). In a gravity-aligned frame the legs would be
        # held still in the world while the torso pitches, and the hip torques doing so
        # push the torso further: measured, it doubles the flight pitch excursion.
        legs = [model.leg_kinematics(side) for side in (LEFT, RIGHT)]
        # foot: the wheel's lowest point, (x, z) [m] (y unused)
        feet = [(leg.axle[0], leg.axle[2] - model.wheel_radius) for leg in legs]
        if self._foot_x_offset is None:
            # In stance the wheels stand ahead of the torso CoM by whatever puts the whole
            # CoM over them; a step to the planner's wheel_x at liftoff would kick the
            # torso in pitch through the hips. Track the planner's x relative to liftoff.
            self._foot_x_offset = [foot[0] - ref.wheel_x for foot in feet]
        for side in (LEFT, RIGHT):
            hip, knee, wheel = _JOINTS[side]
            leg, (foot_x, foot_z) = legs[side], feet[side]
            foot_v = leg.axle_velocity
            x_ref = ref.wheel_x + self._foot_x_offset[side]
            force_x = f.foot_kp_x * (x_ref - foot_x) + f.foot_kd_x * (ref.wheel_vx - foot_v[0])
            force_z = (f.foot_kp_z * (ref.wheel_z - foot_z)
                       + f.foot_kd_z * (ref.wheel_vz - foot_v[2]))
            # J^T F over the x, z rows of the axle Jacobian; its columns: hip, knee, wheel
            jac_x, jac_z = leg.jacobian[0], leg.jacobian[2]
            for joint, col in ((hip, 0), (knee, 1)):
                tau[joint] = bias[joint] + (jac_x[col] * force_x + jac_z[col] * force_z)
        n_y = float(wrench[4])
        tau[2] = tau[5] = -f.flywheel_gain * n_y if f.flywheel else 0.0
        return tau, n_y
