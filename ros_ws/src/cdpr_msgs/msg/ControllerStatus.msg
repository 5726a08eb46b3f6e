# State of the joint-space controller (cdpr_control.controller.JointSpaceController),
# published by the controller node on cdpr/controller_status, latched (reliable,
# transient local, depth 1): at once on every change of state, stop latch or last
# event, at once on a trajectory refusal, and every diagnostics_period.
# The planner supervises its goals with it; /diagnostics carries the same for people.

# state: ControllerState
uint8 STATE_IDLE=0         # not engaged (at start, after a reset)
uint8 STATE_HOLDING=1      # holding the set point, ready for a trajectory
uint8 STATE_TRACKING=2     # tracking a trajectory
uint8 STATE_STOPPING=3     # ramping down along the path (cdpr/stop)
uint8 STATE_QUICK_STOP=4   # emergency stop (cdpr/estop): cdpr/reset first
uint8 STATE_FAULT=5        # fault (see fault): cdpr/reset first

# fault: FaultKind (FAULT_NONE unless the controller faulted)
uint8 FAULT_NONE=0
uint8 FAULT_FEEDBACK_TIMEOUT=1   # no new measurement for feedback_timeout_periods periods
uint8 FAULT_TENSION_LIMIT=2      # the command implies a slack or overloaded cable (Eq. 59)
uint8 FAULT_BAD_MEASUREMENT=3    # not numbers of shape (8,), or implausible on some axis
uint8 FAULT_BAD_TIME=4           # time not finite, back, or far ahead

# last_event: ControllerEvent of the last transition (EVENT_NONE before the first)
uint8 EVENT_ENGAGE=0
uint8 EVENT_START=1
uint8 EVENT_TRAJECTORY_DONE=2
uint8 EVENT_STOP=3
uint8 EVENT_STOP_DONE=4
uint8 EVENT_RESUME=5
uint8 EVENT_ESTOP=6
uint8 EVENT_FAULT=7
uint8 EVENT_RESET=8
uint8 EVENT_NONE=255

# refusal: why the controller refused the last cable trajectory (REFUSAL_NONE: none yet)
uint8 REFUSAL_NONE=0
uint8 REFUSAL_STALE=1          # header stamp older than trajectory_max_age
uint8 REFUSAL_MALFORMED=2      # joint names, sizes, NaN, times
uint8 REFUSAL_DOES_NOT_FIT=3   # start away from the measured lengths, rate, FK of the samples
uint8 REFUSAL_BUSY=4           # tracking or stopping along a motion, or a load is pending
uint8 REFUSAL_STOPPED=5        # FAULT, QUICK_STOP or IDLE: cdpr/reset first
uint8 REFUSAL_STOP_LATCHED=6   # stopped by cdpr/stop: cdpr/resume first

std_msgs/Header header   # stamp: node clock time of the report
uint8 state              # one of STATE_*
uint8 fault              # one of FAULT_*
bool stop_latched        # stopped by cdpr/stop: no trajectory until cdpr/resume
float64 progress         # fraction of the current trajectory done [0, 1] (1 without one)

uint8 last_event         # one of EVENT_*
string last_event_message  # the controller's text of it ('' if none)
int32 last_event_cable   # index 0..7 of the offending cable (Eq. 8 order), -1 if none

uint8 refusal            # one of REFUSAL_*, of the last refused trajectory
string refusal_message   # the controller's text of it
builtin_interfaces/Time refused_stamp   # header stamp of the refused JointTrajectory
