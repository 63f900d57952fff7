# Gait mode from the switch signals, paper eq. (21).
uint8 CLIMB=0        # periodic gait on one plane, mapping (18)
uint8 TRANSITION=1   # legs on two planes, aperiodic mapping (14)

std_msgs/Header header

uint8 mode               # CLIMB or TRANSITION
uint32 wall_index        # k, 0-based index of the plane being climbed (0 = floor)
float64 wall_pitch       # theta_bar^(k), rad
float64[6] leg_wall_pitch  # theta_bar_i, rad, per leg
bool c1                  # (21): d <= D
bool c2                  # (21): |theta - theta_bar^(k)| <= vartheta
