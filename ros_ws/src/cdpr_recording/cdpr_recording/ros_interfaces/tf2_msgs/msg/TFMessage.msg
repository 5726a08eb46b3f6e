# Source: ros2/geometry2, branch jazzy, tf2_msgs/msg/TFMessage.msg (fields exact).
geometry_msgs/TransformStamped[] transforms
