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
The PoseTrajectory type: pose q(t), rate q_dot(t), acceleration q_ddot(t).

A pose is q = (x, y, z, psi, theta) [m, m, m, rad, rad]. Every trajectory starts at
t = 0, ends at ``duration`` and holds its end poses outside [0, duration] (zero
rates). Three concrete kinds:

- :class:`PathTrajectory`: a geometric path q(s) driven by a time law s(t)
  (chain rule: q_dot = q'(s) s_dot, q_ddot = q''(s) s_dot^2 + q'(s) s_ddot);
- :class:`SplineTrajectory`: a C2 spline through samples (files);
- :class:`HoldTrajectory`: a constant pose.
"""

from cdpr_kinematics.validation import real, real_array
from cdpr_planning.time_laws import quintic_in_time
import numpy as np

POSE_SIZE = 5


class TrajectoryError(ValueError):
    """Invalid trajectory definition or evaluation time."""


def check_pose(q, name='pose'):
    """
    Return q as a float array of shape (5,), or raise TrajectoryError.

    Parameters
    ----------
    q : array_like, shape (5,)
        Pose (x, y, z, psi, theta) [m, m, m, rad, rad].
    name : str
        Name used in the error message.

    Raises
    ------
    TrajectoryError
        Not 5 numbers (strings, None, bools, ragged, wrong shape), or not finite.

    """
    arr = real_array(name, q, error=TrajectoryError, finite=False)
    if arr.shape != (POSE_SIZE,):
        raise TrajectoryError('%s must have shape (5,) = (x, y, z, psi, theta), got %s'
                              % (name, arr.shape))
    if not np.all(np.isfinite(arr)):
        raise TrajectoryError('%s must be finite, got %s' % (name, arr.tolist()))
    return arr


def _check_times(t):
    t = real_array('trajectory times', t, error=TrajectoryError, finite=False)
    if not np.all(np.isfinite(t)):
        raise TrajectoryError('trajectory times must be finite')
    return t


class PoseTrajectory:
    """
    Base class: a pose trajectory over [0, duration].

    Subclasses implement :meth:`_evaluate` on times already clamped to
    [0, duration]; :meth:`evaluate` zeroes the rates outside that interval.
    """

    def __init__(self, duration, name='trajectory'):
        """Store the duration [s] (finite, >= 0) and a name for messages and logs."""
        duration = real('duration [s]', duration, error=TrajectoryError, low=0.0)
        self.duration = duration
        self.name = str(name)

    def evaluate(self, t):
        """
        Evaluate the trajectory at times t.

        Parameters
        ----------
        t : array_like, shape (...)
            Time since the start [s].

        Returns
        -------
        q, q_dot, q_ddot : ndarray, shape (..., 5)
            Pose [m, m, m, rad, rad], its rate [m/s, rad/s] and acceleration
            [m/s^2, rad/s^2].

        """
        t = _check_times(t)
        tc = np.clip(t, 0.0, self.duration)
        q, qd, qdd = self._evaluate(tc)
        outside = ((t < 0.0) | (t > self.duration))[..., None]
        qd = np.where(outside, 0.0, qd)
        qdd = np.where(outside, 0.0, qdd)
        return q, qd, qdd

    def _evaluate(self, t):
        raise NotImplementedError

    @property
    def start_pose(self):
        """Pose at t = 0, shape (5,)."""
        return self.evaluate(0.0)[0]

    @property
    def end_pose(self):
        """Pose at t = duration, shape (5,)."""
        return self.evaluate(self.duration)[0]


class PathTrajectory(PoseTrajectory):
    """
    A path q(s), s in [0, 1], driven by the quintic time law of Eq. (65).

    Parameters
    ----------
    path : callable
        ``path(s) -> (q, dq_ds, d2q_ds2)``, each of shape (..., 5) for s of shape (...).
    duration : float
        Duration T [s], > 0.
    name : str
        Name of the trajectory.

    """

    def __init__(self, path, duration, name='path'):
        """Store the path and the duration."""
        super().__init__(duration, name)
        if self.duration <= 0.0:
            raise TrajectoryError('a path trajectory needs a duration > 0 s')
        self._path = path

    def _evaluate(self, t):
        s, sd, sdd = quintic_in_time(t, self.duration)
        p, dp, ddp = self._path(s)
        # Chain rule: q_dot = q'(s) s_dot, q_ddot = q''(s) s_dot^2 + q'(s) s_ddot.
        sd = sd[..., None]
        sdd = sdd[..., None]
        return p, dp * sd, ddp * sd * sd + dp * sdd


class SplineTrajectory(PoseTrajectory):
    """
    A trajectory given by a piecewise-polynomial spline of the pose in time.

    Parameters
    ----------
    spline : scipy.interpolate.PPoly or BSpline-like
        Callable ``spline(t, nu)`` returning the nu-th derivative, shape (..., 5),
        defined on [0, duration].
    duration : float
        Duration [s].
    name : str
        Name of the trajectory.

    """

    def __init__(self, spline, duration, name='spline'):
        """Store the spline."""
        super().__init__(duration, name)
        self._spline = spline

    def _evaluate(self, t):
        return self._spline(t, 0), self._spline(t, 1), self._spline(t, 2)


class HoldTrajectory(PoseTrajectory):
    """Constant pose during ``duration`` seconds."""

    def __init__(self, pose, duration=0.0, name='hold'):
        """Store the held pose, shape (5,) [m, m, m, rad, rad]."""
        super().__init__(duration, name)
        self._pose = check_pose(pose)

    def _evaluate(self, t):
        q = np.broadcast_to(self._pose, t.shape + (POSE_SIZE,)).copy()
        zero = np.zeros_like(q)
        return q, zero, zero.copy()
