# A request to jump over a vertical obstacle (user -> planner, topic `jump_command`).
#
# An all-zero message is rejected by the planner (obstacle_height must be > 0) and so
# does nothing.

# stamp: when the command was issued (sim time when use_sim_time is true).
# frame_id: unused (distances are measured along the robot's heading).
std_msgs/Header header

# Wheel clearance asked for, H_pt [m]: height of the lowest point of the wheels above
# the ground at the apex of the jump (the obstacle's height plus any margin you want).
float64 obstacle_height

# When true, the planner times the takeoff so that the wheels clear the obstacle; when
# false the jump starts at once.
bool has_distance

# Horizontal distance from the wheels' ground contact point to the obstacle's near
# edge, along the robot's heading (x of the natural frame) at the command's stamp [m].
float64 distance_to_obstacle

# Length of the obstacle along the heading [m]; 0 means unknown (treated as thin).
float64 obstacle_depth
