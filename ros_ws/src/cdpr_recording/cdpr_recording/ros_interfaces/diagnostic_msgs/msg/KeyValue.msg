# Source: ros2/common_interfaces, branch jazzy, diagnostic_msgs/msg/KeyValue.msg (fields exact).
# What to label this value when viewing.
string key
# A value to track over time.
string value
