# Floor, then a single 60-degree slope.
name: slope60
planes:
  - {pitch_deg: 0.0, mu: 0.6}
  - {pitch_deg: 60.0, distance: 2.0, mu: 0.6}
start: {x: 0.0, y: 0.0, yaw: -0.5}
desired_yaw: 0.0
duration: 50.0
expect:
  yaw_error_final_rad: 0.2
  transition_duration_s: 10.0
  climb_height_m: 1.5
