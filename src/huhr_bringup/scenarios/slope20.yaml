# Floor, then a single 20-degree slope 2 m ahead: a shallow change in pitch, which c1, c2 and the
# pitch-rise detector see sized to the change (huhr_core.switching).
name: slope20
planes:
  - {pitch_deg: 0.0, mu: 0.6}
  - {pitch_deg: 20.0, distance: 2.0, mu: 0.6}
start: {x: 0.0, y: 0.0, yaw: -0.3}
desired_yaw: 0.0
duration: 45.0
expect:
  yaw_error_final_rad: 0.1
  transition_duration_s: 8.0
  climb_height_m: 1.5
