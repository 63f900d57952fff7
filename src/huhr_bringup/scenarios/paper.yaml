# The experiment of Sec. IV (shared/notes/paper-notes.md section 9): floor, then a vertical wall.
# Planes follow one another along the world x axis (ENU); the robot starts at the origin on the
# floor at yaw psi_0 = -1.08 rad and is asked to hold psi_d = 0 (toward the wall, then straight up).
name: paper
planes:
  - {pitch_deg: 0.0, mu: 0.6}                    # theta_bar(1) = 0, the floor
  - {pitch_deg: 90.0, distance: 3.0, mu: 0.6}    # theta_bar(2) = pi/2 at x = 3.0 m
start: {x: 0.0, y: 0.0, yaw: -1.08}
desired_yaw: 0.0
current: [0.0, 0.0, 0.0]
seed: 0
duration: 70.0
expect:                       # the paper's figures (Sec. IV): judged on the worst of seeds 0-7
  yaw_error_final_rad: 0.1
  transition_duration_s: 6.0
  climb_height_m: 1.8
  max_stance_slip_ratio: 0.05
