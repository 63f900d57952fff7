<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>huhr_bag</name>
  <version>0.1.0</version>
  <description>HUHR run bags: the recorder node, a rosbag2 MCAP writer, the scanner behind huhr bag doctor/recover/info, and the run-bag reader the replays use.</description>
  <maintainer email="huhr-maintainers@example.com">HUHR maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>huhr_core</exec_depend>
  <exec_depend>huhr_ros</exec_depend>
  <exec_depend>huhr_description</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <!-- The topic types of huhr_core.graph, which the recorder and huhr_bag.msgtools import by name. -->
  <exec_depend>huhr_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- pip keys (docs/jazzy-apt.md installs them in the venv). The mcap module (PyPI: mcap) that
       the writer, scanner and reader import has no rosdep key: it is installed with pip in the
       venv, as mcap-ros2-support (a test_depend) also pulls it in. -->
  <exec_depend>python3-rosbags-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>mcap-ros2-support</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
