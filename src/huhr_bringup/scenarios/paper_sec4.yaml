# The experiment of Sec. IV placed so that c1 comes when the paper's does: the transition starts at
# t = 34 s (text of Fig. 14) and the figures of Sec. IV compare time for time (huhr_eval.sec4,
# docs/sec4.md). Otherwise the `paper` scenario: floor, then a vertical wall along world x (ENU),
# start at the origin at yaw psi_0 = -1.08 rad, psi_d = 0, mu = 0.6, 70 s.
#
# The distance of the wall: the robot turns to psi_d in the first 2-3 s and then walks the floor
# at about 0.128 m/s, so c1 (the range d <= D of (21)) moves 7.8 s per metre of floor. Measured
# with the in-process loop on the nominal plant (seed 0: c1 at 20.36 s with the wall at 3.0 m,
# 33.62 s at 4.70 m, 34.24 s at 4.75 m), 4.73 m puts c1 at 34 s; docs/sec4.md gives c1 over
# seeds 0-7.
name: paper_sec4
planes:
  - {pitch_deg: 0.0, mu: 0.6}                    # theta_bar(1) = 0, the floor
  - {pitch_deg: 90.0, distance: 4.73, mu: 0.6}   # theta_bar(2) = pi/2 at x = 4.73 m: c1 at about 34 s
start: {x: 0.0, y: 0.0, yaw: -1.08}
desired_yaw: 0.0
current: [0.0, 0.0, 0.0]
seed: 0
duration: 70.0                # the length `paper` takes for the experiment (the text gives no end)
expect:                       # the paper's figures (Sec. IV), as in `paper`
  yaw_error_final_rad: 0.1
  transition_duration_s: 6.0
  climb_height_m: 1.8
  max_stance_slip_ratio: 0.05
