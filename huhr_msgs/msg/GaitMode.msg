# Gait mode from the switch signals, paper eq. (21); SWIM is beyond the paper (its Fig. 2, cruising).
uint8 CLIMB=0        # periodic gait on one plane, mapping (18)
uint8 TRANSITION=1   # legs on two planes, aperiodic mapping (14)
uint8 SWIM=2         # on the thrusters alone, legs stowed, toward plane wall_index (huhr_core.swim)

std_msgs/Header header

uint8 mode               # CLIMB, TRANSITION or SWIM
uint32 wall_index        # k, 0-based index of the plane being climbed (0 = floor), or swum to
float64 wall_pitch       # theta_bar^(k), rad
float64[6] leg_wall_pitch  # theta_bar_i, rad, per leg
bool c1                  # (21): d <= D; in SWIM: d <= swim.land_distance (the landing has begun)
bool c2                  # (21): |theta - theta_bar^(k)| <= vartheta; in SWIM: with swim.press_pitch_tolerance
