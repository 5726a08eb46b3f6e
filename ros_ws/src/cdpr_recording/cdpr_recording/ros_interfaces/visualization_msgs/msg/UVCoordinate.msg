# Source: ros2/common_interfaces, branch jazzy, visualization_msgs/msg/UVCoordinate.msg (fields exact).
# Location of the pixel as a ratio of the width of a 2D texture.
# Values should be in range: [0.0-1.0].
float64 u
float64 v
