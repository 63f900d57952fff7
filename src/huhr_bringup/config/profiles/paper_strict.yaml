# HUHR profile paper_strict: the paper's own controller (Ma et al., the seed paper), as printed.
#
# An overlay (huhr_core.params.load_params(overlay=...); `huhr sim|run|seeds --params-overlay paper_strict`):
# only these keys, put over the parameter file huhr.params.yaml. Each undoes one change of the
# shipped defaults (docs/decisions.md, "The paper's controller, and what each change buys").
/**:
  ros__parameters:
    hip_motor:
      kp: 10.0              # k_p of (15): "k_p = 10" (Sec. IV-A)
      kd: 0.0               # k_d of (15): "k_d = 0" (Sec. IV-A)
    gait:
      timing: 0             # (14) (Sec. III-A) and (18) (Sec. III-B) as printed: sin(pi/2 u_i) within each half-cycle
      stance_hold: 0        # theta_si of (19) (Sec. III-B) goes into (14)/(18) at every step, mid-stance too, as printed
      swing_average: 0      # theta_ti = 2 pi - theta_si + k Delta theta_i, as printed after (14) (Sec. III-A)
      heading_filter: 0.0   # no filter on the yaw error of (19): "does not use any type of filtering measures" (Sec. IV-A)
      heading_gyro: 0       # no gyro in (19): (19) takes psi alone (Sec. III-B), no filtering (Sec. IV-A)
    allocation:
      yaw_gain: 0.0         # no thruster yaw moment: (17) requests [T_x T_y T_z M_Tx 0 0], climbing T^b + T^a of (7), (8); the legs steer by (19)
      yaw_integral_gain: 0.0  # nor its integral (the same: Sec. III-A, III-B)
    switching:
      use_range: 0          # c1 from the "sudden change of the robot's pitch angle": no distance measurement (Sec. IV-A)
