# The default scenario: the paper's §4.1 (Xin et al. 2023). Played by the scenario
# node into a live graph (cmd_vel, jump_command at sim times) and by the in-process loop.
/**:
  ros__parameters:
    lead_time: 0.2                       # scenario node: jump commands go out this early,
                                         #   stamped with their due time [s]
    keep_alive_period: 0.1               # scenario node: the last cmd_vel is sent again this
                                         #   often [s of sim time], so that the planner's
                                         #   cmd_vel_timeout (0.5 s) holds it; 0 = never
    # (the /clock check and diagnostics timing: config/robot.yaml, as every node's)
    scenario:
      duration: 9.0                      # sim time of the run [s] (paper: to 9 s)
      speed_command_times: [0.0]         # when each forward-speed command is given [s]
      speed_commands: [2.0]              # forward speed [m/s]; the planner ramps 0 -> 2 m/s
                                         #   in 3 s (paper §4.1)
      jump_times: [3.35, 5.85]           # when each jump command is given [s] (paper §4.1)
      jump_clearances: [0.45, 0.45]      # H_pt [m], the wheels' lowest point at the apex
                                         #   (paper §4.1), sent as JumpCommand.wheel_clearance
                                         #   (no obstacle: obstacle_height 0)
