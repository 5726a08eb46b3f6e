# Source: ros2/common_interfaces, branch jazzy, geometry_msgs/msg/Twist.msg (fields exact).
# This expresses velocity in free space broken into its linear and angular parts.

Vector3  linear
Vector3  angular
