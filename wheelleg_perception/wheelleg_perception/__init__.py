"""Seeing obstacles with the depth camera: the ground and the boxes ahead of the robot."""
