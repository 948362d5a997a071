# The path scenario (scripts/start.sh --scenario path): the path follower
# (wheelleg_navigation) drives twice around a 10 m square with rounded corners, on the
# controller's odometry only, and jumps a box on the first side each lap.
#
# The world's box: the simulator reads this file after config/sim.yaml.
simulator:
  ros__parameters:
    world:
      obstacle_x: [4.5]          # near edge, on the first side (world x = odom x at start) [m]
      obstacle_depth: [0.2]      # along the path [m]
      obstacle_width: [1.5]      # across it, centred on the first side (y = 0) [m]
      obstacle_height: [0.2]     # [m]
path_follower:
  ros__parameters:
    duration: 60.0               # [s of sim time] both laps (73 m) at 1.5 m/s take ~52 s
    square:
      side: 10.0                 # [m]: the bounding box; the corners' radius below
      corner_radius: 2.0         # [m]: 0.75 rad/s at 1.5 m/s, half the planner's yaw limit
      laps: 2
    pursuit:                     # regulated pure pursuit (Nav2's defaults where given)
      desired_speed: 1.5         # [m/s] on the straight sides; half the planner's limit
      lookahead_time: 1.0        # [s] lookahead = 1.5 m at 1.5 m/s (Nav2: 1.5 s)
      min_lookahead: 0.6         # [m] (Nav2: 0.3 m, a robot a third of this size)
      max_lookahead: 2.0         # [m] (Nav2: 0.9 m)
      min_radius: 0.9            # [m] curvature regulation below this radius (Nav2: 0.90)
      max_yaw_rate: 1.0          # [rad/s] within the planner's 1.5 rad/s (its limits.*)
      max_lateral_acceleration: 2.0  # [m/s^2] within the planner's 3.37 m/s^2
      approach_deceleration: 0.5 # [m/s^2] to the goal, within the planner's 0.8 m/s^2
      goal_tolerance: 0.1        # [m] along the path
      search_window: 2.0         # [m]: more than a 50 Hz odom step at any speed
    jumps:                       # the box above, as the follower's map has it (odom)
      trigger_distance: 3.0      # [m] before the near edge: the jump is asked for
      last_call_distance: 2.3    # [m]: not asked by then (still turning): stop; a stop from
                                 #   1.5 m/s at the planner's 0.8 m/s^2, 1.6 m/s^3 takes 2.1 m
      straight_before: 0.3       # [m] yaw rate 0 from before the trigger point ...
      straight_after: 1.0        # [m] ... to beyond the far edge (the landing)
      yaw_acceleration: 0.8      # [rad/s^2] the planner's max_yaw_acceleration (limits.*)
      settle_margin: 0.1         # [s]: the last turn command's way to the planner
      position_margin: 0.0       # [m] the box asked longer at both ends (the odometry's
                                 #   error along the path): at 1.5 m/s the planner clears
                                 #   0.2 m of depth, not 0.3 (that needs 1.58 m/s)
      tolerance: 0.3             # [m] a pass this close to a mark is a jump
      x: [4.5]                   # near edge [m]
      y: [0.0]                   # [m]
      obstacle_height: [0.2]     # [m]: the planner adds its margin
      obstacle_depth: [0.2]      # [m]
      wheel_clearance: [0.0]     # [m]: 0 = the planner chooses H_pt
