# Per-leg contact data. SIMULATOR GROUND TRUTH, for evaluation and reports only:
# no controller may subscribe to it.
std_msgs/Header header

bool[6] in_contact           # leg i touches any plane
float64[6] normal_force      # N_i, N (>= 0)
float64[6] tangential_force  # |f_i|, N
float64[6] slip_speed        # speed of the contact point on the leg relative to the plane, m/s
