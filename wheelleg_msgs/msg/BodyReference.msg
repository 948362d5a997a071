# Reference for the whole-body controller (planner -> controller, topic
# `body_reference`), sampled at the control rate.
#
# Frames: the "natural" frame of the paper (x along the torso's heading, z up, origin
# under the torso CoM on the ground); heights are above the ground plane (world z).
# Safety: the controller ignores a reference whose torso_height lies outside the legs'
# workspace, so an all-zero message does nothing.

uint8 PHASE_STANCE=0    # both wheels on the ground, driving
uint8 PHASE_TAKEOFF=1   # p0 -> p1: legs extend, torso accelerates up
uint8 PHASE_FLIGHT=2    # p1 -> p3: wheels off the ground (retract, then extend)
uint8 PHASE_BUFFER=3    # p3 -> p4: touchdown, vertical speed brought back to 0

# stamp: the time this sample is for (sim time).
std_msgs/Header header

uint8 phase
float64 phase_elapsed             # time since the phase began [s]

# Torso CoM height above the ground [m] and its rates [m/s], [m/s^2].
float64 torso_height
float64 torso_vertical_velocity
float64 torso_vertical_acceleration

# Forward speed along the heading [m/s] and its rate [m/s^2].
float64 forward_speed
float64 forward_acceleration

# Torso attitude [rad] (REP-103: roll about x, pitch about y, positive nose down) and
# yaw rate about world z [rad/s].
float64 roll
float64 pitch
float64 yaw_rate

# Wheel reference: the lowest point of the wheel (the "foot" of the paper) relative to
# the torso CoM, in the natural frame [m], and its rate [m/s]. y is unused (0).
geometry_msgs/Point wheel_position
geometry_msgs/Vector3 wheel_velocity
