"""wheelleg simulator: the PyBullet world of the robot (rclpy-free core) and its node."""
