# Measured end-effector angle phi (IMU yaw) against the model of Eq. 6,
# with running statistics of the error since the start of the node.

std_msgs/Header header
float64 measured    # [rad] phi measured by the end-effector IMU
float64 desired     # [rad] phi from the model, Eq. 6, at the desired pose
float64 error       # [rad] measured - desired, wrapped to (-pi, pi]
float64 error_min   # [rad] smallest error seen
float64 error_max   # [rad] largest error seen
float64 error_mean  # [rad] mean error
uint64 samples      # number of samples in the statistics
