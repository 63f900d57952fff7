# Hip torques from the PD law, paper eq. (15), already clamped to the motor limits.
# Sign: positive torque drives q_i forward (the walking direction).
std_msgs/Header header

float64[6] effort   # tau_i, N m
