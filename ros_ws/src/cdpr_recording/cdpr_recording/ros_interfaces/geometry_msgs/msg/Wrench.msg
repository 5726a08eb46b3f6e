# Source: ros2/common_interfaces, branch jazzy, geometry_msgs/msg/Wrench.msg (fields exact).
# This represents force in free space, separated into its linear and angular parts.

Vector3  force
Vector3  torque
