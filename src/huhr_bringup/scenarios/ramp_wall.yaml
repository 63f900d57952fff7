# Floor, then a 45-degree ramp, then a vertical wall (several planes in one run).
name: ramp_wall
planes:
  - {pitch_deg: 0.0, mu: 0.6}
  - {pitch_deg: 45.0, distance: 2.0, mu: 0.6}
  - {pitch_deg: 90.0, distance: 1.5, mu: 0.6}
start:
  yaw: 0.0
desired_yaw: 0.0
duration: 80.0
