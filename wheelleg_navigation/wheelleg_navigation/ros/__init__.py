"""The path follower's node glue (rclpy)."""
