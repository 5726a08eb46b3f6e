# Source: ros2/common_interfaces, branch jazzy, geometry_msgs/msg/Vector3.msg (fields exact, comments shortened).
# This represents a vector in free space.
float64 x
float64 y
float64 z
