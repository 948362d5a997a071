# Whole-body torque controller (wheelleg_control/whole_body_controller.py), paper §3.
# Robot data (masses, lengths, hip offsets, torque limits) come from the URDF; every
# size-dependent value is derived from it (see plan_limits below).
/**:
  ros__parameters:
    # --- Node (wheelleg_control/node_config.py, controller_session.py) ----------------
    require_reference: true        # answer no state before the planner's first body_plan
                                   #   (false: balance in place without a planner)
    stale_timeout: 0.5             # wall time without joint_states: safe command [s]
    publish_effort_array: false    # also std_msgs/Float64MultiArray on effort_commands
    status_rate: 100.0             # wbc/status rate [Hz of sim time]; 0 = every tick. Like
                                   #   ros2_control's state_publish_rate: each status costs
                                   #   the control loop ~100 us of CPU (measured in the node),
                                   #   8 % of a lockstep period with the recorder on; ticks
                                   #   with a warning or error always get one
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
                                   #   simulator takes joint_commands, wheelleg_ros/
                                   #   gid_inbox.py): only the planner's GID plans.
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
                                   #   body_plan, body_reference, joint_states, imu/data
                                   #   (publisher_watch.py): a second one is reported at
                                   #   ERROR within 1 s
    # plan_limits, stop and controller: DERIVED keys hold 0.0 = computed at start from the
    # URDF (robot_description) and controller.design (wheelleg_control/
    # controller_parameters.py), rounded to 6 significant digits; any other value
    # overrides the derivation. The comment gives the default robot's (wheelleg.urdf)
    # derived value. Units of the design block: L = L1 + L2 (thigh + shank), w0 =
    # sqrt(g / L) (3.13 rad/s on the default robot), M the whole robot's mass, m_b the
    # torso's, M g / 2 the static wheel load.
    plan_limits:                   # what a received body_plan may ask (plan_check.py)
      max_forward_speed: 0.0       # [m/s] derived: the planner's max_forward_speed (3.0)
      max_yaw_rate: 0.0            # [rad/s] derived: the planner's max_yaw_rate (1.5)
      max_tilt: 0.5                # |roll|, |pitch| reference [rad]: well inside the
                                   #   0.8 rad that metrics.py calls a fall
      max_vertical_acceleration: 40.0  # |torso z''| [m/s^2] (an acceleration: the same
                                   #   for a similar robot): the 0.45 m jump plans 25
                                   #   (takeoff) and 28 (buffer) on the default robot
      max_forward_acceleration: 8.0  # |forward speed'| [m/s^2]: on the ground the wheels
                                   #   give at most the QP's friction cone, 0.8 mu g = 7.8;
                                   #   the planner ramps at 0.8 and its whole-body flight
                                   #   speed reaches 4.5 (0.515 m jump)
      max_yaw_acceleration: 0.0    # |yaw rate'| [rad/s^2] derived: design.
                                   #   plan_max_yaw_acceleration x g / L (38.0)
      max_flight_time: 0.0         # longest FLIGHT phase [s] derived: design.
                                   #   plan_max_flight_time x sqrt(L / g) (1.2)
    stop:                          # the controlled stop when the planner is silent, and the
                                   #   bounds of the blend back to its plan (stop_plan.py,
                                   #   reference_blend.py). The first four are derived from
                                   #   config/planner.yaml for the same URDF (one source)
      stand_height: 0.0            # H0 [m], derived: the planner's stand_height (0.85)
      max_forward_acceleration: 0.0  # [m/s^2], derived: the planner's (0.8): 2 m/s
                                   #   stops in 2/0.8 + 0.8/1.6 = 3.0 s
      max_forward_jerk: 0.0        # [m/s^3], derived: the planner's (1.6)
      max_yaw_acceleration: 0.0    # [rad/s^2], derived: the planner's (0.8)
      max_height_speed: 0.0        # |torso z'| [m/s] back to H0, derived: design.
                                   #   stop_max_height_speed x sqrt(g L) (0.1)
      max_height_acceleration: 0.5  # |torso z''| [m/s^2]: 20 N of the 40 kg torso
    # --- /tf and /tf_static (tf_frames.py; the messages: ros/tf_publisher.py) ----------
    publish_tf: true               # /tf: odom -> base_link from the estimate (dead-reckoned
                                   #   x, y; ground truth stays on ground_truth/odom) and
                                   #   the joints' links from joint_states, as
                                   #   robot_state_publisher; /tf_static: the fixed joints'
    tf_rate: 20.0                  # /tf rate [Hz of sim time] (every 25th tick at 500 Hz):
                                   #   robot_state_publisher's default publish_frequency; tf2
                                   #   (RViz) interpolates between stamps, a 0.4 s flight
                                   #   gets 8 poses. Each /tf costs the controller ~260-370
                                   #   us (median, in the node, after the tick's
                                   #   joint_commands are out; the odometry is integrated
                                   #   then too), other ticks ~1 us: measured on 2 busy
                                   #   cores, 9 s lockstep with the recorder, +17 us per tick
                                   #   on average at 20 Hz (~2.5 % of the tick), +48 us at
                                   #   50 Hz (~6 %)
    frame_prefix: ""               # before every frame name, robot_state_publisher's
                                   #   parameter of that name: "robot1/" for several robots
    # --- odom (robot_odometry.py; the message: ros/messages.py) --------------------------
    odom_rate: 50.0                # odom (nav_msgs/Odometry, frame odom_frame, child
                                   #   base_link) [Hz of sim time]: diff_drive_controller's
                                   #   default publish_rate; the pose is /tf's odom ->
                                   #   base_link (integrated every tick), the same digits
    odom:                          # the odometry's error model: odom's covariances. Measured
                                   #   in the in-process loop, paper scenario (14.9 m, two
                                   #   jumps, 9 s), simulator imu_noise_model bmi088, against
                                   #   ground truth (docs/odometry.md)
      distance_variance_rate: 1.0e-5  # [m^2/m] along-track: 9 mm off over 14.7 m
                                   #   (8e-5 m/m; ~3 sigma of 1e-5 m^2/m x 14.7 m)
      heading_variance_rate: 3.0e-5   # [rad^2/s] heading 0.016 rad off after 9 s
                                   #   (0.016^2 / 9 = 2.8e-5): the gyro bias the estimator
                                   #   has not learnt yet
      height_variance: 1.0e-7      # [m^2] torso height: 2.4e-5 m rms in stance, 3.3e-4 m
                                   #   in flight (3e-4^2)
      tilt_variance: 3.0e-7        # [rad^2] roll, pitch: 5.5e-4 rad rms in stance
      speed_variance: 2.5e-5       # [m^2/s^2] linear velocity: 1.2e-3 m/s rms in stance,
                                   #   5.2e-3 in flight
      rate_variance: 3.0e-5        # [rad^2/s^2] angular velocity: the gyro's white noise,
                                   #   2.44e-4 rad/s/sqrt(Hz) x sqrt(500 Hz) = 5.5e-3 rad/s
    controller:
      design:                      # tuning choices, size-independent (see above)
        # --- wheel contact (estimator) ---
        contact_on_load: 0.2398466   # contact_on / (M g / 2): 60 N of 250 N default; the
                                     #   planner keeps >= 30 % (min_wheel_load_fraction)
        contact_off_load: 0.07994886 # contact_off / (M g / 2): 20 N default (hysteresis)
        contact_height: 0.03         # [L] a wheel regains contact only below this height
        contact_rise_speed: 0.01596377  # [sqrt(g L)] ... and rising slower (0.05 m/s)
        # --- Eq. 12 speed loop (adaptive sliding mode) ---
        speed_lambda: 15.96377       # lambda of s = de + lambda e [w0]: 50 1/s default
        speed_gain: 0.25             # k_s / m_b [-]: 10 kg default; k_s s feeds the
                                     #   measured acceleration back: with one tick of delay
                                     #   k_s >= m_b oscillates at 250 Hz
        switching_gain: 0.03997443   # c at the start [M g]: 20 N default
        switching_gain_max: 0.1199233  # bound of the adapted c [M g]: 60 N default
                                     #   (paper Fig. 8: F_x <= ~46 N)
        switching_rate: 0.1252036    # gamma of dc/dt = gamma (|s| - phi) [M w0]: 20 N s/m
        # --- Eq. 12 height and attitude PDs: natural frequency [w0] and damping ratio on
        # the torso's mass / inertia about its CoM (URDF) ---
        height_frequency: 4.515236   # 14.1 rad/s on the 40 kg torso: 8000 N/m default
        height_damping: 0.7071068    # 800 N s/m default
        roll_frequency: 8.400695     # 26.3 rad/s on I_xx 0.433 kg m^2: 300 N m/rad
        roll_damping: 0.8770583      # 20 N m s/rad default
        pitch_frequency: 8.743711    # 27.4 rad/s on I_yy 0.267 kg m^2: 200 N m/rad
        pitch_damping: 1.026979      # 15 N m s/rad default
        # --- QP ---
        f_z_max: 1.5                 # per-leg f_z bound / the vertical leg force the knee's
                                     #   torque limit holds at H0 (400 N m / 0.4 m = 1000 N
                                     #   default): 1500 N
        # --- flight (Eqs. 16-19): foot PD in the torso frame on one leg's mass ---
        foot_frequency_x: 6.088344   # 19 rad/s on the 5.5 kg leg: 2000 N/m default
        foot_damping_x: 0.2860388    # 60 N s/m default
        foot_frequency_z: 8.610218   # 27 rad/s: 4000 N/m default; less damping lags, then
        foot_damping_z: 0.5056499    #   overshoots the retraction: 150 N s/m default
        min_flight_time: 0.1566046   # contact believed this long after liftoff [sqrt(L/g)]:
                                     #   0.05 s default
        # --- yaw (yaw_control.py) on the whole robot's I_zz at H0 (1.04 kg m^2 default) ---
        yaw_bandwidth: 12.27741      # k_w / I_zz [w0]: 38 rad/s, 40 N m s/rad default.
                                     #   Stiff because a rolled robot steers: its wheels roll
                                     #   on their cambered rims, and at speed the turn's
                                     #   centripetal moment rolls it further. Measured, a 1 N
                                     #   x 0.2 s side nudge in the 0 -> 2 m/s ramp grew the
                                     #   yaw rate to 2.8e-2 rad/s at 15, < 5e-3 at 40
        yaw_integral: 4.899845       # k_i / I_zz [w0^2]: 50 N m/rad default (wheel scrub)
        yaw_moment_max: 0.5329924    # |N_z| bound [M g track / 2]: 40 N m default = 133 N of
                                     #   differential traction over the 0.3 m track
        # --- leg symmetry (leg_symmetry.py): the torso's I_zz about the whole CoM through
        # the axles' lever track^2 / 2 ---
        legs_frequency: 6.291999     # 19.7 rad/s: 4000 N/m default
        legs_damping: 0.6158475      # 250 N s/m default
        # --- traction (traction.py) ---
        torque_allowance: 0.6795787  # [I_wheel g / R]: 1.0 N m default, spins the
                                     #   0.0225 kg m^2 wheel up at 44 rad/s^2
        # --- lean balance (lean_balance.py): tau = M R (kp lean + kd lean') / 2 ---
        lean_kp: 2.038736            # [w0^2]: 20 1/s^2 default
        lean_kd: 3.192754            # [w0]: 10 1/s default
        # --- plan_limits and stop (above) ---
        plan_max_yaw_acceleration: 3.873598  # [g / L]: 38 rad/s^2 default: yaw.moment_max
                                     #   40 N m over the 1.04 kg m^2 is what the wheels can
                                     #   turn it; the planner ramps at 0.8
        plan_max_flight_time: 3.75851  # [sqrt(L / g)]: 1.2 s default: straight legs
                                     #   launched at max_vertical_acceleration over 0.4 L
                                     #   fly 1.15 s; the planner's highest jump flies 0.575 s
        stop_max_height_speed: 0.03192754  # [sqrt(g L)]: 0.1 m/s default
      estimator:
        contact_on: 0.0            # wheel load that means contact [N], derived (60.0)
        contact_off: 0.0           # wheel load that means no contact [N], derived (20.0)
        contact_height: 0.0        # [m] derived (0.03)
        contact_rise_speed: 0.0    # [m/s] derived (0.05): a landed wheel is still; just
                                   #   after liftoff it rises fast
        filter_time: 0.005         # low-pass time constant of differentiated rates [s]
                                   #   (set by the 500 Hz control rate, not the robot)
        accel_filter_time: 0.02    # low-pass of the forward acceleration fed to Eq. 12 [s]
        # Sensor filters and slip detection (estimator.py's EstimatorConfig says why each
        # value; sized for sim.yaml's BMI088 IMU preset at 500 Hz: sensor properties, not
        # the robot's size; a time constant or crossover of 0 turns that filter off)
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
      wrench:                      # Eq. 12 (derived from design, see above)
        speed_lambda: 0.0          # lambda [1/s] derived (50.0)
        speed_gain: 0.0            # k_s [kg] derived (10.0)
        switching_gain: 0.0        # c at the start [N] derived (20.0)
        switching_gain_max: 0.0    # bound of the adapted c [N] derived (60.0)
        switching_rate: 0.0        # gamma [N s/m] derived (20.0)
        boundary: 1.0              # phi, boundary layer of sat [m/s^2] (an acceleration:
                                   #   the same for a similar robot); c/phi is a gain on
                                   #   the measured acceleration
        height_kp: 0.0             # [N/m] derived (8000.0)
        height_kd: 0.0             # [N s/m] derived (800.0)
        roll_kp: 0.0               # [N m/rad] derived (300.0)
        roll_kd: 0.0               # [N m s/rad] derived (20.0)
        pitch_kp: 0.0              # [N m/rad] derived (200.0)
        pitch_kd: 0.0              # [N m s/rad] derived (15.0)
      qp:                          # Eqs. 13-14
        friction_margin: 0.8       # the cone uses mu = 0.8 x ground_friction [-]: the
                                   #   rest is for the feedback and the slope of a bump
        f_z_max: 0.0               # per-leg f_z bound [N] derived (1500.0)
        wrench_weight: [1.0, 1.0, 1.0, 10.0, 10.0, 10.0]     # Q on (F, N) errors
        regularization: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]   # P
        smoothness: [1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3]       # J
      flight:                      # Eqs. 16-19
        foot_kp_x: 0.0             # [N/m] derived (2000.0)
        foot_kd_x: 0.0             # [N s/m] derived (60.0)
        foot_kp_z: 0.0             # [N/m] derived (4000.0)
        foot_kd_z: 0.0             # [N s/m] derived (150.0)
        flywheel: true             # Eq. 19 on (false: tau_w = 0 in flight, paper Fig. 12)
        flywheel_gain: 1.0         # k of tau_w = -k N_y [-]
        min_flight_time: 0.0       # [s] derived (0.05)
      yaw:                         # N_z of Eq. 12 by differential wheel torque (yaw_control.py)
        rate_gain: 0.0             # k_w [N m s/rad] derived (40.0)
        integral_gain: 0.0         # k_i [N m/rad] derived (50.0)
        moment_max: 0.0            # |N_z| bound [N m] derived (40.0)
        inertia_pose_height: 0.0   # I_zz computed at this torso height [m], derived: the
                                   #   planner's stand_height (0.85)
      legs:                        # leg symmetry: spring between the axles (leg_symmetry.py)
        stiffness: 0.0             # [N/m] derived (4000.0)
        damping: 0.0               # [N s/m] derived (250.0)
      traction:                    # stance wheel torque <= R mu F_z + allowance (traction.py)
        enabled: true
        torque_allowance: 0.0      # [N m] derived (1.0)
        slip_friction_scale: 0.5   # [-] the cap's share of mu while the wheel slips
      payload:                     # a payload nobody told the controller about, our addition
                                   #   (payload_estimator.py): the stance wheel loads (from the
                                   #   leg torques) / g - the URDF's mass, low-passed
        enabled: true
        time_constant: 0.5         # [s]: settles in ~1.5 s of standing or cruising
        max_fraction: 0.5          # [-] |estimate| <= 20 kg on the 40 kg torso
        max_height_acceleration: 0.3  # [m/s^2] updated while the height reference is not
                                   #   accelerating (a crouch, a landing: held) ...
        max_vertical_speed: 0.05   # [m/s] ... and the torso moves up or down slower than this
        deadband: 0.5              # [kg] a smaller estimate is 0: 1 % of the robot, below
                                   #   what a URDF's masses are known to
      lean:                        # lean balance, our addition (lean_balance.py)
        enabled: true              # false: the paper's structure alone
        kp: 0.0                    # [1/s^2] on the CoM-ahead-of-axle lean, derived (20.0)
        kd: 0.0                    # [1/s] on its rate, derived (10.0)
