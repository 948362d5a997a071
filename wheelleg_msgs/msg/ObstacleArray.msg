# The obstacles ahead in one depth image, nearest first (wheelleg_perception's
# obstacle_detector). header: the image's stamp; frame_id: the odometry frame the robot's
# pose came from (the obstacles themselves are in the heading frame, see Obstacle).
std_msgs/Header header
Obstacle[] obstacles
