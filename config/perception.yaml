# The obstacle detector (wheelleg_perception): boxes ahead in the depth camera's image.
obstacle_detector:
  ros__parameters:
    detector:
      min_height: 0.05          # [m] above the ground: an obstacle's point (the camera's
                                #   noise at 4 m is ~3 cm along the ray, mostly along x)
      ground_band: 0.03         # [m] within this of the ground: the ground's
      corridor_half_width: 0.4  # [m] the robot's half track (0.25 m) + 0.15 m
      max_distance: 6.0         # [m] ahead: farther the stereo noise is > 10 cm
      bin_size: 0.05            # [m] along the heading
      min_points: 3             # [-] a bin with fewer obstacle points is noise
      merge_gap: 2              # [-] bins: a box's face and top with a gap between are one
      edge_percentile: 5.0      # [%] near edge: robust to a stray point in front
      top_percentile: 95.0      # [%] the top
      noise_coefficient: 0.00372  # [1/m] 0.08 / (430 x 0.05): config/sim.yaml camera.*
