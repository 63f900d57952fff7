<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>huhr_core</name>
  <version>0.1.0</version>
  <description>The equations of the HUHR paper (C_T, C-leg kinematics, no-slip constraint, restoring wrench, allocation, Hopf CPG, gait mapping, PD, switch signals) and the robot parameters, as plain Python with no ROS or MuJoCo import.</description>
  <maintainer email="huhr-maintainers@example.com">HUHR maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- Only to find huhr_bringup's installed share (params.bringup_dir); without it the source tree is used. -->
  <exec_depend>ament_index_python</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
