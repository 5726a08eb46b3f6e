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
The controller's status as the planner reads it: ``cdpr_msgs/ControllerStatus``.

The controller node publishes a ``cdpr_msgs/ControllerStatus`` on
``cdpr/controller_status`` (:data:`cdpr_common.names.TOPIC_CONTROLLER_STATUS`,
QoS class ``status`` of :mod:`cdpr_common.ros_graph`: latched, depth 1): at
once on every change of its state, stop latch or last event (within
1/``publish_rate``), at once when it refuses a cable trajectory, and every
``diagnostics_period``. The message's integer constants are the values of the
enums here, and these are the controller's own
(``cdpr_control.controller.ControllerState``, ``FaultKind``, ``ControllerEvent``;
``tests/test_controller_status_msg.py`` pins all three sides):

- :class:`State` (``STATE_*``), :class:`Fault` (``FAULT_*``), :class:`Event`
  (``EVENT_*``, :data:`Event.NONE` before the first transition) and
  :class:`TrajectoryRefusal` (``REFUSAL_*``, :data:`REFUSAL_NONE` before the
  first refusal);
- :class:`ControllerReport` is the message as plain Python
  (:func:`report_from_msg`); the goal supervisor
  (:mod:`cdpr_planning.goal_supervisor`) works on it, and tells by
  ``refused_stamp_ns`` (:func:`stamp_nanoseconds` of the refused
  JointTrajectory's header stamp) whether a refusal is about its motion.

The same facts go, as text, into the controller's ``diagnostic_msgs/DiagnosticStatus``
named :data:`CONTROLLER_DIAGNOSTIC` on ``/diagnostics`` (keys ``state``,
``fault``, ``stop_latched``, ``last_event``, :data:`KEY_REFUSAL`,
:data:`KEY_REFUSED`, :data:`KEY_STAMP`), for people and tools; no node parses it.

:data:`REFUSAL_REASONS` is the one place where a refusal becomes the
``cdpr_msgs/GoalStatus`` reason with which the planner aborts the goal.
This module imports without ROS.
"""

import dataclasses
import enum

from cdpr_common.goal_reasons import Reason

#: Name of the controller node's DiagnosticStatus.
CONTROLLER_DIAGNOSTIC = 'cdpr controller'
#: Keys of the last trajectory refusal in the controller's DiagnosticStatus.
KEY_REFUSAL = 'trajectory_refusal'
KEY_REFUSED = 'trajectory_refused'
KEY_STAMP = 'trajectory_stamp'


class State(enum.IntEnum):
    """ControllerStatus ``state``: the values of ``cdpr_control.controller.ControllerState``."""

    IDLE = 0
    HOLDING = 1
    TRACKING = 2
    STOPPING = 3
    QUICK_STOP = 4
    FAULT = 5


class Fault(enum.IntEnum):
    """ControllerStatus ``fault``: the values of ``cdpr_control.controller.FaultKind``."""

    NONE = 0
    FEEDBACK_TIMEOUT = 1
    TENSION_LIMIT = 2
    BAD_MEASUREMENT = 3
    BAD_TIME = 4


class Event(enum.IntEnum):
    """ControllerStatus ``last_event``: ``cdpr_control.controller.ControllerEvent``, NONE."""

    ENGAGE = 0
    START = 1
    TRAJECTORY_DONE = 2
    STOP = 3
    STOP_DONE = 4
    RESUME = 5
    ESTOP = 6
    FAULT = 7
    RESET = 8
    NONE = 255        # no transition yet


#: Controller states that end a motion (and refuse the next one until a reset).
STOPPED_STATES = frozenset((State.FAULT, State.QUICK_STOP, State.IDLE))


class TrajectoryRefusal(enum.IntEnum):
    """Why the controller refused a cable trajectory (ControllerStatus ``REFUSAL_*``)."""

    STALE = 1          # header stamp older than trajectory_max_age
    MALFORMED = 2      # the message does not convert (joint names, sizes, NaN, times)
    DOES_NOT_FIT = 3   # start away from the measured lengths, other rate, FK of the samples
    BUSY = 4           # the controller tracks or stops along a motion, or a load is pending
    STOPPED = 5        # FAULT, QUICK_STOP or IDLE: cdpr/reset first
    STOP_LATCHED = 6   # stopped by cdpr/stop: cdpr/resume first


#: ControllerStatus ``refusal`` before the first refusal.
REFUSAL_NONE = 0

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


def _name(enum_class, code):
    """Return the member name of ``code``, or ``'code N'`` for one this version lacks."""
    try:
        return enum_class(code).name
    except ValueError:
        return 'code %d' % code


@dataclasses.dataclass(frozen=True)
class ControllerReport:
    """
    One ``cdpr_msgs/ControllerStatus``, as plain Python (see :func:`report_from_msg`).

    Attributes
    ----------
    state : State
    fault : Fault
    stop_latched : bool
        Stopped by cdpr/stop: no trajectory until cdpr/resume.
    progress : float
        Fraction of the current trajectory done [0, 1].
    last_event : int
        :class:`Event` code of the last transition (``Event.NONE``: none yet).
    last_event_message : str
    last_event_cable : int
        Offending cable of the last event (0..7, Eq. 8 order), -1 if none.
    refusal : int
        :class:`TrajectoryRefusal` code of the last refused trajectory,
        :data:`REFUSAL_NONE` if none (a code this version lacks is kept).
    refusal_message : str
    refused_stamp_ns : int
        Header stamp of the refused JointTrajectory [ns] (0 if none).

    """

    state: State
    fault: Fault = Fault.NONE
    stop_latched: bool = False
    progress: float = 1.0
    last_event: int = Event.NONE
    last_event_message: str = ''
    last_event_cable: int = -1
    refusal: int = REFUSAL_NONE
    refusal_message: str = ''
    refused_stamp_ns: int = 0

    @property
    def stopped(self):
        """Return True in FAULT, QUICK_STOP or IDLE (a motion ends, the next needs a reset)."""
        return self.state in STOPPED_STATES

    def event_text(self):
        """Return the last event as ``'NAME: message'`` (``'NONE'`` before the first)."""
        name = _name(Event, self.last_event)
        return '%s: %s' % (name, self.last_event_message) if self.last_event_message else name

    def refusal_name(self):
        """Return the name of the last refusal (``'NONE'`` if none)."""
        if self.refusal == REFUSAL_NONE:
            return 'NONE'
        return _name(TrajectoryRefusal, self.refusal)


def report_from_msg(msg):
    """
    Return the :class:`ControllerReport` of a ``cdpr_msgs/ControllerStatus``.

    Raises
    ------
    ValueError
        ``state`` or ``fault`` is a code this version does not know (a newer
        controller): the caller must not guess what it means.

    """
    try:
        state = State(int(msg.state))
    except ValueError:
        raise ValueError('ControllerStatus.state %d is no known STATE_* code'
                         % int(msg.state)) from None
    try:
        fault = Fault(int(msg.fault))
    except ValueError:
        raise ValueError('ControllerStatus.fault %d is no known FAULT_* code'
                         % int(msg.fault)) from None
    return ControllerReport(
        state=state, fault=fault, stop_latched=bool(msg.stop_latched),
        progress=float(msg.progress), last_event=int(msg.last_event),
        last_event_message=str(msg.last_event_message),
        last_event_cable=int(msg.last_event_cable), refusal=int(msg.refusal),
        refusal_message=str(msg.refusal_message),
        refused_stamp_ns=stamp_nanoseconds(msg.refused_stamp))


def report_of(controller, refusal=None):
    """
    Return the :class:`ControllerReport` of a controller object, without a message.

    What :func:`report_from_msg` gives for the ControllerStatus the controller
    node publishes of it (the ROS-less run feeds the goal supervisor with it).

    Parameters
    ----------
    controller : object
        With ``state``, ``fault``, ``stop_latched``, ``progress`` and ``events``
        (``cdpr_control.controller.JointSpaceController``; its enums' values are
        this module's, a test pins them).
    refusal : tuple (TrajectoryRefusal, str, int) or None
        The last refused trajectory: why, the text, its stamp [ns].

    """
    events = controller.events
    last = events[-1] if events else None
    kind, text, stamp_ns = (REFUSAL_NONE, '', 0) if refusal is None else refusal
    return ControllerReport(
        state=State(int(controller.state)), fault=Fault(int(controller.fault)),
        stop_latched=bool(controller.stop_latched), progress=float(controller.progress),
        last_event=Event.NONE if last is None else int(last.event),
        last_event_message='' if last is None else str(last.message),
        last_event_cable=-1 if last is None else int(last.cable),
        refusal=int(kind), refusal_message=str(text), refused_stamp_ns=int(stamp_ns))


def refusal_reason(refusal):
    """
    Return the GoalStatus reason of a trajectory refusal.

    Parameters
    ----------
    refusal : TrajectoryRefusal, int or str
        The refusal, its ControllerStatus code or its name (the /diagnostics text).

    Returns
    -------
    Reason
        From :data:`REFUSAL_REASONS`; ``Reason.FAULT`` for a refusal this
        version does not know (a newer controller): the goal is aborted all the same.

    """
    try:
        if isinstance(refusal, int) and not isinstance(refusal, bool):
            return REFUSAL_REASONS[TrajectoryRefusal(refusal)]
        return REFUSAL_REASONS[TrajectoryRefusal[str(refusal)]]
    except (KeyError, ValueError):
        return Reason.FAULT


def stamp_nanoseconds(stamp):
    """Return a ``builtin_interfaces/Time`` as integer nanoseconds (the KEY_STAMP value)."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
