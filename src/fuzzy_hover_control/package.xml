<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>fuzzy_hover_control</name>
  <version>0.1.0</version>
  <description>PD-like fuzzy altitude controller of Iswanto et al. (IJECE 2016) with PD and PID baselines, the hover mission entrypoint, metrics and plots.</description>
  <maintainer email="maintainers@fuzzy-hover.example.com">Fuzzy hover maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>hover_msgs</exec_depend>
  <exec_depend>quad_sim</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- Recording (hover_record, and hover_bringup with its record option) needs the mcap packages, which
       have no apt package: pip install mcap mcap-ros2-support -->
  <!-- The live view (hover_view, and hover_bringup with its view option) needs the Foxglove SDK, which
       has no apt package either: pip install foxglove-sdk -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>builtin_interfaces</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
