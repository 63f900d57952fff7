"""rclpy helpers shared by the HUHR controller nodes (huhr_cpg, huhr_allocator).

- ``huhr_ros.params``: every key of the robot parameter file declared as a ROS parameter, with
  a descriptor (unit, range) from ``huhr_core.params.parameter_specs()``, validated at start-up
  and on every set by ``huhr_core.params.load_params``;
- ``huhr_ros.sync``: the stamp join that gives a node the inputs of control step k;
- ``huhr_ros.diagnostics``: rejected-input counters and callback timing on ``/diagnostics``;
- ``huhr_ros.qos``: the QoS profiles of the topics;
- ``huhr_ros.msgs``: checked conversions between messages and huhr_core's arrays;
- ``huhr_ros.node``: the common node shell and ``main`` runner (exit 2 on a bad file);
- ``huhr_ros.testing``: a node process and a test graph, for the packages' tests.
"""
