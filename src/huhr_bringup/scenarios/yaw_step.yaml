# Climbing a vertical wall with a heading change mid-wall: the operator asks for 0.4 rad
# (counter-clockwise about the wall's normal, toward world +y) at t = 35 s.
name: yaw_step
planes:
  - {pitch_deg: 0.0, mu: 0.6}
  - {pitch_deg: 90.0, distance: 1.5, mu: 0.6}
start: {x: 0.0, y: 0.0, yaw: 0.0}
desired_yaw: 0.0
yaw_commands:
  - {t: 35.0, yaw: 0.4}
duration: 60.0
expect:
  transition_duration_s: 10.0
  climb_height_m: 1.5
  yaw_step_error_rad: 0.2
