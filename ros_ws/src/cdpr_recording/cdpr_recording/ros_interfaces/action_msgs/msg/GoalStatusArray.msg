# Source: ros2/rcl_interfaces, branch jazzy, action_msgs/msg/GoalStatusArray.msg (fields exact).
# An array of goal statuses.
GoalStatus[] status_list
