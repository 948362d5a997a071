"""A path follower for wheelleg: regulated pure pursuit on the robot's own odometry, with
jumps at marked points of the path."""
