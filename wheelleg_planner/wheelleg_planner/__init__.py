"""Jump and trajectory planner of the wheelleg robot (Xin et al. 2023, §2).

Plain Python cores, no rclpy: :mod:`.planner` is the entry point a node or the
in-process harness calls; the other modules each hold one piece of the plan.
"""
