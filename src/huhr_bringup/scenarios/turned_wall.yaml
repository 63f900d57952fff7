# Beyond the paper: a vertical wall turned 30 deg to the approach (its base runs 30 deg off world y).
# The robot aligns: psi_d = 0 is measured in the terrain's frame, square to the wall (docs/terrain.md).
name: turned_wall
planes:
  - {pitch_deg: 0.0, mu: 0.6}
  - {pitch_deg: 90.0, distance: 2.0, mu: 0.6}
turn_deg: 30.0
start: {x: 0.0, y: 0.0, yaw: 0.0}
desired_yaw: 0.0
seed: 0
duration: 30.0
expect:                       # judged on the worst of seeds 0-7 (docs/terrain.md)
  yaw_error_final_rad: 0.1
  concave_crossing_s: 6.0
  climb_height_m: 1.8
  max_stance_slip_ratio: 0.12
