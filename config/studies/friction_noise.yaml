# The paper scenario on a slippery and a dry floor (the world's friction only: the
# controller keeps assuming config/robot.yaml's 1.0) with the realistic IMU (Bosch BMI088
# preset of config/sim.yaml) and two of its noise seeds: 4 cases.
#   scripts/sweep config/studies/friction_noise.yaml --out out/studies/friction_noise
scenario: paper
parameters:
  world.ground_friction: [0.5, 1.0]
  world.imu_noise_model: [bmi088]
  world.noise_seed: [7, 8]
