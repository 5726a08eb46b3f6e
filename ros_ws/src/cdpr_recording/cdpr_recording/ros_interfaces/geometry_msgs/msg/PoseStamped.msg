# Source: ros2/common_interfaces, branch jazzy, geometry_msgs/msg/PoseStamped.msg (fields exact).
# A Pose with reference coordinate frame and timestamp

std_msgs/Header header
Pose pose
