"""State estimation from the IMU and the joint encoders only (no ground truth).

Natural frame: x along the torso's heading, z up, origin on the ground below the torso
CoM. Attitude and rates come from the IMU. In stance, height and vertical speed come
from the leg kinematics (axle below the torso, wheel of radius R on flat ground) and
the forward speed from wheel rolling (axle speed = R x absolute wheel spin rate, minus
the axle's motion relative to the torso). In flight they are integrated from the IMU's
specific force (a = R f + g). Wheel contact comes from the estimated wheel load with
hysteresis: the vertical ground force on each wheel from the torso-rooted leg dynamics,
F = J_c^{-T}(M ddq + h - tau), with ddq from differentiated joint rates.

Real sensors (see the simulator's imu_noise_model): the estimator filters them with
physics it knows, each filter off with its time constant or crossover 0:
- gyro bias: the roll and pitch rate axes' from the AHRS orientation (its change over a
  tick against the gyro), the yaw rate's from wheel odometry (two wheels rolling on the
  ground turn the robot at their speed difference over the track);
- roll from the ground: with both wheels on flat ground both axles are a wheel radius
  above it, so the axle-to-axle line is level: that corrects the AHRS's roll (which an
  accelerometer bias tilts by bias / g);
- pitch from the balance: a wheeled robot's whole CoM leans ahead of its wheels by
  h a / g on average, which the AHRS's pitch error (bias / g again) moves;
- forward speed: a complementary filter, wheel odometry below the crossover, the
  integrated accelerometer above it (the odometry carries the gyro's noise on the
  0.85 m lever of the torso about the axles), with the accelerometer's bias estimated;
- vertical accelerometer bias: learnt in stance against the leg kinematics, removed
  when flight is integrated;
- slip: per wheel, its rolling speed (R x absolute spin rate) against the axle's ground
  speed from the IMU-propagated torso speed and the leg kinematics: beyond
  slip_threshold for slip_time the wheel slips, and its odometry is left out (the
  forward speed is then the IMU-propagated one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheelleg_common.params import spec
from wheelleg_common.rotations import quat_to_rows, rows_to_rpy
from wheelleg_control.torso_frame_model import TorsoFrameModel


@dataclass(frozen=True)
class EstimatorConfig:
    """contact_on / contact_off: wheel-load thresholds of the hysteresis [N];
    contact_height: a wheel off the ground regains contact only when its estimated
    lowest point is below this height [m] and it rises slower than contact_rise_speed
    [m/s] (in flight the load estimate, which leaves out the torso's angular
    acceleration, is too noisy to decide alone: just after liftoff the wheel is still
    low, but rising), or when its load has lasted 3 filter_time (a load beyond the
    low-pass's transient is the ground's, whatever the height and vertical speed
    estimates, which a contact declared too early corrupts, say);
    filter_time: time constant of the differentiated rates (joint and axle) [s];
    accel_filter_time: time constant of the forward acceleration's low-pass [s] (it is
    fed back by Eq. 12's sliding surface; unfiltered, Bullet's step-to-step contact
    ripple drives that loop into a 250 Hz limit cycle).

    Sensor filters (module docstring): each one off with its time constant or crossover
    at 0, and all off is the estimator of the ideal sensors exactly. The values in
    config/controller.yaml are sized for the BMI088 preset of config/sim.yaml at the
    500 Hz control rate: see the comments here."""

    contact_on: float = spec(
        "wheel load that means contact; 0 = derived from the URDF", "N", low=0.0)
    contact_off: float = spec(
        "wheel load that means no contact (hysteresis); 0 = derived from the URDF", "N", low=0.0)
    contact_height: float = spec(
        "a wheel regains contact only below this height; 0 = derived from the URDF", "m", low=0.0)
    contact_rise_speed: float = spec(
        "... and rises slower than this; 0 = derived from the URDF", "m/s", low=0.0)
    filter_time: float = spec(
        "low-pass time constant of the differentiated joint and axle rates", "s", low=0.0)
    accel_filter_time: float = spec(
        "low-pass time constant of the forward acceleration fed to Eq. 12", "s", low=0.0)
    # Gyro bias estimate, time constant [s]: the BMI088's 1 deg/s turn-on offset is known
    # to 5 % within 6 s; its walk (8e-5 rad/s over a run) is far slower.
    gyro_bias_time: float = spec("gyro bias estimate time constant; 0 = off", "s", low=0.0)
    # Roll from the axle-to-axle line with both wheels rolling on flat ground, time
    # constant [s] (an accelerometer bias of 20 mg tilts the AHRS by 0.02 rad).
    roll_ground_time: float = spec(
        "roll from the axle line (flat ground), time constant; 0 = off", "s", low=0.0)
    # ... a larger roll error than this [rad] is uneven ground, not the sensor: left out.
    roll_ground_limit: float = spec(
        "larger roll errors are uneven ground: left out", "rad", low=0.0)
    # Pitch from the balance on the wheels, time constant [s]: on average the whole CoM
    # leans ahead of the wheel contacts by (h + R + 2 I_w / (M R)) a / g (h its height
    # above the axles, a the forward acceleration; the AHRS cannot tell an accelerometer
    # bias from a tilt: 20 mg is 0.02 rad, i.e. 12 mm of lean). What it corrects is the
    # balance point: an unmodelled CoM offset (a payload) is corrected alike.
    pitch_balance_time: float = spec(
        "pitch from the balance on the wheels, time constant; 0 = off", "s", low=0.0)
    # ... largest error taken from one sample [rad]
    pitch_balance_limit: float = spec(
        "largest pitch error taken from one sample", "rad", low=0.0)
    # ... a lean off the balance by less than this is not the IMU's [m]: the URDF's CoM
    # and the balance model (rolling friction, the legs' momentum) are not better known
    # (1 mm is 1.7 mrad of pitch); the excess beyond it is corrected.
    pitch_balance_deadband: float = spec(
        "lean off the balance not blamed on the IMU", "m", low=0.0)
    # ... learnt only while quasi-static (the angular momentum then changes little):
    # torso vertical and forward acceleration [m/s^2], vertical speed [m/s] and lean
    # rate [m/s] below these (not in takeoffs, flights, landings, buffers, speed steps).
    # Measured in the paper scenario with ideal sensors: the correction stays below
    # 0.6 mrad; with a 0.036 rad error (BMI088, seed 3) it is 2.6 mrad off after 5 s.
    pitch_balance_max_accel: float = spec(
        "the pitch balance is learnt only below this torso acceleration", "m/s^2", low=0.0)
    pitch_balance_max_speed: float = spec("... and vertical speed (pitch balance)", "m/s", low=0.0)
    pitch_balance_max_lean_rate: float = spec("... and lean rate (pitch balance)", "m/s", low=0.0)
    # Forward speed: complementary filter (damping 1), wheel odometry below this natural
    # frequency, the integrated accelerometer (its bias estimated) above [rad/s]. The
    # odometry carries the gyro's white noise on the torso's lever about the axles
    # (5.5e-3 rad/s x 0.85 m = 4.7e-3 m/s per sample); 10 rad/s leaves 1.5e-4 m/s of
    # tick-to-tick noise (measured, BMI088).
    speed_crossover: float = spec(
        "forward speed: wheel odometry below this frequency, the accelerometer above; "
        "0 = off", "rad/s", low=0.0)
    # Vertical speed filter in stance, only to learn the accelerometer's vertical bias
    # for the flight integration (0.3 m/s^2 of bias is 2.4 cm of height error after a
    # 0.4 s flight) [rad/s]. Slow: landing impacts perturb it less.
    vertical_crossover: float = spec(
        "stance filter learning the vertical accelerometer bias, crossover; 0 = off",
        "rad/s", low=0.0)
    # Slip: |wheel rolling speed - axle ground speed| beyond which a wheel's odometry is
    # left out and, after slip_time, the wheel is declared slipping [m/s]. Its noise at
    # 500 Hz (measured): 4.8e-3 m/s with the BMI088 (5.3e-3 with 19-bit encoders):
    # 0.1 is 20 sigma, and 5 % of the 2 m/s cruise. 14-bit encoders differentiated over
    # 2 ms make 0.074 m/s: then raise it to ~0.4 (5 sigma).
    slip_threshold: float = spec(
        "|wheel rolling speed - axle ground speed| beyond which a wheel slips", "m/s", low=0.0)
    # ... declared (and cleared) after this long beyond (below) the threshold [s]:
    # 5 ticks; touchdown's 4-6 ms of wheel-speed matching is not reported.
    slip_time: float = spec("slip declared / cleared after this long", "s", low=0.0)
    # ... with no wheel's odometry used for this long the speed is reset to the odometry
    # (the IMU-propagated speed has drifted off) [s].
    slip_recovery_time: float = spec(
        "no wheel odometry this long: the speed is reset to it", "s", low=0.0)
    # Standstill start: if the first sample after a reset shows the robot standing still
    # (every joint rate below this [rad/s], both wheels loaded), the gyro bias starts at
    # its reading (a still torso reads its bias, plus one sample of white noise: 5.5e-3
    # rad/s for the BMI088, against its 1 deg/s offset), the roll correction at the axle
    # line's and the pitch correction at the balance's (a robot standing still on its
    # wheels has its CoM over them). 0 = off.
    standstill_rate: float = spec(
        "standstill start: every joint rate below this; 0 = off", "rad/s", low=0.0)

    def __post_init__(self) -> None:
        if not 0.0 <= self.contact_off < self.contact_on:
            raise ValueError(
                f"need 0 <= contact_off < contact_on, got {self.contact_off}, {self.contact_on}")
        if not (self.filter_time >= 0.0 and self.accel_filter_time >= 0.0):
            raise ValueError(
                f"filter times must be >= 0 s, got {self.filter_time}, {self.accel_filter_time}")
        for name in ("gyro_bias_time", "roll_ground_time", "pitch_balance_time",
                     "pitch_balance_max_accel", "pitch_balance_max_speed",
                     "pitch_balance_max_lean_rate", "speed_crossover",
                     "vertical_crossover", "slip_time", "slip_recovery_time",
                     "standstill_rate", "pitch_balance_deadband"):
            value = getattr(self, name)
            if not (value >= 0.0 and math.isfinite(value)):
                raise ValueError(f"{name} must be finite and >= 0, got {value}")
        for name in ("slip_threshold", "roll_ground_limit", "pitch_balance_limit"):
            value = getattr(self, name)
            if not (value > 0.0 and math.isfinite(value)):
                raise ValueError(f"{name} must be finite and > 0, got {value}")


@dataclass(frozen=True)
class Measurements:
    """One sample of the sensors (what joint_states and imu/data carry)."""

    time: float  # [s]
    q: np.ndarray  # joint positions [rad], JOINT_NAMES order
    dq: np.ndarray  # joint velocities [rad/s]
    tau: np.ndarray  # applied joint efforts [N m]
    orientation: np.ndarray  # IMU orientation (x, y, z, w), world <- torso
    angular_velocity: np.ndarray  # IMU rate, torso frame [rad/s]
    specific_force: np.ndarray  # IMU linear acceleration incl. gravity, torso frame [m/s^2]


@dataclass(frozen=True)
class EstimatedState:
    """The torso's state in the natural frame and the legs' contact."""

    time: float  # [s]
    roll: float  # [rad]
    pitch: float  # [rad]
    yaw: float  # [rad]
    roll_rate: float  # [rad/s]
    pitch_rate: float  # [rad/s]
    yaw_rate: float  # about world z [rad/s]
    height: float  # torso CoM above the ground [m]
    vertical_velocity: float  # [m/s]
    forward_speed: float  # along the heading [m/s]
    forward_acceleration: float  # low-passed, see EstimatorConfig [m/s^2]
    axle_acceleration: np.ndarray  # per side (LEG_SIDES), along the heading [m/s^2]
    lean: float  # whole-robot CoM ahead of the mean axle, along the heading [m]
    lean_rate: float  # [m/s]
    com_height: float  # whole-robot CoM above the mean axle [m]
    wheel_load: np.ndarray  # per side, vertical ground force on the wheel [N]
    wheel_height: np.ndarray  # per side, lowest wheel point above the ground [m]
    contact: tuple[bool, bool]  # per side
    # per side: the wheel slips (rolling speed off its ground speed, see EstimatorConfig)
    slip: tuple[bool, bool]
    # per side: wheel rolling speed (R x absolute spin rate) minus the axle's estimated
    # ground speed, along the heading [m/s]
    slip_speed: np.ndarray
    gyro_bias: np.ndarray  # estimated gyro bias, torso frame [rad/s]
    accel_bias: np.ndarray  # estimated accelerometer bias, natural frame x, z [m/s^2]
    roll_offset: float  # estimated roll error of the IMU orientation [rad]
    pitch_offset: float  # estimated pitch error of the IMU orientation [rad]


class StateEstimator:
    """Recursive estimator; call :meth:`update` once per control tick."""

    def __init__(self, config: EstimatorConfig, model: TorsoFrameModel, gravity: float,
                 torso_mass: float) -> None:
        self.config = config
        self.model = model
        self.gravity = gravity
        self.torso_mass = torso_mass
        # balance of the whole robot on its wheels (pitch_balance_*): the CoM leans ahead
        # of the contacts by (h + R + 2 I_w / (M R)) a / g, I_w the wheels' spin inertia
        # (their angular momentum grows with the speed too), M the whole mass
        pin_model = model.model
        total = torso_mass + sum(pin_model.inertias[i].mass for i in range(1, pin_model.njoints))
        spin = sum(pin_model.inertias[i].inertia[1, 1] for i in range(1, pin_model.njoints)
                   if "wheel" in pin_model.names[i])
        self._wheel_spin_lever = spin / (total * model.wheel_radius)
        # A wheel loaded this long regains contact whatever its estimated height [s]: a
        # joint torque step (the controller's mode switch) makes a load transient that
        # decays with the rates' low-pass as exp(-t / filter_time), 5 % after 3 of them; a
        # load that lasts longer is the ground's (the height estimate can be wrong: a
        # contact declared too early resets the vertical speed from the kinematics).
        self.sustained_load_time = 3.0 * config.filter_time
        self.reset()

    def reset(self) -> None:
        """Forget the past (contact assumed on both wheels, no sensor bias known)."""
        self._last: Measurements | None = None
        self._ddq = [0.0] * 6  # joint accelerations [rad/s^2], JOINT_NAMES order
        self._last_dq: list[float] = []
        self._axle_speed = [0.0, 0.0]
        self._axle_accel = [0.0, 0.0]
        self._contact = [True, True]
        self._loaded_time = [0.0, 0.0]  # how long each wheel's load has meant contact [s]
        self._height = 0.0
        self._vz = 0.0
        self._vx = 0.0
        self._ax = 0.0
        self._gyro_bias = [0.0, 0.0, 0.0]  # torso frame [rad/s]
        self._roll_offset = 0.0  # roll error of the IMU orientation [rad]
        self._pitch_offset = 0.0  # pitch error of the IMU orientation [rad]
        self._accel_bias_x = 0.0  # accelerometer bias, natural frame x [m/s^2]
        self._accel_bias_z = 0.0  # ... and z [m/s^2]
        self._vz_imu = 0.0  # IMU-propagated vertical speed of the stance filter [m/s]
        self._slip = [False, False]
        self._slip_clock = [0.0, 0.0]  # how long the slip test has disagreed with the flag
        self._unused_time = 0.0  # on the ground with no wheel's odometry used [s]

    def update(self, m: Measurements) -> EstimatedState:
        """The state at ``m.time`` from this and the previous measurements.

        3-vectors are plain floats here (see torso_frame_model's docstring: numpy's
        per-call overhead on them cost most of the control tick)."""
        cfg = self.config
        last = self._last
        dt = 0.0 if last is None else m.time - last.time
        rot = quat_to_rows(m.orientation)
        roll, pitch, yaw = rows_to_rpy(rot)
        # heading frame: yaw removed; natural-frame vectors = Rz(yaw)^T (world vectors)
        tilt = _tilt(rot, math.cos(yaw), math.sin(yaw))  # natural <- torso, rows
        if self._roll_offset != 0.0 or self._pitch_offset != 0.0:
            # the roll the axles and the pitch the balance say the IMU is off by
            tilt = _turn_about_y(_turn_about_x(tilt, -self._roll_offset), -self._pitch_offset)
            roll, pitch = _tilt_roll_pitch(tilt)
        tilt_x, tilt_y, tilt_z = tilt
        raw = m.angular_velocity.tolist()  # torso frame
        bias = self._gyro_bias
        omega = [raw[0] - bias[0], raw[1] - bias[1], raw[2] - bias[2]]
        force = m.specific_force.tolist()
        accel_x = _dot(tilt_x, force) - self._accel_bias_x  # natural frame, a = R f + g
        accel_z = _dot(tilt_z, force) - self.gravity - self._accel_bias_z

        alpha = self._alpha(dt)
        dq = m.dq.tolist()
        if dt > 0.0:  # low-passed differences of the joint rates [rad/s^2]
            self._ddq = [a + alpha * ((v - v_last) / dt - a)
                         for a, v, v_last in zip(self._ddq, dq, self._last_dq)]
        self._last_dq = dq
        model = self.model
        # The legs' effective gravity is -f (torso_frame_model): f less the accelerometer
        # bias learnt in stance (natural x, z), or a bias would weigh the legs wrong and
        # with them the wheel loads (a -0.75 m/s^2 z bias read as a -1 kg payload)
        bx, bz = self._accel_bias_x, self._accel_bias_z
        model.update(m.q, m.dq, np.array(
            [force[i] - bx * tilt_x[i] - bz * tilt_z[i] for i in range(3)]))

        r_wheel = model.wheel_radius
        heights, vz_kin, vx_kin = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]
        loads, wheel_heights = [0.0, 0.0], [0.0, 0.0]
        # ground force on the wheel: tau = M ddq + h - J_c^T F  =>  J_c^T F = residual
        residual = model.dynamics_residual(np.array(self._ddq), m.tau)
        legs = (model.leg_kinematics(0), model.leg_kinematics(1))
        for side, leg in enumerate(legs):
            axle = leg.axle
            p_z = _dot(tilt_z, axle)  # axle below the torso CoM, natural frame
            v_rel = _add(_cross(omega, axle), leg.axle_velocity)  # torso frame
            v_rel_x, v_rel_z = _dot(tilt_x, v_rel), _dot(tilt_z, v_rel)
            axle_speed = r_wheel * (omega[1] + leg.spin_rate)
            heights[side] = -p_z + r_wheel
            vz_kin[side] = -v_rel_z
            vx_kin[side] = axle_speed - v_rel_x
            if dt > 0.0:
                raw_accel = (axle_speed - self._axle_speed[side]) / dt
                self._axle_accel[side] += alpha * (raw_accel - self._axle_accel[side])
            self._axle_speed[side] = axle_speed
            hip, knee, wheel = leg.joints
            loads[side] = _wheel_load(tilt_x, tilt_z, leg.contact_jacobian,
                                      (residual[hip], residual[knee], residual[wheel]))
            # lowest wheel point: from the last height estimate (in flight: IMU-integrated)
            wheel_heights[side] = self._height + self._vz * dt + p_z - r_wheel
            rising = self._vz + v_rel_z > cfg.contact_rise_speed
            loaded = loads[side] > cfg.contact_on
            self._loaded_time[side] = self._loaded_time[side] + dt if loaded else 0.0
            if self._contact[side] and loads[side] < cfg.contact_off:
                self._contact[side] = False
            elif not self._contact[side] and loaded and (
                    (wheel_heights[side] < cfg.contact_height and not rising)
                    or self._loaded_time[side] >= self.sustained_load_time):
                self._contact[side] = True

        # whole-robot CoM relative to the mid-axle point
        com, com_v = model.com_position_velocity(self.torso_mass)
        left, right = legs
        rel = _sub(com.tolist(), _mid(left.axle, right.axle))
        rel_v = _sub(_add(_cross(omega, rel), com_v.tolist()),
                     _mid(left.axle_velocity, right.axle_velocity))
        contact = (self._contact[0], self._contact[1])
        on_ground = contact[0] or contact[1]

        # forward speed: the torso speed each wheel's rolling implies (vx_kin) against
        # the IMU-propagated speed; the difference is that wheel's slip speed
        if last is None:  # start from the odometry
            v_imu = _contact_mean(vx_kin, contact) if on_ground else 0.0
        else:
            v_imu = self._vx + accel_x * dt
        slip_speed = [vx_kin[0] - v_imu, vx_kin[1] - v_imu]
        rolling = (contact[0] and abs(slip_speed[0]) < cfg.slip_threshold,
                   contact[1] and abs(slip_speed[1]) < cfg.slip_threshold)
        crossover = cfg.speed_crossover
        if crossover <= 0.0:  # odometry alone in stance, integrated IMU in flight
            self._vx = _contact_mean(vx_kin, contact) if on_ground else v_imu
        elif rolling[0] or rolling[1]:
            innovation = _contact_mean(vx_kin, rolling) - v_imu
            self._vx = v_imu + 2.0 * crossover * dt * innovation
            self._accel_bias_x -= crossover * crossover * dt * innovation
            self._unused_time = 0.0
        else:  # flight, or every wheel on the ground slipping: the IMU alone
            self._vx = v_imu
            if on_ground:
                self._unused_time += dt
                if self._unused_time > cfg.slip_recovery_time:  # the IMU has drifted off
                    self._vx = _contact_mean(vx_kin, contact)
                    self._unused_time = 0.0
        for side in (0, 1):  # declared after slip_time of disagreement, either way
            if not contact[side]:
                self._slip[side], self._slip_clock[side] = False, 0.0
                continue
            slipping = abs(slip_speed[side]) >= cfg.slip_threshold
            if slipping == self._slip[side]:
                self._slip_clock[side] = 0.0
                continue
            self._slip_clock[side] += dt
            if self._slip_clock[side] >= cfg.slip_time - 1e-12:
                self._slip[side], self._slip_clock[side] = slipping, 0.0

        if on_ground:
            self._height = _contact_mean(heights, contact)
            self._vz = _contact_mean(vz_kin, contact)
            if cfg.vertical_crossover > 0.0 and last is not None:  # learn the z bias
                w = cfg.vertical_crossover
                predicted = self._vz_imu + accel_z * dt
                innovation = self._vz - predicted
                self._vz_imu = predicted + 2.0 * w * dt * innovation
                self._accel_bias_z -= w * w * dt * innovation
            else:
                self._vz_imu = self._vz
        else:  # flight: integrate the IMU
            self._height += self._vz * dt + 0.5 * accel_z * dt * dt
            self._vz += accel_z * dt
            self._vz_imu = self._vz
        self._ax += self._alpha(dt, cfg.accel_filter_time) * (accel_x - self._ax)

        if last is None and cfg.standstill_rate > 0.0 and contact == (True, True) and max(
                abs(v) for v in dq) < cfg.standstill_rate:
            self._start_still(raw, tilt, legs, rel)
        if cfg.gyro_bias_time > 0.0 and last is not None and dt > 0.0:
            self._update_gyro_bias(last, m, raw, dt, legs, tilt_x, vx_kin, rolling)
        if (cfg.roll_ground_time > 0.0 and rolling[0] and rolling[1]
                and not (self._slip[0] or self._slip[1])):
            d = _sub(left.axle, right.axle)  # level on flat ground
            error = math.atan2(_dot(tilt_z, d), _dot(tilt_y, d))
            if abs(error) < cfg.roll_ground_limit:
                self._roll_offset += dt / (cfg.roll_ground_time + dt) * error
        lean, com_height = _dot(tilt_x, rel), _dot(tilt_z, rel)
        if (cfg.pitch_balance_time > 0.0 and rolling[0] and rolling[1]
                and not (self._slip[0] or self._slip[1])
                and abs(accel_z) < cfg.pitch_balance_max_accel
                and abs(self._ax) < cfg.pitch_balance_max_accel
                and abs(self._vz) < cfg.pitch_balance_max_speed
                and abs(_dot(tilt_x, rel_v)) < cfg.pitch_balance_max_lean_rate
                and com_height > 0.1):
            # the CoM leans ahead of the contacts (R below the axles) by (h + R) a / g,
            # and the wheels' spin-up moment adds 2 I_w / (M R) = 6 mm to the lever
            balanced = (com_height + r_wheel + self._wheel_spin_lever) * self._ax / self.gravity
            error = self._pitch_error(lean - balanced, com_height)
            self._pitch_offset += dt / (cfg.pitch_balance_time + dt) * error
        self._last = m
        return EstimatedState(
            time=m.time, roll=roll, pitch=pitch, yaw=yaw,
            roll_rate=_dot(tilt_x, omega), pitch_rate=_dot(tilt_y, omega),
            yaw_rate=_dot(tilt_z, omega), height=self._height, vertical_velocity=self._vz,
            forward_speed=self._vx, forward_acceleration=self._ax,
            axle_acceleration=np.array(self._axle_accel), lean=lean,
            lean_rate=_dot(tilt_x, rel_v), com_height=com_height,
            wheel_load=np.array(loads),
            wheel_height=np.array([0.0 if contact[0] else wheel_heights[0],
                                   0.0 if contact[1] else wheel_heights[1]]),
            contact=contact, slip=(self._slip[0], self._slip[1]),
            slip_speed=np.array(slip_speed), gyro_bias=np.array(bias),
            accel_bias=np.array([self._accel_bias_x, self._accel_bias_z]),
            roll_offset=self._roll_offset, pitch_offset=self._pitch_offset,
        )

    def _start_still(self, raw, tilt, legs, rel) -> None:
        """The sensor errors from a first sample standing still (standstill_rate). The
        estimate of this sample keeps the IMU's attitude; the next ones are corrected."""
        cfg = self.config
        if cfg.gyro_bias_time > 0.0:
            self._gyro_bias = [raw[0], raw[1], raw[2]]
        _, tilt_y, tilt_z = tilt
        left, right = legs
        if cfg.roll_ground_time > 0.0:
            d = _sub(left.axle, right.axle)
            error = math.atan2(_dot(tilt_z, d), _dot(tilt_y, d))
            if abs(error) < cfg.roll_ground_limit:
                self._roll_offset += error
        if cfg.pitch_balance_time > 0.0:
            height = _dot(tilt_z, rel)
            if height > 0.1:
                self._pitch_offset += self._pitch_error(_dot(tilt[0], rel), height)

    def _pitch_error(self, lean_error: float, com_height: float) -> float:
        """The pitch error [rad] a lean off the balance by ``lean_error`` [m] says, at a
        CoM ``com_height`` above the axles: beyond the deadband, within the limit."""
        cfg = self.config
        excess = abs(lean_error) - cfg.pitch_balance_deadband
        if excess <= 0.0:
            return 0.0
        error = math.copysign(excess, lean_error) / com_height
        return min(max(error, -cfg.pitch_balance_limit), cfg.pitch_balance_limit)

    def _update_gyro_bias(self, last: Measurements, m: Measurements, raw, dt: float, legs,
                          tilt_x, vx_kin, rolling) -> None:
        """The gyro bias for the next tick. Roll and pitch rate axes: the gyro against the
        AHRS orientation's change over the tick (its roll and pitch hold to gravity, so
        it knows their bias; its yaw drifts with the z bias: not used). Yaw rate axis:
        with both wheels rolling, their odometry speeds (vx_kin) disagree by
        -(yaw rate error) z x (axle_left - axle_right) along the heading."""
        bias = self._gyro_bias
        alpha = dt / (self.config.gyro_bias_time + dt)
        rate = _body_rate(last.orientation.tolist(), m.orientation.tolist(), dt)
        bias[0] += alpha * (raw[0] - rate[0] - bias[0])
        bias[1] += alpha * (raw[1] - rate[1] - bias[1])
        if rolling[0] and rolling[1] and not (self._slip[0] or self._slip[1]):
            left, right = legs
            d = _sub(left.axle, right.axle)
            lever = _dot(tilt_x, (-d[1], d[0], 0.0))  # tilt_x . (z x d), ~ -0.3 m
            if abs(lever) > 1e-3:
                bias[2] += alpha * (-(vx_kin[0] - vx_kin[1]) / lever)

    def _alpha(self, dt: float, tau: float | None = None) -> float:
        tau = self.config.filter_time if tau is None else tau
        return 1.0 if tau <= 0.0 or dt <= 0.0 else dt / (tau + dt)


# -- plain-float 3-vector helpers (sequences of 3 floats) ---------------------------------

def _tilt(rot, cy: float, sy: float) -> tuple[tuple[float, float, float], ...]:
    """Rows of Rz(yaw)^T R for R as row-major floats (rotations.quat_to_rows)."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    return ((cy * r00 + sy * r10, cy * r01 + sy * r11, cy * r02 + sy * r12),
            (-sy * r00 + cy * r10, -sy * r01 + cy * r11, -sy * r02 + cy * r12),
            (r20, r21, r22))


def _turn_about_x(rows, angle: float):
    """Rows of Rx(angle) T for T given as its three rows."""
    c, s = math.cos(angle), math.sin(angle)
    row_x, row_y, row_z = rows
    return (row_x,
            (c * row_y[0] - s * row_z[0], c * row_y[1] - s * row_z[1], c * row_y[2] - s * row_z[2]),
            (s * row_y[0] + c * row_z[0], s * row_y[1] + c * row_z[1], s * row_y[2] + c * row_z[2]))


def _turn_about_y(rows, angle: float):
    """Rows of Ry(angle) T for T given as its three rows."""
    c, s = math.cos(angle), math.sin(angle)
    row_x, row_y, row_z = rows
    return ((c * row_x[0] + s * row_z[0], c * row_x[1] + s * row_z[1],
             c * row_x[2] + s * row_z[2]),
            row_y,
            (-s * row_x[0] + c * row_z[0], -s * row_x[1] + c * row_z[1],
             -s * row_x[2] + c * row_z[2]))


def _tilt_roll_pitch(rows) -> tuple[float, float]:
    """(roll, pitch) of T = Ry(pitch) Rx(roll) given as its rows."""
    pitch = math.asin(min(max(-rows[2][0], -1.0), 1.0))
    return math.atan2(rows[2][1], rows[2][2]), pitch


def _body_rate(q0, q1, dt: float) -> tuple[float, float, float]:
    """Mean angular velocity [rad/s], body frame, turning quaternion q0 into q1 (x, y,
    z, w) in dt: the rotation vector of q0^-1 q1, over dt."""
    x0, y0, z0, w0 = q0
    x1, y1, z1, w1 = q1
    n = math.sqrt((x0 * x0 + y0 * y0 + z0 * z0 + w0 * w0) * (x1 * x1 + y1 * y1 + z1 * z1 + w1 * w1))
    # conj(q0) * q1
    w = (w0 * w1 + x0 * x1 + y0 * y1 + z0 * z1) / n
    x = (w0 * x1 - x0 * w1 - y0 * z1 + z0 * y1) / n
    y = (w0 * y1 + x0 * z1 - y0 * w1 - z0 * x1) / n
    z = (w0 * z1 - x0 * y1 + y0 * x1 - z0 * w1) / n
    if w < 0.0:
        x, y, z, w = -x, -y, -z, -w
    v = math.sqrt(x * x + y * y + z * z)
    if v < 1e-12:
        scale = 2.0 / dt
    else:
        scale = 2.0 * math.atan2(v, w) / (v * dt)
    return x * scale, y * scale, z * scale


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _add(a, b) -> tuple[float, float, float]:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _sub(a, b) -> tuple[float, float, float]:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _mid(a, b) -> tuple[float, float, float]:
    """0.5 (a + b)."""
    return (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2]))


def _cross(a, b) -> tuple[float, float, float]:
    """a x b."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _contact_mean(values, contact: tuple[bool, bool]) -> float:
    """Mean of the two sides' ``values`` over the sides in contact (at least one)."""
    if contact[0] and contact[1]:
        return (values[0] + values[1]) / 2
    return values[0] if contact[0] else values[1]


def _wheel_load(tilt_x, tilt_z, contact_jacobian, residual) -> float:
    """Vertical ground force on a wheel [N]: F_z of the F = (F_x, F_z) minimizing
    |jac^T F - residual|, jac the x and z rows (natural frame, rows ``tilt_x``,
    ``tilt_z`` of natural <- torso) of the contact Jacobian over the leg's three joints
    (torso frame, rows x, y, z), ``residual`` their M ddq + h - tau [N m]. By hand:
    the 2 x 2 normal equations; 0 where they are singular."""
    (cx0, cx1, cx2), (cy0, cy1, cy2), (cz0, cz1, cz2) = contact_jacobian
    tx0, tx1, tx2 = tilt_x
    tz0, tz1, tz2 = tilt_z
    jac_x = (tx0 * cx0 + tx1 * cy0 + tx2 * cz0, tx0 * cx1 + tx1 * cy1 + tx2 * cz1,
             tx0 * cx2 + tx1 * cy2 + tx2 * cz2)
    jac_z = (tz0 * cx0 + tz1 * cy0 + tz2 * cz0, tz0 * cx1 + tz1 * cy1 + tz2 * cz1,
             tz0 * cx2 + tz1 * cy2 + tz2 * cz2)
    a00, a01, a11 = _dot(jac_x, jac_x), _dot(jac_x, jac_z), _dot(jac_z, jac_z)
    rhs0, rhs1 = _dot(jac_x, residual), _dot(jac_z, residual)
    det = a00 * a11 - a01 * a01
    if abs(det) < 1e-12:  # straight legs: no torque measures the wheel load
        return 0.0
    return (a00 * rhs1 - a01 * rhs0) / det
