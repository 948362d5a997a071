# Whole-body torque controller (wheelleg_control/whole_body_controller.py), paper §3.
# Robot data (masses, lengths, hip offsets, torque limits) come from the URDF.
/**:
  ros__parameters:
    # --- Node (wheelleg_control/controller_node.py) ---------------------------------
    require_reference: true        # answer no state before the planner's first body_plan
                                   #   (false: balance in place without a planner)
    stale_timeout: 0.5             # wall time without joint_states: safe command [s]
    safe_damping: 20.0             # hip/knee damping of the safe command [N m s/rad]
    publish_effort_array: false    # also std_msgs/Float64MultiArray on effort_commands
    status_rate: 100.0             # wbc/status rate [Hz of sim time]; 0 = every tick. Like
                                   #   ros2_control's state_publish_rate: each status costs
                                   #   the control loop ~100 us of CPU (measured in the node),
                                   #   8 % of a lockstep period with the recorder on; ticks
                                   #   with a warning or error always get one
    frame_id: "base_footprint"     # frame of the tracked reference in wbc/status: the
                                   #   natural frame, as planner.yaml frame_id
    publisher_depth: 500           # history of joint_commands and wbc/status [messages]:
                                   #   1 s at 500 Hz (sim.yaml control_rate; wbc/status
                                   #   goes every tick while something is wrong), twice
                                   #   the 0.5 s a reliable subscriber (the recorder) may
                                   #   stall without losing a message: a reliable keep-last
                                   #   writer keeps the unacknowledged samples only up to its
                                   #   depth (it never blocks; a stalled reader loses the
                                   #   oldest). Measured (reader SIGSTOPped for 2 s, 500 Hz):
                                   #   depth 10 lost 996 of 2000 messages, 500 lost 2 (a
                                   #   0.5 s stall fitted the shared-memory transport's
                                   #   buffers at both: not a guarantee). Cost: publish time
                                   #   unchanged (JointState + WbcStatus ~100-130 us median
                                   #   at 10 and 500), +0.4 MB resident
    attribute_plans: true          # take body_plan with each message's publisher GID (rclpy
                                   #   jazzy's message info has none: through rcl, as the
                                   #   simulator takes joint_commands, wheelleg_sim/
                                   #   command_inbox.py): only the planner's GID plans.
                                   #   false (or where that cannot be set up): a plain
                                   #   subscription, plans attributed by what they say
                                   #   (reference_supervisor.py)
    planner_timeout: 1.0           # [s] planner silence (no body_reference, 100 Hz of sim
                                   #   time: 100 missed, for this long of both wall and sim
                                   #   time; or its body_plan publisher out of the graph
                                   #   this long) that makes the controller stop the robot
                                   #   itself (stop.*); 0 = never. Both clocks: a paused
                                   #   simulation is not a dead planner, and a fast one
                                   #   (RTF 4: 1 s sim = 0.25 s wall) does not make a busy
                                   #   planner dead. Measured: start.sh on 2 cores at load
                                   #   ~3 (the planner at nice 19), 40 s: longest gap
                                   #   0.38 s wall / 0.50 s sim (diagnostics
                                   #   body_reference_max_gap; half the timeout is logged):
                                   #   0.5 s would stop the robot on a busy machine. At
                                   #   2 m/s the robot goes 2 m more on the silent
                                   #   planner's last plan (a plan stays valid) first
    graph_period: 0.5              # [s wall] between two counts of the publishers of
                                   #   body_plan, body_reference, joint_states, imu/data:
                                   #   a second one is reported at ERROR within 1 s
    diagnostics_period: 1.0        # [s wall] between two `diagnostics` messages (status
                                   #   "controller", as the simulator and the planner)
    diagnostics_warn_hold: 10.0    # [s wall] diagnostics level WARN this long after a
                                   #   refused input, so that a reader at 1 Hz sees it (as
                                   #   planner.yaml); wbc/status carries each refusal once
    max_clock_jump: 1.0            # [s of sim time] largest forward step of the sensor
                                   #   stamps (joint_states, imu/data; and of /clock with
                                   #   use_sim_time) from the last accepted one; a larger one
                                   #   is refused (wheelleg_common/sim_clock.py), as
                                   #   planner.yaml max_clock_jump: states come every 2 ms
    clock_resync_count: 20         # [-] consecutive refused stamps that form a timeline of
                                   #   their own are followed (a restarted simulator: the
                                   #   controller starts over), as planner.yaml
    plan_limits:                   # what a received body_plan may ask (plan_check.py)
      max_forward_speed: 3.0       # [m/s], as planner.max_forward_speed
      max_yaw_rate: 1.5            # [rad/s], as planner.max_yaw_rate
      max_tilt: 0.5                # |roll|, |pitch| reference [rad]: well inside the
                                   #   0.8 rad that metrics.py calls a fall
      max_vertical_acceleration: 40.0  # |torso z''| [m/s^2]: the 0.45 m jump plans 25
                                   #   (takeoff) and 28 (buffer); 40 x 40 kg = 1600 N ~ the
                                   #   QP's 2 x f_z_max minus the weight
      max_forward_acceleration: 8.0  # |forward speed'| [m/s^2]: on the ground the wheels
                                   #   give at most the QP's friction cone, 0.8 mu g = 7.8;
                                   #   the planner ramps at 0.8 and its whole-body flight
                                   #   speed reaches 4.5 (0.515 m jump)
      max_yaw_acceleration: 38.0   # |yaw rate'| [rad/s^2]: controller.yaw.moment_max 40 N m
                                   #   over the robot's 1.04 kg m^2 (yaw_control.py) is all
                                   #   the wheels can turn it; the planner ramps at 0.8
      max_flight_time: 1.2         # longest FLIGHT phase [s]: straight legs launched at
                                   #   max_vertical_acceleration over the 0.4 m from H0 leave
                                   #   at sqrt(2 x 40 x 0.4) = 5.7 m/s, 2 v / g = 1.15 s; the
                                   #   planner's highest jump (0.515 m) flies 0.575 s
    stop:                          # the controlled stop when the planner is silent, and the
                                   #   bounds of the blend back to its plan (stop_plan.py,
                                   #   reference_blend.py). The first four are copies of
                                   #   config/planner.yaml, the source of truth
                                   #   (test_stop_plan.py checks them equal)
      stand_height: 0.85           # H0 [m], planner.stand_height
      max_forward_acceleration: 0.8  # [m/s^2], planner.max_forward_acceleration: 2 m/s
                                   #   stops in 2/0.8 + 0.8/1.6 = 3.0 s
      max_forward_jerk: 1.6        # [m/s^3], planner.max_forward_jerk
      max_yaw_acceleration: 0.8    # [rad/s^2], planner.max_yaw_acceleration
      max_height_speed: 0.1        # |torso z'| [m/s] back to H0 (outside a jump the
                                   #   planner holds H0: only a blend from another height)
      max_height_acceleration: 0.5  # |torso z''| [m/s^2]: 20 N of the 40 kg torso
    controller:
      gravity: 9.81                # [m/s^2], as config/sim.yaml world.gravity
      ground_friction: 1.0         # Coulomb coefficient [-], as config/sim.yaml
                                   #   world.ground_friction (the in-process loop and
                                   #   the battery pass the world's value)
      estimator:
        contact_on: 60.0           # wheel load that means contact [N] (static ~250 N/wheel)
        contact_off: 20.0          # wheel load that means no contact [N] (hysteresis)
        contact_height: 0.03       # a wheel regains contact only below this height [m]
        contact_rise_speed: 0.05   # ... and rising slower than this [m/s] (a landed wheel
                                   #   is still; just after liftoff it rises fast)
        filter_time: 0.005         # low-pass time constant of differentiated rates [s]
        accel_filter_time: 0.02    # low-pass of the forward acceleration fed to Eq. 12 [s]
        # Sensor filters and slip detection (estimator.py's EstimatorConfig says why each
        # value; sized for sim.yaml's BMI088 IMU preset at 500 Hz; a time constant or
        # crossover of 0 turns that filter off)
        gyro_bias_time:            2.0     # [s] gyro bias estimate time constant
        roll_ground_time:          1.0     # [s] roll from the axle line (flat ground)
        roll_ground_limit:         0.1     # [rad] larger roll errors are uneven ground: left out
        pitch_balance_time:        1.0     # [s] pitch from the balance on the wheels
        pitch_balance_limit:       0.1     # [rad] largest pitch error taken from one sample
        pitch_balance_deadband:    0.001   # [m] lean off the balance not blamed on the IMU
        pitch_balance_max_accel:   1.0     # [m/s^2] learnt only below this torso acceleration
        pitch_balance_max_speed:   0.05    # [m/s] ... and vertical speed
        pitch_balance_max_lean_rate: 0.05  # [m/s] ... and lean rate
        speed_crossover:           10.0    # [rad/s] odometry below, accelerometer above
        vertical_crossover:        2.0     # [rad/s] stance filter learning the vertical accel bias
        slip_threshold:            0.1     # [m/s] |rolling - axle ground speed|: 20 sigma of BMI088 noise
        slip_time:                 0.01    # [s] slip declared / cleared after this long
        slip_recovery_time:        0.5     # [s] no odometry this long: speed reset to it
        standstill_rate:           0.05    # [rad/s] standstill start: joint rates below this; 0 = off
      wrench:                      # Eq. 12
        speed_lambda: 50.0         # lambda of s = de + lambda e [1/s]: k_s lambda = 500 N
                                   #   per m/s of speed error (ramp error 0.05 m/s)
        speed_gain: 10.0           # k_s of F_x = k_s s + c sat(s/phi) [kg]; k_s s feeds the
                                   #   measured acceleration back: with the 40 kg torso and one
                                   #   tick of delay, k_s >= 40 kg oscillates at 250 Hz
        switching_gain: 20.0       # c at the start [N]
        switching_gain_max: 60.0   # bound of the adapted c [N] (paper Fig. 8: F_x <= ~46 N)
        switching_rate: 20.0       # gamma of dc/dt = gamma (|s| - phi) [N s/m]
        boundary: 1.0              # phi, boundary layer of sat [m/s^2]: c/phi is a gain on
                                   #   the measured acceleration, keep it below the torso mass
        height_kp: 8000.0          # [N/m]: 14 rad/s with the 40 kg torso
        height_kd: 800.0           # [N s/m]: damping ratio 0.7
        roll_kp: 300.0             # [N m/rad]
        roll_kd: 20.0              # [N m s/rad]
        pitch_kp: 200.0            # [N m/rad]: ~27 rad/s on the 0.27 kg m^2 torso
        pitch_kd: 15.0             # [N m s/rad]
      qp:                          # Eqs. 13-14
        friction_margin: 0.8       # the cone uses mu = 0.8 x ground_friction [-]: the
                                   #   rest is for the feedback and the slope of a bump
        f_z_max: 1500.0            # per-leg f_z bound [N]
        wrench_weight: [1.0, 1.0, 1.0, 10.0, 10.0, 10.0]     # Q on (F, N) errors
        regularization: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]   # P
        smoothness: [1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3]       # J
      flight:                      # Eqs. 16-19
        foot_kp_x: 2000.0          # [N/m]
        foot_kd_x: 60.0            # [N s/m]
        foot_kp_z: 4000.0          # [N/m] wheel height relative to the torso: ~30 rad/s
        foot_kd_z: 150.0           # [N s/m]  on a ~4 kg leg; less damping lags, then
                                   #   overshoots the retraction (0.49 m for 0.45)
        flywheel: true             # Eq. 19 on (false: tau_w = 0 in flight, paper Fig. 12)
        flywheel_gain: 1.0         # k of tau_w = -k N_y [-]
        min_flight_time: 0.05      # contact believed only this long after liftoff [s]
      yaw:                         # N_z of Eq. 12 by differential wheel torque (yaw_control.py)
        rate_gain: 40.0            # k_w [N m s/rad]: 37 rad/s on the robot's ~1.07 kg m^2.
                                   #   Stiff because a rolled robot steers: its wheels roll
                                   #   on their cambered rims, and at speed the turn's
                                   #   centripetal moment rolls it further. Measured, a 1 N
                                   #   x 0.2 s side nudge in the 0 -> 2 m/s ramp grew the yaw
                                   #   rate to 2.8e-2 rad/s with 15, stays below 5e-3 with 40
        integral_gain: 50.0        # k_i [N m/rad]: takes up the wheels' scrub in a turn
        moment_max: 40.0           # |N_z| bound [N m]: 40 / 0.3 m track = 133 N of
                                   #   differential traction, ~0.27 mu of the 500 N weight
        inertia_pose_height: 0.85  # I_zz computed at this stance torso height [m] (H0,
                                   #   planner.yaml stand_height)
      legs:                        # leg symmetry: spring between the axles (leg_symmetry.py)
        stiffness: 4000.0          # [N/m]: 0.15 m x 0.3 m x k = 180 N m/rad on the torso's
                                   #   0.43 kg m^2 yaw inertia: ~20 rad/s
        damping: 250.0             # [N s/m]: damping ratio ~0.7 at that rate
      traction:                    # stance wheel torque <= R mu F_z + allowance (traction.py)
        enabled: true
        torque_allowance: 1.0      # [N m]: spins the 0.0225 kg m^2 wheel up at 44 rad/s^2
                                   #   (the axle at 6.7 m/s^2)
        slip_friction_scale: 0.5   # [-] the cap's share of mu while the wheel slips
      lean:                        # lean balance, our addition (lean_balance.py)
        enabled: true              # false: the paper's structure alone
        kp: 20.0                   # [1/s^2] on the CoM-ahead-of-axle lean
        kd: 10.0                   # [1/s] on its rate
