# Beyond the paper (its Fig. 2, cruising): lift off the floor, swim 2 m at swim.cruise_height
# (0.5 m), land on a vertical wall and climb it (huhr_core.swim, docs/swim.md).
name: swim_to_wall
planes:
  - {pitch_deg: 0.0, mu: 0.6}
  - {pitch_deg: 90.0, distance: 2.5, mu: 0.6}
swim: {at: 1.0, to: 1}
start: {x: 0.0, y: 0.0, yaw: 0.0}
desired_yaw: 0.0
seed: 0
duration: 30.0
expect:                       # judged on the worst of seeds 0-7 (docs/swim.md)
  landing_height_error_m: 0.05
  swim_to_pressed_s: 20.0
  landing_all_legs_s: 2.0
  climb_height_m: 1.0
  max_stance_slip_ratio: 0.05
