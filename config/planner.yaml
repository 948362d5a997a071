# Jump / trajectory planner parameters (ROS 2 params file; the planner core reads the
# keys under `planner.` with wheelleg_planner.config.load_planner_config).
# Heights are of the torso CoM or the wheel bottom above the ground, natural frame.
# Robot data (torso mass, link lengths, wheel radius, knee torque limit) is not here:
# the node takes it from the URDF.
/**:
  ros__parameters:
    planner:
      # --- Jump key points (Xin et al. 2023, §2, Table 1, Eq. 8) -------------------
      gravity: 9.81                 # g [m/s^2]; must match the simulator's gravity
      stand_height: 0.85            # H0 [m], torso CoM in stance; DESIGN.md §3 suggestion
      liftoff_height: 1.00          # H1 [m], torso CoM at liftoff; DESIGN.md §3 (below the
                                    #   1.25 m of fully stretched legs, DESIGN.md §2)
      retracted_height: 0.80        # H_s [m], torso CoM to wheel bottom with the legs
                                    #   retracted in flight; DESIGN.md §3
      min_jump_height: 0.25         # smallest H_pt [m]; must exceed H1 - H_s = 0.20 so that
                                    #   v1 > 0 (Eq. 8); paper Fig. 4 uses 0.25/0.35/0.45
      max_jump_height: 0.515        # largest H_pt [m]: where the knee torque rule binds
                                    #   (buffer 359 of the 360 N m allowed); the paper flies
                                    #   up to 0.45 (Fig. 4). Flown in the in-process loop at
                                    #   0-2.5 m/s, no fall; needed by a 0.45 m box top (H_pt
                                    #   top + 0.043 m margin = 0.493 m)
      buffer_dip: 0.17              # [m], the buffer's lowest torso CoM is H0 - dip (DESIGN.md
                                    #   §3: the 0.17 m dip of the 0.45 m jump). The buffer is
                                    #   two Eq. 9 cubics, (H0, -v3) -> (H0 - dip, 0) -> (H0, 0)
                                    #   (jump_plan.BufferShape): its duration follows from v3,
                                    #   the dip and the grip limit below (0.45 m: 0.149 +
                                    #   0.357 s, z'' +29.9 at touchdown, -8.0 m/s^2 at the end)
      min_wheel_load_fraction: 0.3  # [-], no ground phase (takeoff, buffer, stance) may ask
                                    #   a torso z'' that leaves less than this share of the
                                    #   static wheel load M g / 2 (250 N): the ground force is
                                    #   M (g + (1 - kappa) z''), so z'' >= -(1 - 0.3) g /
                                    #   (1 - kappa) = -8.0 m/s^2 with kappa 0.142 (a single
                                    #   buffer cubic of 0.4 s ended at -14.1: the legs pulled
                                    #   the wheels, 29 N left). 0.3 x 250 = 75 N per wheel keeps
                                    #   the controller's contact_on (60 N, controller.yaml) and
                                    #   mu x 75 N of traction (the QP's F_x < ~46 N in all)
      min_buffer_torso_height: 0.65 # [m]; lowest torso CoM the buffer may plan: hip-to-axle
                                    #   0.40 m = knee bent 133 deg with 0.5 m links; keep in
                                    #   step with the URDF's knee range
      torque_safety_factor: 0.9     # [-]; planned knee torque <= limit x factor; leaves 10 %
                                    #   of the actuator for the controller's feedback
      # --- Reference fields -----------------------------------------------------------
      wheel_x: 0.0                  # [m], wheel bottom x relative to the torso CoM; the hips
                                    #   sit at x = 0 under the CoM (DESIGN.md §2)
      pitch_reference: 0.0          # [rad], torso pitch reference (paper keeps it level)
      # --- Forward speed and yaw rate (cmd_vel) ---------------------------------------
      max_forward_speed: 3.0        # [m/s], cmd_vel clamp; above the paper's 2 m/s run
      max_forward_acceleration: 0.8 # [m/s^2], ramp bound; with the jerk below 0 -> 2 m/s
                                    #   takes 2/0.8 + 0.8/1.6 = 3.0 s (paper §4.1)
      max_forward_jerk: 1.6         # [m/s^3], ramp jerk bound (see above)
      max_yaw_rate: 1.5             # [rad/s], cmd_vel clamp; not in the paper
      max_yaw_acceleration: 0.8     # [rad/s^2], the yaw-rate reference ramps at this (no
                                    #   step): at the paper's 2 m/s the lateral acceleration
                                    #   v x yaw rate then changes at 2 x 0.8 = 1.6 m/s^3, the
                                    #   forward ramp's jerk bound; 0 -> 0.5 rad/s in 0.63 s
      ground_friction: 1.0          # mu [-] of the wheels on the ground; as config/sim.yaml
                                    #   world.ground_friction (1.0)
      lateral_friction_fraction: 0.5  # [-], turning (lateral acceleration v x yaw rate) may
                                    #   use at most this share of mu g: the rest is left for
                                    #   the forward force of the speed loop and the ramp, and
                                    #   for a ground less grippy than the simulator's
      max_turn_lean: 0.2            # [rad], the controller leans into a turn by atan(a / g)
                                    #   (roll_balance.py), here at most 0.2 rad (the legs'
                                    #   lengths differ by 0.3 m x sin 0.2 = 6 cm): the
                                    #   tipping limit is g tan(0.2) + (1 -
                                    #   min_wheel_load_fraction) g (track/2) / h_com (the
                                    #   inner wheel keeps 30 % of its load beyond the lean;
                                    #   track and CoM height from the URDF) = 1.99 + 1.39 =
                                    #   3.37 m/s^2, below the friction share 4.9 m/s^2
      # --- Jump command limits and obstacle timing ------------------------------------
      max_jump_speed: 2.5           # [m/s], no jump above this forward speed; the paper
                                    #   jumps at 2 m/s, a margin above it
      min_timed_jump_speed: 0.3     # [m/s], no obstacle-timed jump below this liftoff speed
                                    #   (the wheels would not cover an edge in the flight
                                    #   time; in practice boxes need >= 1.4 m/s, README)
      max_takeoff_delay: 5.0        # [s], an obstacle-timed takeoff waits at most this
                                    #   (velocity commands are held meanwhile)
      wheel_height_tracking_error: 0.013  # [m], the wheels may fly this much below their
                                    #   plan (measured in the in-process loop: ~1.3 cm below
                                    #   it on the way down, 0.45 m jumps at 2 m/s)
      wheel_x_tracking_error: 0.0   # [m], ... and this far before or behind their modelled
                                    #   x (the box is widened by it at both ends). 0: measured
                                    #   against the whole-body model, the wheels lag in x (up
                                    #   to 7 cm rising, 2-3 cm at touchdown) as they lag in
                                    #   height, so that their path (height at a given x) lies
                                    #   0.4-5 cm above the planned one; the height error above
                                    #   covers the rest. > 0 for a controller that tracks x
                                    #   worse (0.03 costs ~2 cm of clearance over a box)
      required_obstacle_clearance: 0.03  # [m], the wheels keep at least this from the box
                                    #   (disc to box, measured from ground truth). H_pt >=
                                    #   top + 0.013 + 0.03 = top + 0.043 m; a deeper box gets
                                    #   the smallest H_pt whose flight clears its depth
      timing_grid_step: 0.001       # [s], time grid of the clearance check and delay search
                                    #   (2 mm of travel at 2 m/s)
      # --- Beyond the paper -------------------------------------------------------------
      whole_body_ballistics: true   # [-] true: Eq. 8 with the legs' mass (22 % of the robot;
                                    #   the whole CoM flies ballistically, kappa from the
                                    #   URDF); false: the paper's Eq. 8 (torso ballistic),
                                    #   which gives 0.35 m of wheel clearance for 0.45 m
    # --- Node (wheelleg_planner/planner_node.py) -----------------------------------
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
    frame_id: "base_footprint"      # frame of the references: the natural frame (x heading,
                                    #   z up, on the ground under the torso CoM)
    max_clock_jump: 1.0             # [s of sim time] largest forward step of /clock from
                                    #   the last accepted one; a larger one is refused
                                    #   (wheelleg_common/sim_clock.py): the simulator
                                    #   publishes every 10 ms of sim time (sim.yaml
                                    #   clock_rate) and never catches up (free-running it
                                    #   restarts its schedule), so 100x that is not a
                                    #   simulator's (a 1e9 s /clock is a stranger's)
    clock_resync_count: 20          # [-] consecutive refused /clock ticks that form a
                                    #   timeline of their own (each later than the previous
                                    #   by <= max_clock_jump) are followed: a restarted
                                    #   simulator, a replayed bag. 20 ticks = 0.2 s at
                                    #   100 Hz; a stray message, or one stamp repeated,
                                    #   never moves the clock
    diagnostics_period: 1.0         # [s of wall time] between two `diagnostics` messages
                                    #   (DiagnosticArray, status "planner"; as the simulator)
    diagnostics_warn_hold: 10.0     # [s of wall time] level WARN (ERROR: /clock refused
                                    #   and none accepted) this long after a refused input,
                                    #   so that a reader at 1 Hz sees it
