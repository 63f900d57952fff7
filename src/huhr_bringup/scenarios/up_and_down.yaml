# Beyond the paper: a 30 deg ramp up, a level top, a 30 deg ramp down and the floor again: two
# concave and two convex edges (huhr_core.terrain).
name: up_and_down
planes:
  - {pitch_deg: 0.0, mu: 0.6, length: 1.5}
  - {pitch_deg: 30.0, mu: 0.6, length: 1.5}
  - {pitch_deg: 0.0, mu: 0.6, length: 1.5}
  - {pitch_deg: -30.0, mu: 0.6, length: 1.5}
  - {pitch_deg: 0.0, mu: 0.6}
start: {x: 0.0, y: 0.0, yaw: 0.0}
desired_yaw: 0.0
seed: 0
duration: 56.0
expect:                       # judged on the worst of seeds 0-7 (docs/terrain.md)
  concave_crossing_s: 6.0
  convex_crossing_s: 6.0
  climb_height_m: 1.0         # along the last floor
  max_stance_slip_ratio: 0.12
