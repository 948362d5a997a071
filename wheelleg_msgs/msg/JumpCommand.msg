# A request to jump over a vertical obstacle (user -> planner, topic `jump_command`).
#
# Give the obstacle's top (obstacle_height), an explicit wheel clearance H_pt
# (wheel_clearance), or both; at least one must be > 0. An all-zero message is rejected by
# the planner and so does nothing.
#
# - obstacle_height only: the planner chooses H_pt = obstacle_height + a margin it derives
#   (the wheels' tracking error in flight plus the clearance it keeps above the box;
#   config/planner.yaml), and with a distance the smallest H_pt whose flight clears the
#   box's depth at the current speed;
# - wheel_clearance only: H_pt as given (the paper's H_pt; no obstacle is checked);
# - both: H_pt = wheel_clearance, rejected if it is below obstacle_height + that margin.
# The answer on `jump_status` gives the H_pt planned and the reason of a rejection.

# stamp: when the command was issued (sim time when use_sim_time is true).
# frame_id: unused (distances are measured along the robot's heading).
std_msgs/Header header

# Height of the obstacle's TOP above the ground [m]; 0 = no obstacle given.
float64 obstacle_height

# Wheel clearance asked for, H_pt [m]: height of the lowest point of the wheels above the
# ground at the apex of the jump; 0 = the planner chooses it from obstacle_height.
float64 wheel_clearance

# When true, the planner times the takeoff so that the wheels clear the obstacle; when
# false the jump starts at once.
bool has_distance

# Horizontal distance from the wheels' ground contact point to the obstacle's near
# edge, along the robot's heading (x of the natural frame) at the command's stamp [m].
float64 distance_to_obstacle

# Length of the obstacle along the heading [m]; 0 means unknown (treated as thin).
float64 obstacle_depth
