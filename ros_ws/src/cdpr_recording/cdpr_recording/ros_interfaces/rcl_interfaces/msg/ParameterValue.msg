# Source: ros2/rcl_interfaces, branch jazzy, rcl_interfaces/msg/ParameterValue.msg (fields exact, comments shortened).
# Used to determine which of the next *_value fields are set.
# ParameterType.PARAMETER_NOT_SET indicates that the parameter was not set
# (if gotten) or is uninitialized.
uint8 type

bool bool_value
int64 integer_value
float64 double_value
string string_value

byte[] byte_array_value
bool[] bool_array_value
int64[] integer_array_value
float64[] double_array_value
string[] string_array_value
