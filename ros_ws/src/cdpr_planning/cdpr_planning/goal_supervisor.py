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
Goal supervision without ROS: accept or reject, start, watch the controller, end.

One motion at a time. :class:`GoalSupervisor` owns the goal's life cycle
(``cdpr_msgs/GoalStatus``: ACCEPTED -> EXECUTING -> SUCCEEDED / ABORTED /
CANCELED, or REJECTED before any motion) and talks to the world through the
callables it is given (its *ports*), so that the planner node
(:mod:`cdpr_planning.planner_node`) and a ROS-less run drive the same code:

- ``clock()`` -> int: the time [ns] (node clock, or simulated time);
- ``current_pose()`` -> ndarray (5,) or None: the newest measured pose;
- ``plan(pose, request)`` -> CableTrajectory: the checked move
  (:func:`cdpr_planning.goal_check.plan_checked_move`); raises
  :class:`~cdpr_planning.goal_check.GoalRejected` or ValueError;
- ``publish_status(goal_id, status, reason, message)``;
- ``publish_trajectory(trajectory, stamp_ns)``: hand the motion to the controller;
- ``finished(motion, status, reason, message)`` (optional): e.g. end the action goal;
- ``watch(active)`` (optional): :meth:`GoalSupervisor.tick` is needed (True) or
  not (False), e.g. start or cancel a supervision timer.

Its inputs: :meth:`~GoalSupervisor.submit` (a goal), :meth:`~GoalSupervisor.cancel`,
:meth:`~GoalSupervisor.abort` (the run that carries the motion ended),
:meth:`~GoalSupervisor.controller_status` (each
:class:`cdpr_common.controller_status.ControllerReport` of the controller),
:meth:`~GoalSupervisor.tick` (at the supervision rate: starts a follow-up motion
when due, judges the end of the running one).

Thread safety: every method may be called from any thread. "No motion runs,
none is being planned" and the reservation of the slot are one step under a
lock; the planning (milliseconds) runs outside it; a second goal that arrives
meanwhile is rejected at once with ``Reason.BUSY``. The lock is re-entrant: a
port may call back into the supervisor from the same thread (a controller that
refuses the trajectory inside ``publish_trajectory``). Ports are called with
the lock held, so they must not wait for another thread that uses the supervisor.
"""

import dataclasses
import enum
import math
import threading

from cdpr_common import names, ros_graph
from cdpr_common.controller_status import REFUSAL_NONE, refusal_reason, State
from cdpr_kinematics.validation import real
from cdpr_planning.goal_check import GoalRejected, Reason
import numpy as np


#: Defaults of the supervision (the planner node's parameters of the same names).
DEFAULT_GOAL_TOLERANCE = 0.002    # [m] final position error accepted as success
DEFAULT_SETTLE_TIME = 0.5         # [s] after the motion, before judging it
DEFAULT_START_TIMEOUT = 2.0       # [s] tracking beyond the planned end before a timeout


class Status(enum.IntEnum):
    """Life cycle of a goal: the values of cdpr_msgs/GoalStatus STATUS_*."""

    ACCEPTED = 0
    REJECTED = 1
    EXECUTING = 2
    SUCCEEDED = 3
    ABORTED = 4
    CANCELED = 5


@dataclasses.dataclass(eq=False)
class Motion:
    """
    The motion in progress.

    Attributes
    ----------
    goal_id : str
    trajectory : CableTrajectory
        The checked motion handed to the controller.
    goal_pose : ndarray, shape (5,)
        The goal [m, m, m, rad, rad].
    start : float
        Time of its publication [s] (supervisor clock).
    stamp_ns : int
        Header stamp of its trajectory [ns]: a refusal names it.
    context : object
        The caller's (the planner: the action goal handle and its result future).
    follow_up : CableTrajectory or None
        Motion to run after this one succeeded (the circle after its approach).
    settling_since : float or None
        Time after ``start`` at which the controller stopped tracking it [s].

    """

    goal_id: str
    trajectory: object
    goal_pose: np.ndarray
    start: float
    stamp_ns: int
    context: object = None
    follow_up: object = None
    settling_since: float = None

    def elapsed(self, now):
        """Return the time since the start [s] at time ``now`` [s]."""
        return now - self.start

    def desired_pose(self, now):
        """Return the planned pose at ``now`` [s], ndarray (5,) (held after the end)."""
        traj = self.trajectory
        k = min(len(traj) - 1, max(0, int(round(self.elapsed(now) * traj.rate))))
        return traj.q[k]

    def progress(self, now):
        """Return the planned fraction done at ``now`` [s], in [0, 1]."""
        duration = self.trajectory.duration
        return float(min(1.0, self.elapsed(now) / duration if duration > 0 else 1.0))

    def time_remaining(self, now):
        """Return the planned time left at ``now`` [s], >= 0."""
        return float(max(0.0, self.trajectory.duration - self.elapsed(now)))

    def position_error(self, pose):
        """Return the distance of ``pose`` (5,) from the goal position [m]; inf for None."""
        if pose is None:
            return math.inf
        return float(np.linalg.norm(np.asarray(pose)[:3] - self.goal_pose[:3]))


class GoalSupervisor:
    """
    One goal at a time, from its check to its end (see the module docstring).

    Parameters
    ----------
    clock, current_pose, plan, publish_status, publish_trajectory : callable
        Ports (module docstring).
    goal_tolerance : float
        Final position error accepted as success [m], > 0.
    settle_time : float
        Time after the controller stopped tracking within which the goal must
        be reached, and rest before a follow-up motion [s], >= 0.
    start_timeout : float
        Longest the controller may still track beyond the planned end [s], > 0.
    finished, watch : callable, optional
        Ports (module docstring).

    """

    def __init__(self, clock, current_pose, plan, publish_status, publish_trajectory, *,
                 goal_tolerance, settle_time, start_timeout, finished=None, watch=None):
        self.goal_tolerance = real('goal_tolerance', goal_tolerance, low=0.0, low_open=True)
        self.settle_time = real('settle_time', settle_time, low=0.0)
        self.start_timeout = real('start_timeout', start_timeout, low=0.0, low_open=True)
        self._clock = clock
        self._current_pose = current_pose
        self._plan = plan
        self._publish_status = publish_status
        self._publish_trajectory = publish_trajectory
        self._finished = finished
        self._watch = watch
        self._lock = threading.RLock()
        self._motion = None      # Motion running
        self._planning = None    # goal id whose motion is being planned (slot reserved)
        self._pending = None     # (start [s], goal id, CableTrajectory): the next motion
        self._controller = None  # newest ControllerReport

    # ------------------------------------------------------------ properties
    @property
    def motion(self):
        """Return the running :class:`Motion`, or None."""
        return self._motion

    @property
    def controller(self):
        """Return the newest ControllerReport, or None before the first."""
        return self._controller

    @property
    def active(self):
        """Return True while a motion runs, is being planned or waits to start."""
        with self._lock:
            return (self._motion is not None or self._planning is not None
                    or self._pending is not None)

    def _now(self):
        return int(self._clock()) * 1e-9

    # ----------------------------------------------------------------- goals
    def _check_free(self):
        # With the lock held.
        if self._motion is not None:
            raise GoalRejected(Reason.BUSY, 'motion %r still running' % self._motion.goal_id)
        if self._planning is not None:
            raise GoalRejected(Reason.BUSY, 'goal %r is being planned' % self._planning)
        if self._pending is not None:
            raise GoalRejected(Reason.BUSY, 'motion %r is about to start' % self._pending[1])

    def _check_controller(self):
        # With the lock held. No report yet: the controller refuses what it cannot run.
        report = self._controller
        if report is None:
            return
        if report.stopped:
            raise GoalRejected(Reason.FAULT, 'controller is %s: call /%s first'
                               % (report.state.name, ros_graph.SERVICE_RESET))
        if report.stop_latched:
            raise GoalRejected(Reason.FAULT, 'controller was stopped: call /%s first'
                               % ros_graph.SERVICE_RESUME)

    def check_free(self):
        """Raise GoalRejected (BUSY) if a motion runs, is planned or pending."""
        with self._lock:
            self._check_free()

    def submit(self, goal_id, request, context=None, follow_up=None, announce=True):
        """
        Check and plan a goal and start its motion, or reject it.

        Parameters
        ----------
        goal_id : str
            Identifier of the goal in its statuses.
        request : GoalRequest
            The goal (pose, duration, limits).
        context : object, optional
            Kept in :attr:`Motion.context` (the planner: the action goal handle).
        follow_up : CableTrajectory, optional
            Motion to start ``settle_time`` after this one succeeded.
        announce : bool
            Publish ACCEPTED before EXECUTING (the circle service does not).

        Returns
        -------
        Motion
            Running (EXECUTING published, trajectory handed to the controller).

        Raises
        ------
        GoalRejected
            BUSY (a motion runs, is being planned or is about to start), FAULT
            (the controller is stopped or latched), NOT_HOMED (no pose yet), or
            the planning core's reason (OUT_OF_RANGE for its other ValueErrors).
            Nothing was published: the caller reports the rejection.

        """
        with self._lock:
            self._check_free()
            self._check_controller()
            pose = self._current_pose()
            if pose is None:
                raise GoalRejected(Reason.NOT_HOMED, 'no pose yet: no joint states on %s '
                                   '(drive not running or not homed)'
                                   % names.TOPIC_JOINT_STATES)
            self._planning = str(goal_id)       # reserved: a second goal gets BUSY
        try:
            trajectory = self._plan(pose, request)
        except GoalRejected:
            self._release()
            raise
        except ValueError as error:  # planning errors of the cores: reject, never move
            self._release()
            raise GoalRejected(Reason.OUT_OF_RANGE, str(error)) from None
        except BaseException:
            self._release()
            raise
        with self._lock:
            self._planning = None
            try:
                self._check_controller()      # a report that arrived while planning
            except GoalRejected:
                self._watch_active()
                raise
            if announce:
                self._publish_status(goal_id, Status.ACCEPTED, Reason.NONE, '')
            return self._start(goal_id, trajectory, request.pose, context, follow_up)

    def _release(self):
        with self._lock:
            self._planning = None
            self._watch_active()

    def _watch_active(self):
        # With the lock held.
        if self._watch is not None:
            self._watch(self._motion is not None or self._pending is not None)

    def _start(self, goal_id, trajectory, goal_pose, context=None, follow_up=None):
        # With the lock held.
        now_ns = int(self._clock())
        motion = Motion(str(goal_id), trajectory, np.asarray(goal_pose, dtype=float),
                        now_ns * 1e-9, now_ns, context, follow_up)
        # Running before it is published: the controller may refuse it at once.
        self._motion = motion
        self._watch_active()
        self._publish_status(motion.goal_id, Status.EXECUTING, Reason.NONE,
                             '%.3f s motion' % trajectory.duration)
        self._publish_trajectory(trajectory, now_ns)
        return motion

    def cancel(self, motion, message):
        """End ``motion`` as CANCELED (if it still runs); return True if it did."""
        with self._lock:
            if self._motion is not motion or motion is None:
                return False
            self._finish(motion, Status.CANCELED, Reason.NONE, message)
            return True

    def abort(self, reason, message):
        """End the running motion as ABORTED with ``reason``; return True if one ran."""
        with self._lock:
            motion = self._motion
            if motion is None:
                return False
            self._finish(motion, Status.ABORTED, Reason(reason), message)
            return True

    def _finish(self, motion, status, reason, message):
        # With the lock held.
        self._motion = None
        self._publish_status(motion.goal_id, status, reason, message)
        if self._finished is not None:
            self._finished(motion, status, reason, message)
        if status == Status.SUCCEEDED and motion.follow_up is not None:
            # The next motion (the circle after its approach) starts from rest: after
            # settle_time at the reached pose, as the offline run starts its motions.
            self._pending = (self._now() + self.settle_time, motion.goal_id + '/circle',
                             motion.follow_up)
        self._watch_active()

    # ------------------------------------------------------------ controller
    def controller_status(self, report):
        """
        Take a controller report; abort the motion it refused or gave up.

        Parameters
        ----------
        report : cdpr_common.controller_status.ControllerReport
            The controller's newest status
            (:func:`cdpr_common.controller_status.report_from_msg`).

        """
        with self._lock:
            self._controller = report
            motion = self._motion
            if motion is None:
                pending = self._pending
                if pending is not None and (report.stopped or report.stop_latched):
                    self._pending = None      # the next motion does not start
                    self._publish_status(pending[1], Status.ABORTED, Reason.FAULT,
                                         'not started: the controller is %s%s' % (
                                             report.state.name,
                                             ' (stopped)' if report.stop_latched else ''))
                    self._watch_active()
                return
            if report.refusal != REFUSAL_NONE and report.refused_stamp_ns == motion.stamp_ns:
                self._finish(motion, Status.ABORTED, refusal_reason(report.refusal),
                             'controller refused the trajectory (%s): %s'
                             % (report.refusal_name(), report.refusal_message))
            elif report.stopped:
                self._finish(motion, Status.ABORTED, Reason.FAULT,
                             'controller is %s (fault %s, last event %s)'
                             % (report.state.name, report.fault.name, report.event_text()))
            elif report.stop_latched:
                self._finish(motion, Status.ABORTED, Reason.FAULT,
                             'controller was stopped (/%s): call /%s before the next goal'
                             % (ros_graph.SERVICE_STOP, ros_graph.SERVICE_RESUME))

    # ------------------------------------------------------------ supervision
    def tick(self):
        """
        Start a follow-up that is due; end the running motion when it is over.

        The motion is done when its planned time is over and the controller no
        longer tracks it (the next trajectory needs it HOLDING); it may have
        started later than its publication (loading takes time on a busy
        machine), so the settle time counts from when it stops tracking, within
        ``start_timeout``. Success: the position error of ``current_pose()`` is
        within ``goal_tolerance``; else ABORTED with TIMEOUT.
        """
        with self._lock:
            now = self._now()
            motion = self._motion
            if motion is None:
                pending = self._pending
                if pending is not None and now >= pending[0]:
                    self._pending = None
                    follow_up = pending[2]
                    self._start(pending[1], follow_up, follow_up.q[-1])
                elif pending is None:
                    self._watch_active()
                return
            elapsed = motion.elapsed(now)
            duration = motion.trajectory.duration
            if elapsed < duration:
                return
            error = motion.position_error(self._current_pose())
            report = self._controller
            if report is not None and report.state is State.TRACKING:
                if elapsed < duration + self.start_timeout:
                    return
                self._finish(motion, Status.ABORTED, Reason.TIMEOUT,
                             'the controller still tracks the motion %.2f s after its planned '
                             'end (start_timeout %g s)' % (elapsed - duration,
                                                           self.start_timeout))
                return
            if motion.settling_since is None:
                motion.settling_since = elapsed
            if error <= self.goal_tolerance:
                self._finish(motion, Status.SUCCEEDED, Reason.NONE,
                             'reached the goal within %.3g m' % error)
            elif elapsed >= motion.settling_since + self.settle_time:
                self._finish(motion, Status.ABORTED, Reason.TIMEOUT,
                             'final position error %.4g m > tolerance %g m'
                             % (error, self.goal_tolerance))
