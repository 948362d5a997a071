# The paper scenario (0 -> 2 m/s, two 0.45 m jumps) with the realistic IMU (BMI088 preset)
# over 1000 noise seeds: the distribution of the jumps' clearances, pitch and tracking.
#   scripts/sweep config/studies/noise_seeds.yaml --out out/studies/noise_seeds
scenario: paper
parameters:
  world.imu_noise_model: bmi088
  world.noise_seed: {range: [1000, 2000]}
