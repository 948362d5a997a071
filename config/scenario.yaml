# The default scenario: the paper's §4.1 (Xin et al. 2023). Played by the scenario
# node into a live graph (cmd_vel, jump_command at sim times) and by the in-process loop.
/**:
  ros__parameters:
    lead_time: 0.2                       # scenario node: jump commands go out this early,
                                         #   stamped with their due time [s]
    # scenario node (wheelleg_planner/scenario_node.py): the /clock check and diagnostics,
    # as the planner's (config/planner.yaml); a scenario file without them gets these
    max_clock_jump: 1.0                  # [s of sim time] a larger forward step of /clock is
                                         #   refused (the simulator steps 10 ms a /clock)
    clock_resync_count: 20               # [-] refused ticks of a timeline of their own
                                         #   that are followed (a restarted simulator)
    diagnostics_period: 1.0              # [s of wall time] between `diagnostics` messages
    diagnostics_warn_hold: 10.0          # [s of wall time] WARN this long after a refusal
    scenario:
      duration: 9.0                      # sim time of the run [s] (paper: to 9 s)
      speed_command_times: [0.0]         # when each forward-speed command is given [s]
      speed_commands: [2.0]              # forward speed [m/s]; the planner ramps 0 -> 2 m/s
                                         #   in 3 s (paper §4.1)
      jump_times: [3.35, 5.85]           # when each jump command is given [s] (paper §4.1)
      jump_clearances: [0.45, 0.45]      # H_pt [m], the wheels' lowest point at the apex
                                         #   (paper §4.1), sent as JumpCommand.wheel_clearance
                                         #   (no obstacle: obstacle_height 0)
