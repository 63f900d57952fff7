# The experiment of Sec. IV: floor, then a vertical wall.
# Planes follow one another along the world x axis (ENU); the robot starts on the floor
# facing the walls at yaw psi_0 and is asked to hold psi_d.
name: paper
planes:
  - {pitch_deg: 0.0, mu: 0.6}                    # theta_bar(1) = 0, the floor
  - {pitch_deg: 90.0, distance: 3.0, mu: 0.6}    # theta_bar(2) = pi/2 at x = 3.0 m
start:
  yaw: -1.08          # rad, psi_0
desired_yaw: 0.0      # rad, psi_d
duration: 70.0        # s
