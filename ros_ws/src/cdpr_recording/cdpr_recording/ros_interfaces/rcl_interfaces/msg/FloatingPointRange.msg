# Source: ros2/rcl_interfaces, branch jazzy, rcl_interfaces/msg/FloatingPointRange.msg (fields exact, comments shortened).
# Represents bounds and a step value for a floating point typed parameter.

# Start value for valid values, inclusive.
float64 from_value

# End value for valid values, inclusive.
float64 to_value

# Size of valid steps between the from and to bound; 0 means no step.
float64 step
