# 500 cells of the paper's experiment (floor, then a wall) on the realistic plant: a Latin hypercube
# over friction, the last plane's pitch and a lateral current, each cell with one of 8 noise seeds
# (each seed 62 or 63 times). Every bound of paper.yaml's expect is judged, the stance slip included.
#     huhr campaign src/huhr_eval/campaigns/realistic_500.yaml --out bags/runs/campaign/realistic_500
# docs/campaign.md has the results.
campaign:
  base: paper                          # its duration (70 s) and its expect
  plant: realistic                     # huhr_sim_bridge/plants/realistic.yaml
  samples: 500
  sampling: {method: lhs, seed: 1}
  factors:
    mu: {range: [0.4, 0.8]}            # every plane's friction (the plant scales it by contact.friction_scale)
    pitch_deg: {range: [10.0, 90.0]}   # the last plane's pitch
    current: {range: [0.0, 0.1]}       # lateral water current, world +y, m/s
    seed: {choice: [0, 1, 2, 3, 4, 5, 6, 7]}
