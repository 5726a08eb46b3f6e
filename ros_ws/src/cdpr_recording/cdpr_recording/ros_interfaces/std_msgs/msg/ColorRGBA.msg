# Source: ros2/common_interfaces, branch jazzy, std_msgs/msg/ColorRGBA.msg (fields exact).
float32 r
float32 g
float32 b
float32 a
