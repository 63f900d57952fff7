# The process-fault test's scenario: climbing the paper's vertical wall (0.55 m ahead), huhr run
# kills (SIGKILL) the allocator, the mode switcher, the cpg node, then the recorder, mid-climb.
# The supervisor restarts each (huhr_bringup.restarts); the cpg node resumes from the last
# cpg_state, the mode switcher from the last gait_mode (huhr_core.resume). The robot must stay on the wall and climb on; OUT/faults.json lists it all.
name: node_crashes
planes:
  - {pitch_deg: 0.0, mu: 0.6}
  - {pitch_deg: 90.0, distance: 0.55, mu: 0.6}
start: {x: 0.0, y: 0.0, yaw: 0.0}
desired_yaw: 0.0
seed: 0
duration: 28.0
faults:
  - {kill: allocator, at: 10.0}
  - {kill: mode_switcher, at: 12.0}
  - {kill: cpg, at: 14.0}
  - {kill: recorder, at: 18.0}
