# HUHR: the one parameter file.
#
# Every geometric, physical and controller number of the robot lives here, and only here.
# The controller nodes load it as a ROS 2 params file (`--ros-args --params-file`), huhr_core
# loads it through huhr_core.params, and the MJCF generator builds the simulated robot from it.
# Nested keys become dotted ROS parameter names (hull.mass, cpg.omega, ...).
#
# Frames: vectors given here are in the REP-103 body frame base_link (x forward, y left, z up,
# origin at the centre of mass). huhr_core.frames converts them to the paper's body frame.
# Sources: "paper" = Ma et al., the seed paper (Sec. IV); "notes" = shared/notes/paper-notes.md;
# "feasibility" = shared/notes/mujoco-feasibility.md; "chosen" = our choice, not in the paper.
/**:
  ros__parameters:
    hull:
      mass: 10.0                      # kg, chosen (notes: ~10 kg robot); legs add 6 x legs.mass
      size: [0.60, 0.40, 0.12]        # m, box x y z, chosen (feasibility)
    legs:
      radius: 0.086                   # l_r, m: (2) with l_y = 2.3 cm at theta_s = pi/3 (notes 2)
      mass: 0.3                       # kg per leg, feasibility
      capsule_radius: 0.012           # m, thickness of the C-leg, feasibility
      segments: 10                    # capsules per C-leg (>= 8), feasibility
      hip_x: 0.22                     # d1, m: front hips at +d1, rear hips at -d1 (L = 2 d1)
      hip_y: 0.23                     # d2, m: left hips at +d2, right hips at -d2
      hip_z: 0.0                      # m, height of the hip axes above the centre of mass
    hip_motor:
      effort_limit: 8.0               # N m, feasibility
      velocity_limit: 20.0            # rad/s, chosen (free leg reaches 13 rad/s at 1 N m)
      damping: 0.05                   # N m s/rad, feasibility
      armature: 0.01                  # kg m^2, feasibility
      kp: 3.0                         # k_p of (15), N m/rad, chosen: the paper's 10 with k_d 0 rings the light simulated leg and skids it (docs/decisions.md, "Against stance slip")
      kd: 0.5                         # k_d of (15), N m s/rad, feasibility (the paper: 0)
    thrusters:
      l1: 0.30                        # m, lateral spacing of vertical thrusters T1..T4, chosen
      l2: 0.50                        # m, longitudinal spacing of vertical thrusters, chosen
      l3: 0.50                        # m, longitudinal spacing of lateral thrusters T5..T8, chosen
      l4: 0.30                        # m, lateral spacing of lateral thrusters, chosen
      limit: 40.0                     # N, |T_j| <= limit, chosen (notes: ~ +-40 N)
      time_constant: 0.05             # s, first-order thrust lag, chosen
    hydro:
      gravity: 9.81                   # m/s^2
      buoyancy_ratio: 1.02            # B / G, feasibility (paper: B slightly larger than G)
      center_of_buoyancy: [0.0, 0.0, 0.03]  # r_B in base_link, m, feasibility
      water_density: 1000.0           # kg/m^3
      water_viscosity: 0.0009         # Pa s
      surface_pressure: 101325.0      # Pa, absolute pressure at the water surface: the standard atmosphere (ISO 2533)
      surface_z: 3.0                  # m, world z of the water surface: the floor (z = 0) of the paper's 3 m x 3 m x 10 m pool (Sec. IV) 3 m under it; chosen (the paper does not say which side is the depth)
    sensors:
      imu_roll_pitch_noise_deg: 0.05  # RMS, paper
      imu_yaw_noise_deg: 1.0          # RMS, paper
      encoder_resolution_deg: 0.01    # paper
      gyro_noise: 0.002               # rad/s RMS, chosen (not in the paper)
      accel_noise: 0.02               # m/s^2 RMS, chosen (not in the paper)
      range_noise: 0.005              # m RMS of the forward range d, chosen
      range_max: 5.0                  # m, beyond this the range reads +inf, chosen
      depth_sensor_position: [-0.30, 0.0, 0.03]  # m in base_link: the depth (pressure) sensor on the rear face of the hull, 3 cm above the centre of mass, chosen
      depth_noise: 20.0               # Pa RMS of the absolute pressure (2 mm of water), chosen: the resolution of a 30 bar MEMS depth sensor (MS5837-30BA, 0.2 mbar at its finest oversampling) read at the 50 Hz control rate
    sim:
      timestep: 0.002                 # s, physics step (<= 2 ms), feasibility
      friction_torsion: 0.005         # torsional friction of contacts, chosen
      friction_rolling: 0.0001        # rolling friction of contacts, chosen
      impratio: 10.0                  # elliptic friction cones, stiff friction: static creep < 0.1 mm/s at |f|/N = 0.5, chosen
    cpg:
      omega: 0.5                      # Hz, oscillation frequency of (12), chosen (T = 2 s)
      radius: 1.0                     # R of (12); (14) assumes R = 1 (notes 3)
      sigma: 5.0                      # 1/s, convergence factor of (12), chosen
      coupling: 0.5                   # lambda of (12), 1/s, chosen
    gait:
      theta_s0: 0.78                  # rad, initial support angle of (19), paper
      k: 0.2                          # swing correction of theta_t, paper
      k_psi: 4.0                      # yaw gain of (19), paper
      theta_s_min: 0.3                # rad, clamp of (19) (notes 5), chosen
      theta_s_max: 1.3                # rad, clamp of (19) (notes 5), chosen
      theta_s2_max: 2.6               # rad, upper bound of the solution of (11), chosen
      heading_filter: 0.5             # s, low-pass on the heading error of (19) (IMU yaw noise 1 deg RMS), chosen
      heading_gyro: 1                 # 1 = that filter predicts with the gyro (complementary, no lag), 0 = low-pass only; chosen (docs/decisions.md, "Against stance slip")
      max_desired_yaw: 12.5664        # rad, |desired_yaw| accepted up to two turns (then wrapped); 1e9 is a mistake, rejected; chosen
      desired_yaw_rate: 0.5           # rad/s, slew of a commanded heading change (a step of 0.4 rad takes 0.8 s), chosen
      timing: 1                       # timing law of (14)/(18): 0 = the paper's sin(pi/2 u); 1 = uniform in phase, constant stance speed, chosen (docs/decisions.md, "Against stance slip")
      stance_hold: 1                  # 1 = theta_s of (19)/(11) taken at touchdown and held over the stance; 0 = (14) as printed, theta_s re-evaluated every step (paper Sec. III-A); chosen: a heading correction moved the target of a leg on the ground (docs/decisions.md, "Against stance slip")
      swing_average: 1                # 1 = theta_t = 2 pi - (theta_s + theta_s,next)/2 + k Delta theta, the swing lands on the next stance; 0 = the paper's theta_t = 2 pi - theta_s + k Delta theta (after (14)); chosen (docs/decisions.md, "Against stance slip")
    control:
      period: 0.02                    # s, control step, paper
      k_phi: 10.0                     # k_phi of (16), N m/rad, paper
    allocation:
      mu: 0.6                         # friction coefficient the controller assumes, paper
      normal_force_margin: 1.2        # N_i >= margin |F_tau_ix| / mu, chosen
      min_normal_force: 10.0          # N per stance leg even at zero torque, chosen: keeps the buoyant robot's legs on the plane; 5 let the realistic plant's weaker thrusters unload a rear leg on the wall (docs/plant.md)
      transition_rear_thrust: 4.0     # basic thrust on T3 and T4 in transition, N, paper; times sin|Delta|, and on T1, T2 at a convex edge (beyond the paper)
      hip_reaction_gain: 0.0          # pitch moment -gain * sum(stance tau), beyond the paper (0 = paper); chosen: 0.15-0.25 with 10 N of pressing kept the front legs off the wall, so without a range sensor c1 never came (docs/plant.md)
      yaw_gain: 4.0                   # N m/rad, thrusters' yaw moment -gain * heading error, beyond the paper (0 = paper); chosen: 2 without the integral held the realistic plant 0.1 rad off its heading on a wall (docs/plant.md)
      yaw_integral_gain: 4.0          # N m/(rad s), and -gain * its time integral on each plane, beyond the paper (0 = none): against a steady yaw moment the controller does not model, e.g. buoyancy and weight a few mm apart sideways on a wall; chosen (docs/plant.md)
      yaw_integral_limit: 3.0         # N m, the most that integral asks, chosen (four times the 0.7 N m of a 6 mm offset on a wall)
    switching:
      distance_threshold: 0.5         # D of (21), m, chosen: front legs reach a 45-90 deg plane here
      pitch_threshold: 0.3            # vartheta of (21), rad, chosen: c2 while the pitch still rises fast (about 0.7 rad/s at a wall); at 0.1 (0.2) it sat at the peak of that rise (1.34-1.47 rad) and the transition took 3 or 5 s by luck (docs/decisions.md)
      pitch_rise: 0.15                # rad, c1 fallback without range sensor (Sec. IV), chosen: 1.5x the largest 2 s rise on the floor (0.10, in the initial turn); the front legs at a wall kick the pitch by 0.15-0.3
      pitch_rise_window: 2.0          # s, window of that pitch-rise detector, chosen
      settle_time: 2.0                # s after c2 before that detector watches again, chosen: a wall's transition overshoots 0.2 rad past it and rocks back within about 1.5 s, which the detector took for the fall of the convex edge at the wall's top (docs/terrain.md)
      pitch_rise_fraction: 0.5        # -, the pitch-rise threshold is at most this fraction of the next plane's change in pitch (0.087 rad at 10 deg), chosen
      middle_legs_at: 0.4             # middle legs take the next plane at this fraction of the pitch change, chosen
      rear_legs_at: 0.75              # rear legs take it at this fraction (or at c2, if earlier), chosen
      use_range: 1                    # 1 = c1 of (21) from the forward range where a range sensor is present; 0 = the pitch-rise detector alone, as the paper detects the wall (Sec. IV); chosen (docs/decisions.md, "The equations as printed")
    safety:
      watchdog_timeout: 0.1           # s of sim time without imu/joint_states: controllers go to the safe state, chosen
      command_timeout: 0.1            # s without hip_efforts/thrust: the driver holds the legs and the thrust, chosen
      thrust_hold: 2.0                # s the driver then holds the last thrust (adhesion), chosen
      thrust_ramp: 2.0                # s over which it then ramps the thrust to zero, chosen
    swim:                             # the swim controller, beyond the paper (huhr_core.swim, docs/swim.md); all chosen
      cruise_height: 0.5              # m, z_land: base_link's height held while swimming (the swim_to_wall scenario)
      lift_rate: 0.15                 # m/s, slew of the height reference at lift-off: 2.1 s from 0.184 m to 0.5 m
      cruise_speed: 0.4               # m/s, forward while the target plane is far
      approach_speed: 0.05            # m/s, least speed toward D_land and toward the plane (the touchdown speed)
      close_speed: 0.15               # m/s, most speed toward the target plane while landing
      brake_gain: 1.0                 # 1/s, desired speed = this times the distance left
      land_distance: 0.6              # m, D_land of c1 in SWIM: the nose (0.31 m from the centre) sweeps clear of the wall while it pitches up
      approach_pitch_offset: 0.35     # rad, approach at theta_bar - 20 deg: the range ray meets a wall 0.7 m up at contact (h = d sin 20 deg)
      pitch_rate: 0.7                 # rad/s, slew of the pitch reference (a wall: 1.7 s to the approach pitch)
      press_force: 30.0               # N, along -n on the landed legs: three stance legs of allocation.min_normal_force
      press_ramp: 1.0                 # s, the pressing force ramps up from touchdown: the legs settle instead of bouncing
      press_pitch_tolerance: 0.05     # rad, rotation done / pressed within this of the goal pitch
      press_settle: 0.5               # s at theta_bar after touchdown before pressed
      touch_margin: 0.01              # m, touchdown at the contact distance plus this
      min_ray_sine: 0.1               # the range gives h only where the ray meets the plane at 5.7 deg or more (d <= 10 h)
      blind_time: 0.5                 # s, the normal-distance observer dead-reckons at most this long
      stow_angle: 4.712389            # rad, 3 pi / 2: the legs point backward, streamlined, clear of a plane ahead
      land_angle: 3.141593            # rad, pi: every leg points at the plane, mid-stance
      height_kp: 40.0                 # N/m: with height_kd, about 1.8 rad/s at damping 0.9 on the 11.8 kg robot
      height_kd: 40.0                 # N s/m
      height_ki: 20.0                 # N/(m s): against the net buoyancy the model misses (realistic plant: 4.2 N, not 2.4, and a 0.3 N deadband on each vertical thruster)
      speed_kp: 30.0                  # N s/m, forward and normal speed laws
      speed_ki: 10.0                  # N/m, forward speed integral: the drag at cruise speed
      attitude_kp: 12.0               # N m/rad: about 5 rad/s in pitch (0.45 kg m^2), under the thrusters' 0.05 s lag
      attitude_kd: 4.0                # N m s/rad
      attitude_ki: 4.0                # N m/(rad s): against the moments the model misses (centre of mass, r_B offsets)
      force_integral_limit: 10.0      # N
      moment_integral_limit: 2.0      # N m per axis
      max_force: 60.0                 # N, the laws' translational force
      max_moment: 8.0                 # N m, the attitude law's moment
      filter_bandwidth: 8.0           # rad/s, observers of z, d and h: 0.005 m of noise gives about 0.01 m/s on the rate; 4 lagged and the height loop rang
