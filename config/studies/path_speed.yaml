# The path scenario (config/path_follower.yaml: twice around the 10 m square with 2 m
# corners on the robot's own odometry, a 0.2 m box jumped each lap) at three cruise
# speeds: cross-track error from ground truth, odometry drift per lap, box contacts.
#   scripts/sweep config/studies/path_speed.yaml --out out/studies/path_speed
scenario: path
parameters:
  pursuit.desired_speed: [1.25, 1.5, 1.75]   # [m/s]
