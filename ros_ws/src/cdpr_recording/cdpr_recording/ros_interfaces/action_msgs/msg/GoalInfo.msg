# Source: ros2/rcl_interfaces, branch jazzy, action_msgs/msg/GoalInfo.msg (fields exact, comments shortened).
# Goal ID
unique_identifier_msgs/UUID goal_id

# Time when the goal was accepted
builtin_interfaces/Time stamp
