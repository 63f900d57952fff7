# Thruster inputs from the allocation, paper eq. (7), (17), with saturation handling.
# thrust[j] is the input of thruster T(j+1) in N; a positive input produces the force along
# column j of C_T (1). Wrenches are in the body frame base_link (REP-103: x forward, y left,
# z up), about the centre of mass; header.frame_id is "base_link".
std_msgs/Header header

float64[8] thrust                  # T_1 .. T_8, N, within the thrust limits
bool[8] saturated                  # true where thruster j sits at its limit
geometry_msgs/Wrench requested     # the body wrench the controller asked for
geometry_msgs/Wrench unallocated   # requested minus what the clamped thrusts produce
