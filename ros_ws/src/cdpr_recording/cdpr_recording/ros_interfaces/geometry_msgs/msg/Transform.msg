# Source: ros2/common_interfaces, branch jazzy, geometry_msgs/msg/Transform.msg (fields exact).
# This represents the transform between two coordinate frames in free space.

Vector3 translation
Quaternion rotation
