# Beyond the paper: up a 1 m wall and on under a 120 deg overhang (the robot hangs under it; the
# net buoyancy presses it on, huhr_core.terrain.check_robot).
name: overhang
planes:
  - {pitch_deg: 0.0, mu: 0.6, length: 1.5}
  - {pitch_deg: 90.0, mu: 0.6, length: 1.0}
  - {pitch_deg: 120.0, mu: 0.6}
start: {x: 0.0, y: 0.0, yaw: 0.0}
desired_yaw: 0.0
seed: 0
duration: 36.0
expect:
  concave_crossing_s: 6.0
  climb_height_m: 1.0
  max_stance_slip_ratio: 0.1
