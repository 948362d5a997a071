# Jump / trajectory planner parameters (ROS 2 params file, after config/robot.yaml; the
# planner core reads the keys under `planner.` with wheelleg_planner.parameters:
# planner_parameters, then planner_config_for(params, robot, envelope, ground_friction)
# for the robot of robot_description). Gravity, the ground friction, H0 and the speed,
# acceleration, jerk and yaw limits are not here: config/robot.yaml (shared settings,
# envelope). `ros2 param describe /planner NAME` gives each key's meaning, unit, range.
# Heights are of the torso CoM or the wheel bottom above the ground, natural frame.
# Robot data (masses, link lengths, wheel radius, hip offsets, knee torque limit) is not
# here: the node takes it from the URDF (robot_description).
#
# Three kinds of key:
# - DESIGN (planner.design.*): tuning choices that do not depend on the robot's size, in
#   the robot's own units (dimensional analysis, wheelleg_description/robot_model.py):
#   length L = L1 + L2 (thigh + shank), acceleration g, rate sqrt(g/L), speed sqrt(g L).
#   On the default robot (wheelleg.urdf: L = 1.0 m) lengths read as metres.
# - DERIVED (value 0.0): computed at start from the URDF and the design block, rounded to
#   6 significant digits; any other value overrides the derivation for that key. The
#   comment gives the default robot's derived value.
# - Plain values: size-independent choices in SI units.
/**:
  ros__parameters:
    planner:
      design:
        # --- Key heights (Xin et al. 2023, sec. 2, Table 1, Eq. 8): the hip-to-axle
        # distance each needs, as a fraction of L; checked at start against the leg's
        # reach and the hip and knee angle limits of the URDF (a robot that cannot hold
        # them is refused with the reason). Torso CoM height = hip drop (URDF hip origin)
        # + fraction x L + wheel radius.
        liftoff_leg_extension: 0.75 # H1: below a straight leg, which could push no more
        retracted_leg_extension: 0.55  # H_s: legs retracted in flight (0.80 m default)
        buffer_leg_extension: 0.4   # lowest torso CoM the buffer may plan: knee bent
                                    #   2.32 rad (133 deg) with L1 = L2, inside the URDF's
                                    #   2.8 rad (0.65 m default)
        buffer_dip: 0.17            # [L] the buffer's lowest torso CoM is H0 - dip (the
                                    #   0.17 m dip of the 0.45 m jump on the default robot).
                                    #   The buffer is two Eq. 9 cubics, (H0, -v3) -> (H0 -
                                    #   dip, 0) -> (H0, 0) (jump_plan.BufferShape): its
                                    #   duration follows from v3, the dip and the grip limit
                                    #   (min_wheel_load_fraction), so it scales as sqrt(L/g)
        min_jump_height: 0.25       # [L] smallest H_pt; must exceed H1 - H_s = 0.20 L so
                                    #   that v1 > 0 (Eq. 8); paper Fig. 4: 0.25/0.35/0.45 m
        max_jump_height: 0.515      # [L] largest H_pt; a derived max_jump_height is lowered
                                    #   to the highest H_pt whose plan passes the knee
                                    #   torque rule (to the mm). Default robot: 0.515 m is
                                    #   where the rule binds (buffer 359 of the 360 N m
                                    #   allowed); flown at 0-2.5 m/s in the in-process loop,
                                    #   no fall; needed by a 0.45 m box top (+ 0.043 margin)
        wheel_height_tracking_error: 0.013  # [L] the wheels may fly this much below their
                                    #   plan (measured in the in-process loop: ~1.3 cm on
                                    #   the default robot, 0.45 m jumps at 2 m/s)
        wheel_x_tracking_error: 0.0 # [L] ... and this far before or behind their modelled
                                    #   x (the box is widened by it at both ends). 0:
                                    #   measured against the whole-body model, the wheels
                                    #   lag in x (up to 7 cm rising, 2-3 cm at touchdown)
                                    #   as they lag in height, so that their path lies
                                    #   0.4-5 cm above the planned one; the height error
                                    #   covers the rest (0.03 costs ~2 cm of clearance)
        wheel_x: 0.0                # [L] wheel bottom x relative to the torso CoM in the
                                    #   references (0: under it)
        # --- Speeds as Froude numbers v / sqrt(g L) (sqrt(g L) = 3.13 m/s default) ----
        max_jump_speed: 0.7981886   # no jump above this forward speed: 2.5 m/s default
                                    #   (the paper jumps at 2 m/s, a margin above it)
        min_timed_jump_speed: 0.09578263  # no obstacle-timed jump below this liftoff
                                    #   speed (the wheels would not cover an edge in the
                                    #   flight time; boxes need >= 1.4 m/s): 0.3 m/s default
        # (the speed and yaw ramps' limits: envelope.design in config/robot.yaml)
      # --- Derived (0.0 = from the URDF and design; another value overrides) -----------
      liftoff_height: 0.0           # H1 [m] (design.liftoff_leg_extension): 1.00 default
      retracted_height: 0.0         # H_s [m], torso CoM to wheel bottom with the legs
                                    #   retracted (design.retracted_leg_extension): 0.80
      min_buffer_torso_height: 0.0  # [m] (design.buffer_leg_extension): 0.65 default
      buffer_dip: 0.0               # [m] (design.buffer_dip x L): 0.17 default
      min_jump_height: 0.0          # [m] (design x L): 0.25 default
      max_jump_height: 0.0          # [m] (design x L, capped by the torque rule): 0.515
      wheel_height_tracking_error: 0.0  # [m] (design x L): 0.013 default
      wheel_x_tracking_error: 0.0   # [m] (design x L): 0 default
      wheel_x: 0.0                  # [m] (design x L): 0 default
      max_jump_speed: 0.0           # [m/s]: 2.5 default
      min_timed_jump_speed: 0.0     # [m/s]: 0.3 default
      # --- Size-independent choices ----------------------------------------------------
      min_wheel_load_fraction: 0.3  # [-], no ground phase (takeoff, buffer, stance) may ask
                                    #   a torso z'' that leaves less than this share of the
                                    #   static wheel load M g / 2: the ground force is
                                    #   M (g + (1 - kappa) z''), so z'' >= -(1 - 0.3) g /
                                    #   (1 - kappa) = -8.0 m/s^2 with kappa 0.142 (a single
                                    #   buffer cubic of 0.4 s ended at -14.1: the legs pulled
                                    #   the wheels, 29 N of 250 left). 30 % of the static
                                    #   load keeps the controller's contact_on (24 %,
                                    #   controller.yaml) and mu x 30 % of traction
      torque_safety_factor: 0.9     # [-]; planned knee torque <= URDF limit x factor;
                                    #   leaves 10 % of the actuator for the feedback
      pitch_reference: 0.0          # [rad], torso pitch reference (paper keeps it level)
      lateral_friction_fraction: 0.5  # [-], turning (lateral acceleration v x yaw rate) may
                                    #   use at most this share of mu g: the rest is left for
                                    #   the forward force of the speed loop and the ramp, and
                                    #   for a ground less grippy than the simulator's
      max_turn_lean: 0.2            # [rad], the controller leans into a turn by atan(a / g)
                                    #   (roll_balance.py), here at most 0.2 rad: the
                                    #   tipping limit is g tan(0.2) + (1 -
                                    #   min_wheel_load_fraction) g (track/2) / h_com (the
                                    #   inner wheel keeps 30 % of its load beyond the lean;
                                    #   track and CoM height from the URDF) = 1.99 + 1.39 =
                                    #   3.37 m/s^2 on the default robot, below the friction
                                    #   share 4.9 m/s^2
      max_takeoff_delay: 5.0        # [s], an obstacle-timed takeoff waits at most this
                                    #   (velocity commands are held meanwhile)
      required_obstacle_clearance: 0.03  # [m], the wheels keep at least this from the box
                                    #   (disc to box, from ground truth): a margin against
                                    #   a real box, not scaled. H_pt >= top + tracking
                                    #   error + 0.03 (top + 0.043 m default); a deeper box
                                    #   gets the smallest H_pt whose flight clears its depth
      timing_grid_step: 0.001       # [s], time grid of the clearance check and delay search
                                    #   (2 mm of travel at 2 m/s)
      whole_body_ballistics: true   # [-] true: Eq. 8 with the legs' mass (22 % of the
                                    #   default robot; the whole CoM flies ballistically,
                                    #   kappa from the URDF); false: the paper's Eq. 8
                                    #   (torso ballistic), which gives 0.35 m of wheel
                                    #   clearance for 0.45 m asked
    # --- Node (wheelleg_planner/ros/planner_node.py, ros/planner_params.py) --------
    reference_rate: 100.0           # body_reference rate [Hz of sim time]: a view of the
                                    #   plan for people and plots (the controller samples
                                    #   body_plan itself); with sim time one per /clock
                                    #   crossing a multiple of 1/rate (sim.yaml clock_rate
                                    #   is 100 Hz: one per /clock)
    command_lead: 0.03              # [s] a command takes effect this long after the
                                    #   planner's clock, so that the new body_plan reaches
                                    #   the controller first: the clock lags by up to one
                                    #   /clock period (10 ms at clock_rate 100 Hz), plus
                                    #   two DDS hops (~1 ms wall each = ~4 ms sim at RTF
                                    #   4), with margin
    max_schedule_ahead: 10.0        # [s] a jump stamped further ahead of the clock is
                                    #   rejected at once with EVENT_REJECTED (a wall-clock
                                    #   stamp on a sim-time graph is ~1.8e9 s ahead);
                                    #   2 x max_takeoff_delay
    max_command_age: 1.0            # [s] a jump stamped further before the clock is
                                    #   rejected (stale: it must not fire now); stamp 0 is
                                    #   "now". A command that reaches the planner at all is
                                    #   milliseconds old (DDS); 1 s allows a slow sender
                                    #   (a CLI waiting for a match) and is ~1 m of travel
                                    #   at 1 m/s, where an obstacle distance goes stale
    plan_history: 1.0               # [s] the published body_plan keeps this much of the
                                    #   past (a late subscriber needs only the present)
    cmd_vel_stamped: false          # true: cmd_vel is geometry_msgs/TwistStamped
    cmd_vel_timeout: 0.5            # [s of the node's clock: sim time with use_sim_time]
                                    #   no cmd_vel this long while the robot was commanded to
                                    #   move: it is stopped, ramped at the limits (after a
                                    #   jump in progress), WARN on diagnostics until the next
                                    #   cmd_vel; 0 = off. diff_drive_controller's default: a
                                    #   commander publishes cmd_vel at >= 2 Hz (teleop and
                                    #   Nav2 at 10-20 Hz; scripts/drive at 10 Hz, the scenario
                                    #   player's keep_alive_period 0.1 s); a repeat of the
                                    #   last cmd_vel only keeps it alive (nothing replanned)
    # --- The `jump` action (wheelleg_msgs/action/Jump; jump_action.py, jump_goals.py) -
    action_landing_window: 1.0      # [s of sim time] the result's landing is measured this
                                    #   long after touchdown (speed error RMS, tilt); as the
                                    #   metrics' "1 s after landing" (README)
    action_upright_tilt: 0.5        # [rad] the result says upright if |pitch| and |roll|
                                    #   stayed below this from takeoff to the window's end;
                                    #   flights measured stay within 0.08 rad (README), the
                                    #   fall without the flywheel term passed 0.45 rad
    action_feedback_period: 0.1     # [s of sim time] feedback between phase changes
    action_clock_timeout: 5.0       # [s of wall time] a goal whose jump sees no /clock this
                                    #   long is aborted (stopped simulator); as the
                                    #   simulator's lockstep_timeout
