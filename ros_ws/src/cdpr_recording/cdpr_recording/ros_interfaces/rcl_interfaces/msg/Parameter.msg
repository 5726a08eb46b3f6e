# Source: ros2/rcl_interfaces, branch jazzy, rcl_interfaces/msg/Parameter.msg (fields exact).
# This is the message to communicate a parameter's name and value.
string name
ParameterValue value
