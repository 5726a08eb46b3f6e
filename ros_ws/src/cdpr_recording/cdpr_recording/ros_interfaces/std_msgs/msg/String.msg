# Source: ros2/common_interfaces, branch jazzy, std_msgs/msg/String.msg (fields exact, comments shortened).
string data
