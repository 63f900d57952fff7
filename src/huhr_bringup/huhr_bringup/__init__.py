"""huhr_bringup: the huhr command, the parameter file and the scenarios."""
