# A goal pose for a point-to-point motion of the platform.
#
# The motion lasts `duration` seconds, or, if duration is 0, the shortest time
# that respects the velocity and acceleration limits below. A limit of 0 means
# "use the configured default". The goal is checked before any motion (finite
# numbers, dynamic feasible workspace, cable-length and tension limits); the
# answer comes on cdpr/goal_status with the same goal_id.

std_msgs/Header header
string goal_id                   # caller-chosen identifier, echoed in GoalStatus
SchoenfliesPose pose             # target pose in cdpr_base; pose.phi is ignored (derived, Eq. 6)
float64 duration                 # [s] motion time, 0 = derive from the limits
float64 max_linear_velocity      # [m/s] bound on |v| of P, 0 = configured default
float64 max_angular_velocity     # [rad/s] bound on |psi_dot| and |theta_dot|, 0 = configured default
float64 max_linear_acceleration  # [m/s^2] bound on |a| of P, 0 = configured default
float64 max_angular_acceleration # [rad/s^2] bound on |psi_ddot| and |theta_ddot|, 0 = configured default
