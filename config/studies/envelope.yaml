# The jump envelope of the default robot: cruise at jump.speed, one jump of wheel
# clearance H_pt = jump.wheel_clearance 0.5 s after the planner's speed ramp; per case:
# cleared (and by how much), short of 0.97 x the asked clearance, rejected by the planner
# (its reason in the table), or fell. 13 x 15 = 195 cases (~3 min on 2 local workers).
#   scripts/sweep config/studies/envelope.yaml --out out/studies/envelope
scenario: jump
parameters:
  jump.speed: {linspace: [0.0, 3.0, 13]}               # [m/s]; the planner's limit: 3.0
  jump.wheel_clearance: {linspace: [0.2, 0.55, 15]}    # H_pt [m]
pass:
  clearance_ratio: 0.97
map: {x: jump.speed, y: jump.wheel_clearance}
