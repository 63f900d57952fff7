# Floor, then a 45-degree ramp, then a vertical wall: two transitions in one run.
name: ramp_then_wall
planes:
  - {pitch_deg: 0.0, mu: 0.6}
  - {pitch_deg: 45.0, distance: 2.0, mu: 0.6}
  - {pitch_deg: 90.0, distance: 1.5, mu: 0.6}
start: {x: 0.0, y: 0.0, yaw: 0.0}
desired_yaw: 0.0
duration: 80.0
expect:
  transition_duration_s: 10.0
  climb_height_m: 1.0
