# Source: ros2/rcl_interfaces, branch jazzy, rcl_interfaces/msg/IntegerRange.msg (fields exact, comments shortened).
# Represents bounds and a step value for an integer typed parameter.

# Start value for valid values, inclusive.
int64 from_value

# End value for valid values, inclusive.
int64 to_value

# Size of valid steps between the from and to bound; 0 means no step.
uint64 step
