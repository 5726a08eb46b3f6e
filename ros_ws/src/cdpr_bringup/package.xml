<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cdpr_bringup</name>
  <version>0.1.0</version>
  <description>Launch files, configuration, RViz setup and the cdpr command-line tool of the Schoenflies CDPR stack.</description>
  <maintainer email="cdpr-maintainers@example.org">CDPR maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>cdpr_msgs</exec_depend>
  <exec_depend>cdpr_kinematics</exec_depend>
  <exec_depend>cdpr_common</exec_depend>
  <exec_depend>cdpr_planning</exec_depend>
  <exec_depend>cdpr_control</exec_depend>
  <exec_depend>cdpr_hw_can</exec_depend>
  <exec_depend>cdpr_recording</exec_depend>
  <exec_depend>cdpr_simulation</exec_depend>
  <exec_depend>rosbag2_storage_mcap</exec_depend>
  <exec_depend>ros2bag</exec_depend>
  <exec_depend>rviz2</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
