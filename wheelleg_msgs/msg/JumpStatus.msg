# The planner's answer to a jump command and every phase change of a jump
# (planner -> user, topic `jump_status`).

uint8 EVENT_ACCEPTED=0       # a command was accepted; the plan fields are filled
uint8 EVENT_REJECTED=1       # a command was rejected; reason says why
uint8 EVENT_PHASE_CHANGE=2   # the jump under way entered `phase`

# stamp: time of the event (sim time).
std_msgs/Header header

uint8 event
bool accepted                # true for an accepted command and its phase changes
string reason                # human-readable: why rejected, or a summary of the plan
uint32 jump_id               # counts accepted jumps from 1; 0 for a rejected command

# Phase of the jump, as BodyReference.PHASE_*.
uint8 phase

# The command this answers.
float64 obstacle_height      # H_pt [m]

# The plan (Eq. 8 of Xin et al. 2023); zero when rejected.
builtin_interfaces/Time takeoff_time    # start of takeoff p0 (sim time)
float64 takeoff_duration     # t01 [s]
float64 rise_duration        # t12, liftoff to apex [s]
float64 fall_duration        # t23, apex to touchdown [s]
float64 buffer_duration      # p3 -> p4 [s]
float64 liftoff_speed        # v1 [m/s]
float64 touchdown_speed      # v3 [m/s]
float64 apex_height          # H2 = H_s + H_pt, torso CoM at the apex [m]
