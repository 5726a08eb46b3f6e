# Source: ros2/common_interfaces, branch jazzy, std_msgs/msg/Bool.msg (fields exact, comments shortened).
bool data
