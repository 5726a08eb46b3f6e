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
Point-to-point moves: a straight line in (x, y, z, psi, theta) with a quintic law.

The duration is ``max(requested, T_min)`` where T_min is the shortest quintic
duration that keeps the linear speed / acceleration (norm of the xyz part) and each
angular rate / acceleration within :class:`MotionLimits` (see
:func:`time_laws.quintic_min_duration`). Along a straight line every coordinate
follows the same s(t), so the peaks of all coordinates are reached together and the
limits are exact, not conservative.
"""

from cdpr_kinematics.validation import real
from cdpr_planning.limits import MotionLimits
from cdpr_planning.pose_trajectory import check_pose, PathTrajectory, TrajectoryError
from cdpr_planning.time_laws import quintic_min_duration
import numpy as np

#: Shortest duration of any move [s] (a zero-length move still lasts this long).
MIN_MOVE_DURATION = 0.05
#: Longest duration of a move [s].
MAX_MOVE_DURATION = 600.0


def min_move_duration(start, goal, limits):
    """
    Shortest quintic duration of the straight move from ``start`` to ``goal``.

    Parameters
    ----------
    start, goal : array_like, shape (5,)
        Poses [m, m, m, rad, rad].
    limits : MotionLimits
        Velocity and acceleration limits.

    Returns
    -------
    float
        T_min [s] (0 for identical poses).

    """
    start = check_pose(start, 'start pose')
    goal = check_pose(goal, 'goal pose')
    delta = goal - start
    linear = float(np.linalg.norm(delta[:3]))
    times = [quintic_min_duration(linear, limits.linear_velocity, limits.linear_acceleration)]
    for angle in np.abs(delta[3:]):
        times.append(quintic_min_duration(float(angle), limits.angular_velocity,
                                          limits.angular_acceleration))
    return max(times)


def point_to_point(start, goal, limits=None, duration=0.0, name='point_to_point'):
    """
    Plan a straight quintic move from ``start`` to ``goal``.

    Parameters
    ----------
    start, goal : array_like, shape (5,)
        Current and goal pose (x, y, z, psi, theta) [m, m, m, rad, rad].
    limits : MotionLimits, optional
        Velocity / acceleration limits (default: ``MotionLimits()``).
    duration : float
        Requested duration [s]; 0 = as fast as the limits allow. A requested duration
        shorter than the limits allow is lengthened (never a limit violation).
    name : str
        Name of the trajectory.

    Returns
    -------
    PathTrajectory
        q(s) = start + s (goal - start), s of Eq. (65)'s quintic law.

    Raises
    ------
    TrajectoryError
        A pose that is not 5 finite numbers, a duration that is not a number in
        [0, MAX_MOVE_DURATION], limits that are not MotionLimits, or a move
        longer than MAX_MOVE_DURATION.

    """
    limits = MotionLimits() if limits is None else limits
    if not isinstance(limits, MotionLimits):
        raise TrajectoryError('limits must be MotionLimits, got %r' % (limits,))
    start = check_pose(start, 'start pose')
    goal = check_pose(goal, 'goal pose')
    duration = real('requested duration [s] (0 = from limits)', duration,
                    error=TrajectoryError, low=0.0, high=MAX_MOVE_DURATION)
    t_min = min_move_duration(start, goal, limits)
    total = max(duration, t_min, MIN_MOVE_DURATION)
    if total > MAX_MOVE_DURATION:
        raise TrajectoryError('move needs %.1f s under the limits, more than the allowed '
                              '%g s' % (total, MAX_MOVE_DURATION))
    delta = goal - start

    def path(s):
        s = np.asarray(s, dtype=float)[..., None]
        q = start + s * delta
        dq = np.broadcast_to(delta, q.shape).copy()
        return q, dq, np.zeros_like(q)

    return PathTrajectory(path, total, name=name)
