# Cable tensions of the robot, measured, estimated or simulated.

std_msgs/Header header
float64[8] actuated   # [N] tension per actuated cable length (Eq. 33: the two cables of a pair summed), names.JOINT_NAMES order
float64[12] physical  # [N] tension per physical cable l_ij, i-major (l11, l12, l13, l21, ...), names.PHYSICAL_CABLE_NAMES order
bool estimated        # true = estimated from motor torques; false = simulator ground truth
