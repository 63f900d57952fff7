<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>huhr_description</name>
  <version>0.1.0</version>
  <description>The URDF of HUHR (urdf/huhr.urdf, the huhr urdf command), generated from the parameter file, and the kinematic description (hip joints, sensor and thruster frames) it is built from.</description>
  <maintainer email="huhr-maintainers@example.com">HUHR maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>huhr_core</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <!-- pip key (docs/jazzy-apt.md installs it in the venv): the tests compile the URDF with MuJoCo. -->
  <test_depend>python3-mujoco-pip</test_depend>
  <!-- urdf_parser_py, ROS's own URDF parser (apt: ros-jazzy-urdfdom-py; pip: urdf-parser-py). -->
  <test_depend>urdfdom_py</test_depend>
  <!-- The tests compare the URDF with the simulator's MJCF (huhr_sim_bridge.mjcf). -->
  <test_depend>huhr_sim_bridge</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
