# A Schoenflies pose with a time stamp and frame (header.frame_id = cdpr_base).
#
# Published by the forward kinematics (measured pose) and by the planner
# (desired pose).

std_msgs/Header header
SchoenfliesPose pose
float64 residual_rms  # [m] RMS cable-length residual of the forward kinematics; 0 for a desired pose
