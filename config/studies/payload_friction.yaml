# The paper scenario with a payload the controller is not told of, on floors of lower
# friction than the controller assumes (the world's friction only), with the realistic IMU
# over 3 noise seeds: a pass/fail map over payload x friction (k/n of the seeds per cell).
# 4 x 4 x 3 = 48 cases (~1.5 min on 2 local workers).
#   scripts/sweep config/studies/payload_friction.yaml --out out/studies/payload_friction
scenario: paper
parameters:
  payload.mass: [-8.0, 0.0, 5.0, 10.0]           # [kg] at the torso CoM, from t = 0
  world.ground_friction: [0.3, 0.5, 0.7, 1.0]    # [-] the world's; the controller: 1.0
  world.imu_noise_model: bmi088
  world.noise_seed: [1, 2, 3]
pass:
  clearance_ratio: 0.97
map: {x: world.ground_friction, y: payload.mass}
