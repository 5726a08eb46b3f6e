<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cdpr_simulation</name>
  <version>0.1.0</version>
  <description>Simulation of the Schoenflies CDPR: the plant (rigid bodies, elastic cables, drive train, model mismatch), the simulated IMU, the simulated drive node (the sim hardware backend), the robot plant of the simulated CAN drives, and the offline run of the whole stack (cdpr sim).</description>
  <maintainer email="cdpr-maintainers@example.org">CDPR maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>cdpr_msgs</exec_depend>
  <exec_depend>cdpr_kinematics</exec_depend>
  <exec_depend>cdpr_common</exec_depend>
  <exec_depend>cdpr_hardware_interface</exec_depend>
  <exec_depend>cdpr_planning</exec_depend>
  <exec_depend>cdpr_control</exec_depend>
  <exec_depend>cdpr_hw_can</exec_depend>
  <exec_depend>cdpr_recording</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
