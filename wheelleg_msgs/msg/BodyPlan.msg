# The planner's references as what they are: piecewise polynomials of time
# (planner -> controller, topic `body_plan`, reliable, transient local: a late
# subscriber gets the newest plan). Published whenever the plan changes (a speed
# command, an accepted jump); the controller samples it every control period, so the
# per-tick loop is simulator <-> controller only. `body_reference` is a sampled view of
# the same plan for people and plots.
#
# Frames and units as in BodyReference: natural frame (x heading, z up), heights above
# the ground [m], speeds [m/s], angles [rad], rates [rad/s].
#
# A plan is valid from its first knots on and forever after (each channel ends in a
# constant segment). A new plan agrees with the one before it up to the time it
# changes it (`changed_from`), which the planner puts at least one command latency
# ahead of its clock, so that the plan reaches the controller before it matters.

# stamp: the time origin of every knot and phase start below (sim time with
# use_sim_time; 0 there). frame_id: the natural frame's name.
std_msgs/Header header

uint32 revision              # counts the planner's plans from 1
float64 changed_from         # [s from header.stamp] the plan differs from the previous
                             #   revision only at and after this time

# Phases (BodyReference.PHASE_*): phases[i] from phase_starts[i] [s from header.stamp]
# until the next start; phase_elapsed = t - phase_starts[i]. Starts strictly increase.
float64[] phase_starts
uint8[] phases
uint32[] jump_ids            # the jump each phase belongs to (0: stance outside a jump)

PiecewiseCubic torso_height          # torso CoM above the ground [m]
PiecewiseCubic forward_speed         # along the heading [m/s]; its rate is the acceleration
PiecewiseCubic roll                  # [rad]
PiecewiseCubic pitch                 # [rad], REP-103 (positive nose down)
PiecewiseCubic yaw_rate              # about world z [rad/s]
PiecewiseCubic wheel_x               # wheel bottom relative to the torso CoM [m]
PiecewiseCubic wheel_z               # [m] (negative: below the torso)
