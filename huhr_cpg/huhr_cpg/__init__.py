"""CPG network, hip PD and gait mode switcher nodes of HUHR (paper eq. (12)-(15), (18), (21))."""
