# Motor command of the eight cable winches, sent by the controller at 1 kHz.
#
# Motor angle convention: theta_m = l / r_w, positive = paying cable out
# (paper Eq. 60). The drive bridge converts torque to the drive's units
# (CiA 402 target torque 0x6071, per mille of rated torque).

uint8 MODE_TORQUE=0      # apply `torque` (cyclic synchronous torque)
uint8 MODE_HOLD=1        # hold the current motor positions; `torque` ignored
uint8 MODE_QUICK_STOP=2  # CiA 402 quick stop; `torque` ignored
uint8 MODE_DISABLED=3    # drives disabled (no torque); `torque` ignored

std_msgs/Header header
uint64 sequence     # increments by one per command; a gap tells the bridge a cycle was lost
uint8 mode          # one of MODE_*
float64[8] torque   # [N m] motor torque per actuated cable, order of names.JOINT_NAMES (Eq. 8)
