"""The lockstep progress contract between the simulator and its peers (no rclpy).

A lockstep peer (the planner, the scenario player) publishes std_msgs/Header on
:data:`PROGRESS_TOPIC` (relative: in its robot's namespace) after each /clock tick it
has handled: stamp = that sim time, frame_id = its fully qualified node name. A stamp
of :data:`DONE_SEC` s says it is done. The simulator side: wheelleg_sim.lockstep_peers;
the peers' side: wheelleg_ros.lockstep_progress.
"""

#: The topic, relative to the peer's namespace.
PROGRESS_TOPIC = "lockstep_progress"
#: A progress stamp at this many seconds says "done" (the largest int32 second).
DONE_SEC = 2**31 - 1
