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
Validation of a goal and of its planned motion before anything moves.

Order of the checks (the first failure is the reason of the rejection):

1. numbers finite (``NOT_FINITE``) and in range (``OUT_OF_RANGE``): duration, limits,
   psi, theta; a field that is not a number at all (a string, a list where a
   number belongs, ``None``, a dict, a bool: ``True`` is not 1.0) or a pose of
   the wrong shape is ``OUT_OF_RANGE``, a current pose that is not 5 finite
   numbers ``NOT_FINITE`` (unknown);
2. goal position inside the base cuboid (``OUTSIDE_WORKSPACE``);
3. after planning and sampling: cable lengths within [l_min, l_max] of the robot
   parameters (``CABLE_LIMITS``);
4. the dynamic feasible workspace condition of the workspace library
   (:func:`cdpr_kinematics.workspace.is_feasible`) at path samples, for an
   acceleration box around the planned acceleration (``OUTSIDE_WORKSPACE``);
5. feedforward tensions within [f_min, f_max] at every sample (``TENSION_LIMITS``).

The collision part of 4 keeps the cables one diameter apart (``robot.cables.diameter``,
a cable axis half a diameter from a plate): the physical criterion, stricter than
the paper's centre lines of the workspace presets. When a goal is rejected for
its angle (theta out of range, or a pose outside the workspace at its theta),
the message names the theta and phi (Eq. 6) intervals feasible at rest at that
position (:func:`angle_hint`), so that a goal can be sent that works; the
interval search runs only when rejecting.

:class:`Reason` (:mod:`cdpr_common.goal_reasons`, used here under this module's name
too) holds the ``REASON_*`` constants of ``cdpr_msgs/GoalStatus``.
"""

import dataclasses
import math

from cdpr_common.goal_reasons import Reason
from cdpr_kinematics.validation import real, real_array
from cdpr_planning.cable_trajectory import sample_cable_trajectory
from cdpr_planning.limits import LimitsError, MotionLimits
from cdpr_planning.point_to_point import MAX_MOVE_DURATION, point_to_point
from cdpr_planning.pose_trajectory import TrajectoryError
import numpy as np

#: Allowed range of psi [rad]; theta is bounded by params.theta_min / theta_max.
PSI_RANGE = (-math.pi, math.pi)
#: Spacing of the workspace checks along a path [s].
WORKSPACE_CHECK_PERIOD = 0.05
#: Distance between the current pose and a trajectory's start accepted [m or rad].
START_TOLERANCE = 2e-3


class GoalRejected(ValueError):
    """
    A goal that must not be executed.

    Attributes
    ----------
    reason : Reason
        Reason code (GoalStatus REASON_*).
    message : str
        Human-readable explanation naming the offending value and the allowed range.
    time : float or None
        Time along the planned motion where the check failed [s].

    """

    def __init__(self, reason, message, time=None):
        """Store the reason code, the message and the failing time."""
        super().__init__('%s: %s' % (Reason(reason).name, message))
        self.reason = Reason(reason)
        self.message = str(message)
        self.time = time


@dataclasses.dataclass(frozen=True)
class GoalRequest:
    """
    A pose goal as the planner receives it (PoseGoal / MoveToPose fields, SI).

    ``duration`` and the four limits use 0 for "derive / configured default".
    """

    pose: tuple
    duration: float = 0.0
    max_linear_velocity: float = 0.0
    max_angular_velocity: float = 0.0
    max_linear_acceleration: float = 0.0
    max_angular_acceleration: float = 0.0


class _NotANumber(ValueError):
    """A field's type or shape is wrong (re-raised as GoalRejected OUT_OF_RANGE)."""


_SCALAR_FIELDS = ('duration', 'max_linear_velocity', 'max_angular_velocity',
                  'max_linear_acceleration', 'max_angular_acceleration')


def _pose_field(name, value, reason):
    """Return ``value`` as 5 floats (maybe not finite); GoalRejected(reason) if not."""
    try:
        if isinstance(value, (list, tuple)):
            # Element by element: numpy would take (0.1, ..., True) as floats.
            for label, item in zip(('x', 'y', 'z', 'psi', 'theta'), value):
                real('%s %s' % (name, label), item, error=_NotANumber, finite=False)
        return real_array(name, value, shape=(5,), error=_NotANumber, finite=False)
    except _NotANumber as error:
        raise GoalRejected(reason, '%s (x, y, z, psi, theta): %s' % (name, error)) from None


def _scalar_field(name, value):
    """Return ``value`` as a float (maybe not finite); OUT_OF_RANGE if not a number."""
    try:
        return real(name, value, error=_NotANumber, finite=False)
    except _NotANumber as error:
        raise GoalRejected(Reason.OUT_OF_RANGE, str(error)) from None


def check_request_numbers(request, params, base_limits=None):
    """
    Check types, finiteness and ranges of a goal request; return its MotionLimits.

    Raises
    ------
    GoalRejected
        NOT_FINITE (NaN or +-inf), OUT_OF_RANGE (out of range, or not a number:
        a string, ``None``, a bool, a container, a pose of the wrong shape).

    """
    base_limits = MotionLimits() if base_limits is None else base_limits
    if not isinstance(base_limits, MotionLimits):
        raise GoalRejected(Reason.OUT_OF_RANGE, 'base limits must be MotionLimits, got %r'
                           % (base_limits,))
    missing = [key for key in ('pose',) + _SCALAR_FIELDS if not hasattr(request, key)]
    if missing:
        raise GoalRejected(Reason.OUT_OF_RANGE, 'goal request %s lacks %s'
                           % (type(request).__name__, ', '.join(missing)))
    pose = _pose_field('pose', request.pose, Reason.OUT_OF_RANGE)
    scalars = {label: _scalar_field(label, getattr(request, label))
               for label in _SCALAR_FIELDS}
    for label, value in zip(('x', 'y', 'z', 'psi', 'theta'), pose):
        if not math.isfinite(value):
            raise GoalRejected(Reason.NOT_FINITE, 'pose %s is %r' % (label, float(value)))
    for label, value in scalars.items():
        if not math.isfinite(value):
            raise GoalRejected(Reason.NOT_FINITE, '%s is %r' % (label, value))
        if value < 0.0:
            raise GoalRejected(Reason.OUT_OF_RANGE, '%s must be >= 0 (0 = default), got %g'
                               % (label, value))
    if scalars['duration'] > MAX_MOVE_DURATION:
        raise GoalRejected(Reason.OUT_OF_RANGE, 'duration %g s outside [0, %g] s'
                           % (scalars['duration'], MAX_MOVE_DURATION))
    if not PSI_RANGE[0] <= pose[3] <= PSI_RANGE[1]:
        raise GoalRejected(Reason.OUT_OF_RANGE, 'psi %g rad outside [%g, %g] rad'
                           % (pose[3], PSI_RANGE[0], PSI_RANGE[1]))
    if not params.theta_min <= pose[4] <= params.theta_max:
        raise GoalRejected(Reason.OUT_OF_RANGE, 'theta %g rad outside [%g, %g] rad%s'
                           % (pose[4], params.theta_min, params.theta_max,
                              angle_hint(pose, params)))
    try:
        return base_limits.with_overrides(
            scalars['max_linear_velocity'], scalars['max_angular_velocity'],
            scalars['max_linear_acceleration'], scalars['max_angular_acceleration'])
    except LimitsError as exc:
        raise GoalRejected(Reason.OUT_OF_RANGE, str(exc)) from None


def check_inside_base(pose, params):
    """
    Reject a position outside the base cuboid L_A1 x L_A2 x L_A3 centred at O.

    Raises
    ------
    GoalRejected
        OUTSIDE_WORKSPACE; OUT_OF_RANGE (not 5 numbers), NOT_FINITE.

    """
    half = 0.5 * np.array([params.L_A1, params.L_A2, params.L_A3])
    position = _pose_field('pose', pose, Reason.OUT_OF_RANGE)[:3]
    if not np.all(np.isfinite(position)):
        raise GoalRejected(Reason.NOT_FINITE, 'pose position %s is not finite'
                           % (position.tolist(),))
    outside = np.abs(position) > half
    if np.any(outside):
        k = int(np.argmax(outside))
        raise GoalRejected(Reason.OUTSIDE_WORKSPACE, '%s = %.4f m outside the base [%.4f, %.4f] m'
                           % ('xyz'[k], position[k], -half[k], half[k]))


def angle_hint(pose, params):
    """
    Return text naming the feasible theta and phi intervals at a pose's position, or ''.

    The intervals are those of the dynamic feasible workspace at rest (static
    box, Eq. 63, the cable diameter as clearance) at P and psi of ``pose``, on
    the theta lattice of :func:`cdpr_kinematics.workspace.feasible_theta_intervals`
    (0.625 deg of theta); phi from Eq. (6). Empty when P is outside the base
    or not finite, or when ``pose``'s theta lies in a feasible interval (the
    angle is not what fails).

    Parameters
    ----------
    pose : array_like, shape (5,)
        (x, y, z, psi, theta) [m, m, m, rad, rad].
    params : RobotParams
        Model parameters.

    Returns
    -------
    str
        ``'; at P = ... with psi = ...: feasible phi in [a, b] deg (theta in [c, d] rad)'``,
        ``'; no theta ... is feasible at P = ...'`` or ``''``.

    """
    from cdpr_kinematics.workspace import feasible_theta_intervals
    pose = np.asarray(pose, dtype=float)
    half = 0.5 * np.array([params.L_A1, params.L_A2, params.L_A3])
    if not (np.all(np.isfinite(pose)) and np.all(np.abs(pose[:3]) <= half)):
        return ''
    theta, phi = feasible_theta_intervals(params, pose[:3], float(pose[3]),
                                          clearance=params.cable_diameter)
    where = 'at P = %s m with psi = %.4g rad' % (np.round(pose[:3], 4).tolist(), pose[3])
    if len(theta) == 0:
        return ('; no theta in [%.4g, %.4g] rad is feasible %s'
                % (params.theta_min, params.theta_max, where))
    if np.any((theta[:, 0] <= pose[4]) & (pose[4] <= theta[:, 1])):
        return ''
    parts = ['phi in [%.1f, %.1f] deg (theta in [%.4f, %.4f] rad)'
             % (math.degrees(p[0]), math.degrees(p[1]), t[0], t[1])
             for t, p in zip(theta, phi)]
    return '; feasible at rest %s: %s' % (where, ' or '.join(parts))


def _acceleration_box(qdd, margin):
    # Imported here: the workspace package is the workspace engineer's and imports
    # the model library; planning alone must stay importable for pure path tests.
    from cdpr_kinematics.workspace import AccelerationBox
    return AccelerationBox.from_pose_acceleration(qdd - margin, qdd + margin)


def check_cable_trajectory(cable_trajectory, params, acceleration_margin=None,
                           workspace_period=WORKSPACE_CHECK_PERIOD):
    """
    Check a sampled motion against cable limits, the workspace and tension limits.

    Parameters
    ----------
    cable_trajectory : CableTrajectory
        Planned motion.
    params : RobotParams
        Model parameters.
    acceleration_margin : array_like, shape (5,), optional
        Half-width of the acceleration box around the planned acceleration
        [m/s^2, rad/s^2] (default 0: the planned acceleration only).
    workspace_period : float
        Spacing of the workspace checks along the path [s].

    Raises
    ------
    GoalRejected
        CABLE_LIMITS, OUTSIDE_WORKSPACE, TENSION_LIMITS.

    """
    from cdpr_kinematics.workspace import is_feasible, trajectory_feasibility
    traj = cable_trajectory
    lengths = traj.lengths
    low = lengths < params.l_min
    high = lengths > params.l_max
    if np.any(low | high):
        k, j = np.argwhere(low | high)[0]
        raise GoalRejected(Reason.CABLE_LIMITS,
                           'cable %d length %.4f m at t = %.3f s outside [%.3f, %.3f] m'
                           % (j, lengths[k, j], traj.t[k], params.l_min[j], params.l_max[j]),
                           time=float(traj.t[k]))
    margin = np.zeros(5) if acceleration_margin is None else np.asarray(
        acceleration_margin, dtype=float)
    stride = max(1, int(round(workspace_period * traj.rate)))
    indices = list(range(0, len(traj), stride))
    if indices[-1] != len(traj) - 1:
        indices.append(len(traj) - 1)
    # All samples in one vectorised evaluation (Eq. 63 per sample, the same
    # criterion as is_feasible); the single-pose call only words the rejection.
    # Collisions with the physical cable diameter (the cables must not rub).
    batch = trajectory_feasibility(traj.q[indices], traj.qd[indices], traj.qdd[indices],
                                   params, acceleration_margin=margin, with_margin=False,
                                   clearance=params.cable_diameter)
    if not np.all(batch.feasible):
        k = indices[int(np.argmin(batch.feasible))]
        result = is_feasible(traj.q[k], _acceleration_box(traj.qdd[k], margin), params,
                             qd=traj.qd[k], clearance=params.cable_diameter)
        # The angles that work: at the goal (the last sample) if its theta fails
        # there at rest, else at the failing sample.
        hint = angle_hint(traj.q[-1], params) or angle_hint(traj.q[k], params)
        raise GoalRejected(Reason.OUTSIDE_WORKSPACE,
                           'pose %s at t = %.3f s is outside the dynamic feasible '
                           'workspace (%s)%s' % (np.round(traj.q[k], 4).tolist(), traj.t[k],
                                                 result.reason, hint),
                           time=float(traj.t[k]))
    if not np.all(traj.tension_feasible):
        k = int(np.argmin(traj.tension_feasible))
        raise GoalRejected(Reason.TENSION_LIMITS,
                           'no tensions within [f_min, f_max] at t = %.3f s (margin %.3g N)'
                           % (traj.t[k], traj.tension_margin[k]), time=float(traj.t[k]))


def check_start(trajectory, current_pose, tolerance=START_TOLERANCE):
    """
    Reject a trajectory that does not start at the current pose (within tolerance).

    Raises
    ------
    GoalRejected
        OUT_OF_RANGE; NOT_FINITE (current pose unknown: not 5 finite numbers).

    """
    current = _pose_field('current pose', current_pose, Reason.NOT_FINITE)
    if not np.all(np.isfinite(current)):
        raise GoalRejected(Reason.NOT_FINITE, 'current pose unknown or not finite: %s'
                           % (current.tolist(),))
    tolerance = _scalar_field('start tolerance', tolerance)
    error = np.abs(np.asarray(trajectory.start_pose) - current)
    if not np.all(error <= tolerance):
        raise GoalRejected(Reason.OUT_OF_RANGE,
                           'trajectory %r starts %.4g away from the current pose (allowed %g)'
                           % (trajectory.name, float(np.max(error)), tolerance))


def plan_checked_move(current_pose, request, params, base_limits=None, rate=1000.0,
                      f_ref=None):
    """
    Plan, sample and check a point-to-point move; reject before any motion.

    Parameters
    ----------
    current_pose : array_like, shape (5,)
        Where the platform is [m, m, m, rad, rad].
    request : GoalRequest
        The goal (duration and limits: 0 = default).
    params : RobotParams
        Model parameters.
    base_limits : MotionLimits, optional
        Configured limits (the request may only lower them).
    rate : float
        Sample rate [Hz].
    f_ref : array_like, shape (8,), optional
        Reference pretension [N].

    Returns
    -------
    CableTrajectory
        The checked motion.

    Raises
    ------
    GoalRejected
        With the first failing check's reason.

    """
    limits = check_request_numbers(request, params, base_limits)
    current = _pose_field('current pose', current_pose, Reason.NOT_FINITE)
    if not np.all(np.isfinite(current)):
        raise GoalRejected(Reason.NOT_FINITE, 'current pose unknown or not finite: %s'
                           % (current.tolist(),))
    rate = _scalar_field('rate [Hz]', rate)
    if not (math.isfinite(rate) and rate > 0.0):
        raise GoalRejected(Reason.OUT_OF_RANGE, 'rate must be finite and > 0 Hz, got %r'
                           % rate)
    goal = np.asarray(request.pose, dtype=float)
    check_inside_base(goal, params)
    try:
        trajectory = point_to_point(current, goal, limits, float(request.duration))
    except TrajectoryError as exc:
        raise GoalRejected(Reason.OUT_OF_RANGE, str(exc)) from None
    cable_trajectory = sample_cable_trajectory(trajectory, params, rate=rate, f_ref=f_ref)
    check_cable_trajectory(cable_trajectory, params)
    return cable_trajectory
