# Four planes in a row: the floor, then three rises of 10 degrees each (10, 20 and 30 degrees),
# each plane 1.5 m long: three small concave changes in pitch, one after the other.
name: rises
planes:
  - {pitch_deg: 0.0, mu: 0.6}
  - {pitch_deg: 10.0, distance: 2.0, mu: 0.6}
  - {pitch_deg: 20.0, distance: 1.5, mu: 0.6}
  - {pitch_deg: 30.0, distance: 1.5, mu: 0.6}
start: {x: 0.0, y: 0.0, yaw: -0.3}
desired_yaw: 0.0
duration: 70.0
expect:
  yaw_error_final_rad: 0.1
  transition_duration_s: 8.0
  climb_height_m: 1.0
