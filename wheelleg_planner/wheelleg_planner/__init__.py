"""Jump and trajectory planner of the wheelleg robot (Xin et al. 2023, §2).

Plain Python cores, no rclpy: :mod:`.planner` is the entry point a node or the
in-process harness calls; :mod:`.session` holds the planner node's rules (commands
admitted or refused, jump_status, counts) and :mod:`.jump_goals` the jump action's; the
other modules each hold one piece. The node glue is in :mod:`.ros`.
"""
