# Source: ros2/common_interfaces, branch jazzy, geometry_msgs/msg/Pose.msg (fields exact).
# A representation of pose in free space, composed of position and orientation.

Point position
Quaternion orientation
