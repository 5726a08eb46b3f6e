# Source: ros2/common_interfaces, branch jazzy, std_msgs/msg/Float64.msg (fields exact, comments shortened).
float64 data
