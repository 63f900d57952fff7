<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>huhr_bringup</name>
  <version>0.1.0</version>
  <description>The huhr command, the one HUHR parameter file and the scenarios (sequences of planes).</description>
  <maintainer email="huhr-maintainers@example.com">HUHR maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>huhr_core</exec_depend>
  <exec_depend>huhr_ros</exec_depend>
  <exec_depend>huhr_bag</exec_depend>
  <exec_depend>huhr_eval</exec_depend>
  <exec_depend>huhr_msgs</exec_depend>
  <exec_depend>huhr_sim_bridge</exec_depend>
  <!-- The controller nodes huhr run starts by module name (huhr_core.graph.CONTROLLERS). -->
  <exec_depend>huhr_cpg</exec_depend>
  <exec_depend>huhr_allocator</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <!-- launch/huhr.launch.xml: ros2 launch reads it with launch_xml and starts the nodes with launch_ros. -->
  <exec_depend>launch_xml</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
