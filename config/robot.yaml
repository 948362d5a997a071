# Settings every node of the graph shares (ROS 2 params file). scripts/start.sh and the
# launch files pass this file to every node before the node's own file; the in-process
# loop reads it the same way (wheelleg_common/settings.py: SharedSettings). Each value is
# here once: a node's own file does not repeat it.
/**:
  ros__parameters:
    # --- The world --------------------------------------------------------------------
    gravity: 9.81                   # [m/s^2] along -z of the world: standard gravity
    ground_friction: 1.0            # Coulomb coefficient [-] of the wheels on the default
                                    #   world's ground and boxes: rubber on a dry floor.
                                    #   The controller's QP cone |f_x| <= mu f_z (Eq. 13)
                                    #   and the planner's turn limits use it too
    # --- Frames (REP-103, REP-105); with several robots each gets "<name>/" ---------------
    odom_frame: "odom"              # odometry frame: the simulator's ground_truth/odom and
                                    #   the controller's /tf odom -> base_link
    base_frame: "base_link"         # the torso frame, the URDF's root link
    imu_frame: "imu_link"           # the IMU's frame (a fixed joint of the URDF)
    world_frame: "world"            # several robots: /tf_static world -> <name>/odom
    reference_frame: "base_footprint"  # frame of the planner's references and of the
                                    #   reference in wbc/status: the natural frame (x
                                    #   heading, z up, on the ground under the torso CoM)
    # --- Safety -----------------------------------------------------------------------
    safe_damping: 20.0              # [N m s/rad] hip/knee damping of the safe command
                                    #   (zero wheel torque): stops the legs folding fast
                                    #   without stiff feedback (explicit damping above ~300
                                    #   is unstable at 1 kHz physics)
    # --- The sim-time guard (wheelleg_common/clock_guard.py) ---------------------------
    max_clock_jump: 1.0             # [s of sim time] largest forward step of /clock (and
                                    #   of sensor stamps) from the last accepted one; a
                                    #   larger one is refused: the simulator publishes
                                    #   every 10 ms of sim time (sim.yaml clock_rate) and
                                    #   never catches up, so 100x that is not a simulator's
                                    #   (a 1e9 s /clock is a stranger's)
    clock_resync_count: 20          # [-] consecutive refused stamps that form a timeline of
                                    #   their own (each later than the previous by <=
                                    #   max_clock_jump) are followed: a restarted simulator,
                                    #   a replayed bag. 20 ticks = 0.2 s at 100 Hz; a stray
                                    #   message, or one stamp repeated, never moves the clock
    # --- Diagnostics (planner, controller, scenario player) ----------------------------
    diagnostics_period: 1.0         # [s of wall time] between two `diagnostics` messages
    diagnostics_warn_hold: 10.0     # [s of wall time] level WARN this long after a refused
                                    #   input, so that a reader at 1 Hz sees it
    # --- The motion envelope: where the robot stands and how fast it may move ---------
    # Given in the robot's own units (dimensional analysis: length L = L1 + L2, thigh +
    # shank, from the URDF; acceleration g; rate sqrt(g/L); speed sqrt(g L)), derived for
    # the robot at start (wheelleg_description: RobotModel.envelope), rounded to 6
    # significant digits. The planner plans within it, the controller's controlled stop
    # and plan check use it, the simulator starts the robot at its stand height.
    envelope:
      design:
        stand_leg_extension: 0.6    # H0: hip-to-axle distance in stance / L; knee bent
                                    #   1.85 rad with L1 = L2 (0.85 m torso CoM height on
                                    #   the default robot, paper sec. 4.1); checked at start
                                    #   against the leg's reach and the URDF's joint limits
        max_forward_speed: 0.9578263  # [sqrt(g L)] cmd_vel clamp: 3.0 m/s default, above
                                    #   the paper's 2 m/s run (sqrt(g L) = 3.13 m/s default)
        max_forward_acceleration: 0.08154944  # [g] speed ramp bound, 0.8 m/s^2 (with the
                                    #   jerk below 0 -> 2 m/s takes 2/0.8 + 0.8/1.6 = 3.0 s
                                    #   on the default robot, paper sec. 4.1)
        max_forward_jerk: 0.05207346  # [g sqrt(g/L)] ramp jerk bound, 1.6 m/s^3 default
        max_yaw_rate: 0.4789131     # [sqrt(g/L)] cmd_vel clamp, 1.5 rad/s default (not in
                                    #   the paper)
        max_yaw_acceleration: 0.08154944  # [g/L] the yaw-rate reference ramps at this (no
                                    #   step), 0.8 rad/s^2 default: at 2 m/s the lateral
                                    #   acceleration v x yaw rate then changes at 1.6 m/s^3,
                                    #   the forward ramp's jerk bound
      # 0.0 = derived from the URDF and the design above; another value overrides it
      stand_height: 0.0             # H0 [m]: 0.85 default
      max_forward_speed: 0.0        # [m/s]: 3.0 default
      max_forward_acceleration: 0.0 # [m/s^2]: 0.8 default
      max_forward_jerk: 0.0         # [m/s^3]: 1.6 default
      max_yaw_rate: 0.0             # [rad/s]: 1.5 default
      max_yaw_acceleration: 0.0     # [rad/s^2]: 0.8 default
