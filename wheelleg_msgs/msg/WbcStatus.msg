# What the whole-body controller did this tick (controller -> user, topic `wbc/status`).
# Forces [N], moments [N m]; frames: natural frame (x heading, z up), as in the paper.

uint8 LEVEL_OK=0
uint8 LEVEL_WARN=1
uint8 LEVEL_ERROR=2   # e.g. stale inputs: the safe command is being sent

# stamp: the state this tick answered (sim time).
std_msgs/Header header

uint8 level
string message

# Phase used by the controller (BodyReference.PHASE_*) and contact estimate.
uint8 phase
bool right_contact
bool left_contact

# The wrench the legs are asked to apply on the torso at its CoM: Eq. 12's virtual
# wrench plus the gravity support m_b g along z (so F_z ~ 392 N standing, as in the
# paper's Fig. 8), natural frame. Zero in flight.
geometry_msgs/Wrench virtual_wrench

# Leg wrenches on the torso W_i = [f_ix, f_iz, n_iy] (Eqs. 11, 14): i=1 right, i=2 left.
float64[3] right_leg_wrench
float64[3] left_leg_wrench

# Force-distribution QP (ProxSuite).
int32 qp_status              # proxsuite QPSolverOutput value; 0 = solved
int32 qp_iterations
float64 qp_solve_time        # [s]
uint32 qp_failures           # failures since start (the last good solution was reused)

# Estimated state (no ground truth).
float64 torso_height          # [m]
float64 torso_vertical_velocity  # [m/s]
float64 forward_speed         # [m/s]
float64 roll                  # [rad]
float64 pitch                 # [rad]
float64 yaw                   # [rad]
float64 pitch_rate            # [rad/s]
float64 yaw_rate              # [rad/s]
# The lower wheel's lowest point above flat ground [m]: this estimate's torso height,
# roll and pitch with the joint angles of the answered state (the leg kinematics of
# the URDF); about 0 in stance.
float64 wheel_clearance
# The payload on the torso this tick's control used [kg]: the controller's estimate from
# the stance wheel loads against the URDF's mass (0: none, or within its deadband).
float64 payload_mass

# The reference this tick tracked, sampled from the planner's body_plan at the
# state's stamp (header.stamp = that stamp).
BodyReference reference

# Joint torques commanded, in the order of `joint_names` [N m].
string[] joint_names
float64[] joint_torques
