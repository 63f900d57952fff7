# The `realistic` plant: a HUHR as built, against the parameter file the controllers use.
#
# The simulator builds the robot from huhr.params.yaml plus this file (huhr_sim_bridge/plant.py);
# the controllers keep the parameter file's numbers. Each magnitude says where it comes from:
# "datasheet" = a public datasheet of a typical part, "practice" = what small-ROV builders
# report or what a careful build reaches, "derived" = computed here from the robot's geometry.
# The errors are systematic (one fixed robot), so each seed's run differs only in its noise.
plant:
  name: realistic
  hull:
    mass_scale: 1.03                    # practice: cables, fasteners, paint and trapped water put a built ROV 2-5 % over its CAD mass
    inertia_scale: [1.15, 1.15, 1.15]   # practice: a CAD inertia of a frame with batteries and electronics is 10-20 % off
    com_offset: [0.004, -0.003, -0.004] # m, practice: centre of mass found by hanging the robot, to about 5 mm
  hydro:
    buoyancy_ratio: 1.035               # B / G, practice: foam trim reaches +-1.5 % of the weight (the file says 1.02)
    cob_offset: [0.0, 0.003, -0.005]    # m, practice: r_B from the foam's CAD, +-5 mm; the righting arm drops from 30 to 29 mm
    added_mass: true                    # derived: the hull's ellipsoid moves 1.8 / 3.5 / 35.6 kg of water along x / y / z (plant.py)
  thrusters:
    gain: [0.92, 1.05, 0.96, 1.08, 0.90, 1.04, 0.97, 1.06]  # datasheet/practice: +-10 % unit to unit and with battery sag (T200-class thrusters at 12-16 V)
    reverse_ratio: 0.8                  # datasheet: a T200-class thruster gives about 4.1 kgf in reverse against 5.25 kgf forward (0.78)
    deadband: 0.3                       # N, datasheet: the ESC's +-25 us deadband around 1500 us; the thrust at its edge is about 0.03 kgf
    time_constant: 0.1                  # s, practice: spin-up of a 100 mm propeller; the file says 0.05
  imu:
    gyro_bias: [0.003, -0.002, 0.004]   # rad/s (0.1-0.2 deg/s), datasheet: residual zero-rate offset of a MEMS gyro after a still calibration
    gyro_random_walk: 0.0002            # rad/s per sqrt(s), datasheet: the bias instability of a consumer MEMS gyro over minutes
  encoders:
    offset_deg: [0.5, -0.4, 0.3, -0.5, 0.2, -0.3]  # practice: hip zeros set with a jig, +-0.5 deg
  contact:
    friction_scale: 0.85                # practice: wet, fouled surfaces give mu 0.5 where the allocator assumes the paper's 0.6
