"""huhr_core: the paper's equations and the robot parameters, free of ROS and MuJoCo.

Where each equation of Ma et al. ("CPG-based Motion Planning of Hybrid Underwater Hexapod Robot
for Wall Climbing and Transition") lives:

| eq.        | what                                        | module.function                              |
| ---------- | ------------------------------------------- | -------------------------------------------- |
| (1)        | thrust distribution matrix C_T              | geometry.thrust_matrix                       |
| (2)        | hip displacement of one stance              | leg.hip_displacement                         |
| (3)        | hip torque at the touchpoint                | no_slip.torque_force_components              |
| (4)        | no-slip pressing force F_Tiy                | no_slip.required_pressing                    |
| (5)        | touchpoint-to-body rotation                 | no_slip.touchpoint_rotation                  |
| (6)        | pressing force at the centre of mass        | no_slip.pressing_force                       |
| (7), (17)  | wrench request and pseudo-inverse           | allocation.wrench_request, Allocator         |
| (8)        | restoring wrench g(t)                       | restoring.restoring_wrench                   |
| (9)        | Delta theta_i                               | gait.delta_theta                             |
| (10)       | rear hip travel b                           | leg.rear_hip_travel                          |
| (11)       | support angle on the next plane             | leg.next_plane_support_angle                 |
| (12), (13) | Hopf network with coupling                  | hopf.HopfNetwork                             |
| (14), (18) | aperiodic and climbing mapping              | gait.hip_targets, gait.hip_targets_uniform   |
| (15)       | hip PD                                      | pd.pd_torque                                 |
| (16)       | roll moment M_Tx = -k_phi phi               | allocation.wrench_request                    |
| (19), (20) | support angle from the yaw error, M(i)      | gait.support_angle_from_yaw, geometry.side_sign |
| (21)       | switch signals c1, c2                       | switching.c1, switching.c2                   |

Frames: huhr_core.frames is the one place where the paper body frame meets REP-103.
Parameters: huhr_core.params loads the one parameter file.
"""

__version__ = "0.1.0"
