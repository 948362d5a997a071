"""The obstacle detector's node glue (rclpy)."""
