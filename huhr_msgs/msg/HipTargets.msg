# Desired hip angles from the aperiodic mapping, paper eq. (14) (transition) or (18) (climb).
# Angles follow the paper's q_i: the angle between the body's forward axis and the tangent of
# the C-leg at the hip. position is unwrapped (continuous, increasing by 2*pi per gait cycle);
# an encoder reports q modulo 2*pi, and the PD (15) uses the wrapped error.
std_msgs/Header header

float64[6] position        # q_i^d, rad, unwrapped
float64[6] velocity        # dq_i^d/dt, rad/s
float64[6] support_angle   # theta_s,i, rad: (19) clamped, or theta_s^(2) from (11) on the next wall
float64[6] swing_angle     # theta_t,i = 2*pi - theta_s,i + k*Delta theta_i, rad
float64[6] wall_pitch      # theta_bar_i, rad: pitch of the plane leg i stands on
float64[6] delta_theta     # Delta theta_i = theta_bar_i - theta, rad (9); 0 while climbing (18)
