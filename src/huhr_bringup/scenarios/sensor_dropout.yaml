# The watchdog test's scenario: climbing the paper's vertical wall (0.55 m ahead, as the golden
# "climb" bag), first the IMU goes silent for 2 s mid-climb, later the hip encoders for 1 s.
# IMU: the controllers freeze the gait and hold the adhesion thrust (safety.watchdog_timeout).
# Encoders: the hip PD cannot close its loop and stops; the driver (the sim bridge) holds the
# legs (safety.command_timeout), the allocator the adhesion thrust. The robot must stay on the wall, then climb on.
name: sensor_dropout
planes:
  - {pitch_deg: 0.0, mu: 0.6}
  - {pitch_deg: 90.0, distance: 0.55, mu: 0.6}
start: {x: 0.0, y: 0.0, yaw: 0.0}
desired_yaw: 0.0
seed: 0
duration: 24.0
faults:
  - {drop: imu, at: 12.0, duration: 2.0}
  - {drop: joint_states, at: 17.0, duration: 1.0}
