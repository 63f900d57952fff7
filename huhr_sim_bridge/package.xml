<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>huhr_sim_bridge</name>
  <version>0.1.0</version>
  <description>HUHR MuJoCo bridge: runs the MuJoCo model of the robot and connects it to the ROS 2 graph (hip efforts and thrusts in, joint states, IMU and evaluation-only contacts out).</description>
  <maintainer email="huhr-maintainers@example.com">HUHR maintainers</maintainer>
  <license>Apache-2.0</license>

  <depend>rclpy</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>huhr_msgs</depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>huhr_core</exec_depend>
  <exec_depend>huhr_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- MuJoCo from PyPI (mujoco): a pip key, which rosdep cannot install on Ubuntu 24.04 outside a venv
       (PEP 668); docs/jazzy-apt.md installs it in the venv. -->
  <exec_depend>python3-mujoco-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
