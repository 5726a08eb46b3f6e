<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cdpr_recording</name>
  <version>0.1.0</version>
  <description>Recordings of the Schoenflies CDPR: the ROS-free MCAP writer with the bundled ROS interface definitions, the reader of offline runs and rosbag2 recordings, the report with the pictures of Figs. 8-10, and the self-calibration command.</description>
  <maintainer email="cdpr-maintainers@example.org">CDPR maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>cdpr_kinematics</exec_depend>
  <exec_depend>cdpr_common</exec_depend>
  <exec_depend>cdpr_planning</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-mcap</exec_depend>
  <exec_depend>python3-mcap-ros2-support</exec_depend>

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
