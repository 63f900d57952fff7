<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>huhr_cpg</name>
  <version>0.1.0</version>
  <description>HUHR locomotion control: the Hopf CPG network, the per-leg aperiodic mapping and hip PD controller, and the gait mode switcher (climb / transition).</description>
  <maintainer email="huhr-maintainers@example.com">HUHR maintainers</maintainer>
  <license>Apache-2.0</license>

  <depend>rclpy</depend>
  <depend>std_msgs</depend>
  <depend>huhr_msgs</depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>huhr_core</exec_depend>
  <exec_depend>huhr_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>rcl_interfaces</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
