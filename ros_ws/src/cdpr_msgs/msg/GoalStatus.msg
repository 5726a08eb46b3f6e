# State of a pose goal (PoseGoal or MoveToPose action), and why it was rejected
# or aborted.

# status: life cycle of a goal
uint8 STATUS_ACCEPTED=0   # validated, motion planned, not yet moving
uint8 STATUS_REJECTED=1   # refused before any motion; reason says why
uint8 STATUS_EXECUTING=2  # the platform is moving
uint8 STATUS_SUCCEEDED=3  # motion finished at the goal
uint8 STATUS_ABORTED=4    # motion stopped by the stack (fault, timeout, stop); reason says why
uint8 STATUS_CANCELED=5   # motion stopped at the user's request

# reason: why a goal was rejected or aborted
uint8 REASON_NONE=0               # no problem
uint8 REASON_NOT_FINITE=1         # a number of the goal is NaN or infinite
uint8 REASON_OUT_OF_RANGE=2       # a number is outside its allowed range (negative duration, ...)
uint8 REASON_OUTSIDE_WORKSPACE=3  # the pose or path leaves the dynamic feasible workspace
uint8 REASON_CABLE_LIMITS=4       # a cable length, velocity or acceleration leaves its limits
uint8 REASON_TENSION_LIMITS=5     # no cable tensions within [f_min, f_max] along the path
uint8 REASON_BUSY=6               # another motion is running
uint8 REASON_FAULT=7              # a drive or the controller is in fault
uint8 REASON_NOT_HOMED=8          # the cable lengths are not referenced yet
uint8 REASON_TIMEOUT=9            # the motion did not finish in time

std_msgs/Header header
string goal_id   # identifier of the goal this status belongs to
uint8 status     # one of STATUS_*
uint8 reason     # one of REASON_*
string message   # human-readable explanation (empty if nothing to say)
