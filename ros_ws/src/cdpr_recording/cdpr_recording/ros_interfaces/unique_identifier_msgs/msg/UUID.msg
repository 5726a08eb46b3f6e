# Source: ros2/unique_identifier_msgs, branch jazzy, msg/UUID.msg (fields exact).
# A universally unique identifier (UUID).
uint8[16] uuid
