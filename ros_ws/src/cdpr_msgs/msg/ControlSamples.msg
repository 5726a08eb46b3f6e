# Consecutive cycles of the joint-space control loop (1 kHz), batched.
#
# The loop runs on one real-time thread of the process that owns the drives
# (read -> update -> write); it never publishes per cycle. Every cycle still
# reaches this topic, n cycles per message (n = loop rate / publish rate, 10 at
# 1 kHz and 100 Hz), so that a rosbag2 recording holds every sample and
# `cdpr report` draws Figs. 8-10 at the loop rate.
#
# Arrays per cable are row-major, n x 8: element [k * 8 + j] is cycle k of the
# batch and cable joint_names[j] (the actuated cables of Eq. 8). SI units.
# Cycles without a valid measurement carry NaN in position and velocity.

# mode: what the drives were told in that cycle
uint8 MODE_TORQUE=0      # apply the commanded torque (cyclic synchronous torque)
uint8 MODE_HOLD=1        # hold the motors (brake); torque ignored
uint8 MODE_QUICK_STOP=2  # CiA 402 quick stop; torque ignored
uint8 MODE_DISABLED=3    # controller not engaged: drives hold (brake), no torque

# state: the controller's state after the cycle's update
uint8 STATE_IDLE=0        # not engaged
uint8 STATE_HOLDING=1     # holding a set point
uint8 STATE_TRACKING=2    # following a cable trajectory
uint8 STATE_STOPPING=3    # ramping down along the path after a stop request
uint8 STATE_QUICK_STOP=4  # emergency stop
uint8 STATE_FAULT=5       # fault: holding torques without feedback, reset needed

std_msgs/Header header    # stamp: wake-up time of the first cycle of the batch
string[] joint_names      # the 8 actuated cables, in the order of the arrays
uint64 first_cycle        # loop cycle number of the first cycle of the batch
uint32 dropped            # cycles lost just before this batch (publisher fell behind); 0 normally
float64 period            # nominal loop period [s]
float64[] time            # per cycle: wake-up time minus header.stamp [s]
float64[] lateness        # per cycle: wake-up time minus its deadline [s] (period error)
float64[] position        # measured cable lengths [m], n x 8
float64[] velocity        # measured cable rates [m/s], n x 8
float64[] effort          # motor torques the drives report [N m], n x 8
float64[] command         # motor torques the controller commanded [N m], n x 8 (Eq. 60)
float64[] reference       # cable lengths the controller tracked [m], n x 8
uint8[] mode              # per cycle: one of MODE_*
uint8[] state             # per cycle: one of STATE_*
