%YAML 1.1
# ROS distribution file
# see REP 143: http://ros.org/reps/rep-0143.html
---
release_platforms:
  debian:
  - bookworm
  rhel:
  - '9'
  ubuntu:
  - noble
repositories:
  ament_cmake:
    doc:
      type: git
      url: https://github.com/ament/ament_cmake.git
      version: jazzy
    release:
      packages:
      - ament_cmake
      - ament_cmake_auto
      - ament_cmake_core
      - ament_cmake_export_definitions
      - ament_cmake_export_dependencies
      - ament_cmake_export_include_directories
      - ament_cmake_export_interfaces
      - ament_cmake_export_libraries
      - ament_cmake_export_link_flags
      - ament_cmake_export_targets
      - ament_cmake_gen_version_h
      - ament_cmake_gmock
      - ament_cmake_google_benchmark
      - ament_cmake_gtest
      - ament_cmake_include_directories
      - ament_cmake_libraries
      - ament_cmake_pytest
      - ament_cmake_python
      - ament_cmake_target_dependencies
      - ament_cmake_test
      - ament_cmake_vendor_package
      - ament_cmake_version
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/ament_cmake-release.git
      version: 2.5.6-2
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ament/ament_cmake.git
      version: jazzy
    status: developed
  ament_index:
    doc:
      type: git
      url: https://github.com/ament/ament_index.git
      version: jazzy
    release:
      packages:
      - ament_index_cpp
      - ament_index_python
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/ament_index-release.git
      version: 1.8.4-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ament/ament_index.git
      version: jazzy
    status: maintained
  common_interfaces:
    doc:
      type: git
      url: https://github.com/ros2/common_interfaces.git
      version: jazzy
    release:
      packages:
      - actionlib_msgs
      - common_interfaces
      - diagnostic_msgs
      - geometry_msgs
      - nav_msgs
      - sensor_msgs
      - sensor_msgs_py
      - shape_msgs
      - std_msgs
      - std_srvs
      - stereo_msgs
      - trajectory_msgs
      - visualization_msgs
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/common_interfaces-release.git
      version: 5.3.8-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros2/common_interfaces.git
      version: jazzy
    status: maintained
  launch:
    doc:
      type: git
      url: https://github.com/ros2/launch.git
      version: jazzy
    release:
      packages:
      - launch
      - launch_pytest
      - launch_testing
      - launch_testing_ament_cmake
      - launch_xml
      - launch_yaml
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/launch-release.git
      version: 3.4.11-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros2/launch.git
      version: jazzy
    status: developed
  launch_ros:
    doc:
      type: git
      url: https://github.com/ros2/launch_ros.git
      version: jazzy
    release:
      packages:
      - launch_ros
      - launch_testing_ros
      - ros2launch
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/launch_ros-release.git
      version: 0.26.12-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros2/launch_ros.git
      version: jazzy
    status: maintained
  rcl_interfaces:
    doc:
      type: git
      url: https://github.com/ros2/rcl_interfaces.git
      version: jazzy
    release:
      packages:
      - action_msgs
      - builtin_interfaces
      - composition_interfaces
      - lifecycle_msgs
      - rcl_interfaces
      - rosgraph_msgs
      - service_msgs
      - statistics_msgs
      - test_msgs
      - type_description_interfaces
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/rcl_interfaces-release.git
      version: 2.0.4-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros2/rcl_interfaces.git
      version: jazzy
    status: maintained
  rclpy:
    doc:
      type: git
      url: https://github.com/ros2/rclpy.git
      version: jazzy
    release:
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/rclpy-release.git
      version: 7.1.11-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros2/rclpy.git
      version: jazzy
    status: maintained
  rosidl_defaults:
    doc:
      type: git
      url: https://github.com/ros2/rosidl_defaults.git
      version: jazzy
    release:
      packages:
      - rosidl_default_generators
      - rosidl_default_runtime
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/rosidl_defaults-release.git
      version: 1.6.1-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros2/rosidl_defaults.git
      version: jazzy
    status: maintained
  urdf_parser_py:
    doc:
      type: git
      url: https://github.com/ros/urdf_parser_py.git
      version: ros2
    release:
      packages:
      - urdfdom_py
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/urdfdom_py-release.git
      version: 1.2.1-3
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros/urdf_parser_py.git
      version: ros2
    status: maintained
type: distribution
version: 2
