# Source: ros2/common_interfaces, branch jazzy, geometry_msgs/msg/Accel.msg (fields exact).
# This expresses acceleration in free space broken into its linear and angular parts.
Vector3  linear
Vector3  angular
