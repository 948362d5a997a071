"""Controllers of the wheelleg robot (cores without rclpy, thin nodes)."""
