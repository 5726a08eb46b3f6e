# Copyright 2026 The cdpr_schoenflies authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
The controller's status on /diagnostics as the planner reads it, and trajectory refusals.

The controller node publishes one ``diagnostic_msgs/DiagnosticStatus`` named
:data:`CONTROLLER_DIAGNOSTIC`: every ``diagnostics_period``, at once on every
change of its state (within 1/``publish_rate``), and at once when it
refuses a cable trajectory. Keys the planner reads (values are text):

- ``state`` (a ControllerState name), ``fault`` (FaultKind name),
  ``stop_latched`` (``'True'``/``'False'``);
- after a refusal, :data:`KEY_REFUSAL` (a :class:`TrajectoryRefusal` name),
  :data:`KEY_REFUSED` (the controller's message) and :data:`KEY_STAMP` (the
  header stamp of the refused JointTrajectory in integer nanoseconds, see
  :func:`stamp_nanoseconds`), by which the planner tells whether the refusal
  is about the motion it is running.

:data:`REFUSAL_REASONS` is the one place where a refusal becomes the
``cdpr_msgs/GoalStatus`` reason with which the planner aborts the goal.
This module imports without ROS.
"""

import enum

from cdpr_kinematics.planning.goal_check import Reason

#: Name of the controller node's DiagnosticStatus.
CONTROLLER_DIAGNOSTIC = 'cdpr controller'
#: Controller states that end a motion (and refuse the next one until a reset).
CONTROLLER_STOPPED_STATES = ('FAULT', 'QUICK_STOP', 'IDLE')
#: Keys of the last trajectory refusal in the controller's DiagnosticStatus.
KEY_REFUSAL = 'trajectory_refusal'
KEY_REFUSED = 'trajectory_refused'
KEY_STAMP = 'trajectory_stamp'


class TrajectoryRefusal(enum.IntEnum):
    """Why the controller refused a cable trajectory."""

    STALE = 1          # header stamp older than trajectory_max_age
    MALFORMED = 2      # the message does not convert (joint names, sizes, NaN, times)
    DOES_NOT_FIT = 3   # start away from the measured lengths, other rate, FK of the samples
    BUSY = 4           # the controller tracks or stops along a motion, or a load is pending
    STOPPED = 5        # FAULT, QUICK_STOP or IDLE: cdpr/reset first
    STOP_LATCHED = 6   # stopped by cdpr/stop: cdpr/resume first


#: Trajectory refusal -> GoalStatus reason of the aborted goal.
REFUSAL_REASONS = {
    # The planner stamps a trajectory when it publishes it: a stale one means that
    # the nodes' clocks disagree or the transport lagged, a fault of the system.
    TrajectoryRefusal.STALE: Reason.FAULT,
    TrajectoryRefusal.MALFORMED: Reason.OUT_OF_RANGE,
    TrajectoryRefusal.DOES_NOT_FIT: Reason.OUT_OF_RANGE,
    TrajectoryRefusal.BUSY: Reason.BUSY,
    TrajectoryRefusal.STOPPED: Reason.FAULT,
    TrajectoryRefusal.STOP_LATCHED: Reason.FAULT,
}


def refusal_reason(name):
    """
    Return the GoalStatus reason of a refusal named in the diagnostics.

    Parameters
    ----------
    name : str
        A :class:`TrajectoryRefusal` name (``KEY_REFUSAL`` value).

    Returns
    -------
    Reason
        From :data:`REFUSAL_REASONS`; ``Reason.FAULT`` for a name this version
        does not know (a newer controller): the goal is aborted all the same.

    """
    try:
        return REFUSAL_REASONS[TrajectoryRefusal[str(name)]]
    except KeyError:
        return Reason.FAULT


def stamp_nanoseconds(stamp):
    """Return a ``builtin_interfaces/Time`` as integer nanoseconds (the KEY_STAMP value)."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
