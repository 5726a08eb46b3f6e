# Source: ros2/common_interfaces, branch jazzy, visualization_msgs/msg/MarkerArray.msg (fields exact).
Marker[] markers
