"""Shared, rclpy-free pieces of wheelleg: parameter files, robot description, joints."""
