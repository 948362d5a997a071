# One obstacle ahead of the robot, as the obstacle detector sees it in the depth camera
# (wheelleg_perception). Lengths in the heading frame: on the ground under base_link, x
# along the robot's heading, z up, at the image's stamp.

# Near edge, along the heading from base_link's ground point [m] (JumpCommand's
# distance_to_obstacle is from the wheels' contact point: about the same in stance).
float64 distance
float64 distance_sigma        # 1-sigma [m]
float64 height                # the obstacle's top above the ground [m]
float64 height_sigma          # 1-sigma [m]
# Far edge - near edge [m]: the obstacle's length along the heading if depth_known (the
# view goes on past it), else the part of it seen so far.
float64 depth
bool depth_known
uint32 points                 # the image points it was found from
