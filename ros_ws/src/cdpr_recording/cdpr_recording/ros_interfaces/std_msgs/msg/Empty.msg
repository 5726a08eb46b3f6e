# Source: ros2/common_interfaces, branch jazzy, std_msgs/msg/Empty.msg (no fields).
