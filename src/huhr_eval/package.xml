<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>huhr_eval</name>
  <version>0.1.0</version>
  <description>HUHR evaluation: huhr replay, the golden bags, the KPIs against the paper, reports and figures, MuJoCo snapshots, sweeps and seed campaigns.</description>
  <maintainer email="huhr-maintainers@example.com">HUHR maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>huhr_core</exec_depend>
  <exec_depend>huhr_ros</exec_depend>
  <exec_depend>huhr_bag</exec_depend>
  <exec_depend>huhr_sim_bridge</exec_depend>
  <!-- The controller nodes the replays start by module name (huhr_core.graph.CONTROLLERS). -->
  <exec_depend>huhr_cpg</exec_depend>
  <exec_depend>huhr_allocator</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- huhr campaign runs its cells on Ray, which rosdep has no key for (PyPI ray, pinned in
       requirements/requirements.txt; docs/jazzy-apt.md installs it in the venv). -->
  <!-- MuJoCo from PyPI, for the snapshots: a pip key (docs/jazzy-apt.md installs it in the venv). -->
  <exec_depend>python3-mujoco-pip</exec_depend>
  <!-- The snapshots render offscreen with OSMesa (MUJOCO_GL=osmesa), which MuJoCo loads at run time:
       rosdep has no key for the library alone (libosmesa6), its -dev key pulls it in. -->
  <exec_depend>libosmesa6-dev</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>huhr_msgs</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
