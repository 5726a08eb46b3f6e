# Source: ros2/rcl_interfaces, branch jazzy, builtin_interfaces/msg/Duration.msg (fields exact, comments shortened).
# Duration defines a period between two time points: sec + nanosec * 1e-9.

# Seconds component, range is valid over any possible int32 value.
int32 sec

# Nanoseconds component in the range of [0, 1e9), to be added to the seconds component.
uint32 nanosec
