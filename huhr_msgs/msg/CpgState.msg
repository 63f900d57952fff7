# State of the Hopf oscillator network, paper eq. (12)-(13).
# Index i (0..5) is leg i+1: 1/2 front left/right, 3/4 middle, 5/6 rear.
# header.stamp is the sim (or robot) time of the step this state belongs to.
std_msgs/Header header

float64[6] u        # oscillator state u_i (dimensionless, limit-cycle radius R)
float64[6] v        # oscillator state v_i
float64[6] phase    # atan2(v_i, u_i), rad, in (-pi, pi]
bool[6] stance      # a_i of (6): true while v_i <= 0 (stance branch of (14)/(18))
uint32[6] cycle     # completed gait cycles of leg i (turns added to the unwrapped target)
float64 heading_error    # psi - psi_d of (19) after its low-pass (gait.heading_filter), rad, in (-pi, pi]
float64 desired_heading  # psi_d in use: the operator's desired_yaw, slewed at gait.desired_yaw_rate, rad, in (-pi, pi]
