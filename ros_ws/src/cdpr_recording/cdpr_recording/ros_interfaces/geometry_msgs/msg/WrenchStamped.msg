# Source: ros2/common_interfaces, branch jazzy, geometry_msgs/msg/WrenchStamped.msg (fields exact).
# A wrench with reference coordinate frame and timestamp
std_msgs/Header header
Wrench wrench
