# One scalar reference as a piecewise cubic polynomial of time (a channel of BodyPlan).
#
# Segment i covers knots[i] <= t < knots[i+1] (the last one: t >= knots[-1]) and is
#   y(t) = c0 + c1 tau + c2 tau^2 + c3 tau^3,  tau = t - knots[i] [s],
# with (c0, c1, c2, c3) = coefficients[4 i : 4 i + 4], lowest order first, in the
# channel's unit (per s^k for c_k). Before knots[0] the first segment is held at its
# value at knots[0] (with zero rates).
#
# Times are seconds from the BodyPlan's header.stamp. knots strictly increase; there
# are 4 coefficients per knot; the last segment must be constant (c1 = c2 = c3 = 0),
# so that the reference stays bounded after the plan ends.

float64[] knots
float64[] coefficients
