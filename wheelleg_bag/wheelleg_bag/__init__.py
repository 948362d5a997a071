"""Recording and replay of wheelleg runs as rosbag2-layout MCAP bags."""
