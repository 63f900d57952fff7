# Beyond the paper: up a 1 m wall, over its top (a convex edge: the pitch falls by 90 deg) and
# 1 m on along the top. Finite planes: each ends where the next begins (huhr_core.terrain).
name: wall_top
planes:
  - {pitch_deg: 0.0, mu: 0.6, length: 1.5}     # the floor, 1.5 m to the wall
  - {pitch_deg: 90.0, mu: 0.6, length: 1.0}    # the wall, 1 m high
  - {pitch_deg: 0.0, mu: 0.6}                  # its top
start: {x: 0.0, y: 0.0, yaw: 0.0}
desired_yaw: 0.0
seed: 0
duration: 32.0
expect:                       # judged on the worst of seeds 0-7 (docs/terrain.md)
  concave_crossing_s: 6.0
  convex_crossing_s: 6.0
  climb_height_m: 1.0         # along the top, from where the robot reaches it
  max_stance_slip_ratio: 0.2
