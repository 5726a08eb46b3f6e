# Source: ros2/common_interfaces, branch jazzy, geometry_msgs/msg/Point.msg (fields exact).
# This contains the position of a point in free space
float64 x
float64 y
float64 z
