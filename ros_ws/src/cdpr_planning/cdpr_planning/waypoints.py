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
A cable trajectory as waypoints, and back to the control rate.

The planner samples a motion at the control rate (1 kHz). Sent as one
``trajectory_msgs/JointTrajectory`` point per sample, the circle of Eq. (65) is
5001 points, 1.5 MB, and about 0.2 s of CPU to build and again to convert in
rclpy; the controller's executor thread would spend that beside the 1 kHz loop.
As joint_trajectory_controller does, the trajectory travels as waypoints
instead, every ``stride`` samples (10 ms at 1 kHz, and always the last sample),
each with the lengths, rates and accelerations, and the receiver puts the
control-rate samples back by quintic Hermite interpolation: on each interval the
polynomial that matches l, l_dot and l_ddot at both ends. For the smooth
motions of the planner that is exact far below the encoder resolution (the tests
bound it); the feedforward tensions, a smooth function of the motion, are
interpolated by cubic Hermite on their values and finite-difference slopes.

The Hermite basis is written out here, vectorised over samples and cables
(about 5 ms for the circle): ``scipy.interpolate.BPoly.from_derivatives`` builds
the same quintic (a test compares them) but loops over the intervals in Python,
80 ms per cable for the circle, in the controller's executor thread beside the
loop.

Shapes: N samples, M waypoints, 8 cables; SI units (s, m, m/s, m/s^2, N).
"""

from cdpr_kinematics.validation import integer, real, real_array
import numpy as np

#: Samples between two waypoints at the control rate (10 ms at 1 kHz).
DEFAULT_STRIDE = 10


class WaypointError(ValueError):
    """Waypoints with a bad time base, or resampling asked at another rate."""


def waypoint_indices(n, stride=DEFAULT_STRIDE):
    """
    Return the sample indices kept as waypoints: every ``stride``-th and the last.

    Parameters
    ----------
    n : int
        Number of samples (>= 1).
    stride : int
        Samples between two waypoints (>= 1).

    Returns
    -------
    ndarray of int, shape (M,)

    Raises
    ------
    WaypointError
        ``n`` or ``stride`` not an integer >= 1 (a float, a bool, a string ...).

    """
    n = integer('number of samples n', n, error=WaypointError, low=1)
    stride = integer('waypoint stride', stride, error=WaypointError, low=1)
    index = np.arange(0, n, stride)
    if index[-1] != n - 1:
        index = np.append(index, n - 1)
    return index


def _intervals(t, at):
    """Return (interval index k (N,), s = (at - t_k) / h_k (N,), h_k (N,)) of times ``at``."""
    k = np.clip(np.searchsorted(t, at, side='right') - 1, 0, len(t) - 2)
    h = t[k + 1] - t[k]
    return k, (at - t[k]) / h, h


def evaluate(t, lengths, velocities, accelerations, at, derivatives=1):
    """
    Evaluate the quintic Hermite interpolant of waypoints (and its derivatives).

    On [t_k, t_k+1], with s = (t - t_k) / h, h = t_k+1 - t_k:
    l(t) = H00 l_k + h H10 l_dot_k + h^2 H20 l_ddot_k + H01 l_k+1 + h H11 l_dot_k+1
    + h^2 H21 l_ddot_k+1, the quintic Hermite basis of s.

    Parameters
    ----------
    t : ndarray, shape (M,)
        Increasing waypoint times [s].
    lengths, velocities, accelerations : ndarray, shape (M, 8)
        l [m], l_dot [m/s], l_ddot [m/s^2] at the waypoints.
    at : ndarray, shape (N,)
        Times to evaluate at [s]; clamped to [t[0], t[-1]].
    derivatives : int
        1: the lengths only; 2: also the rates; 3: also the accelerations.

    Returns
    -------
    list of ndarray, shape (N, 8)
        Lengths [m] (and rates [m/s], accelerations [m/s^2]).

    """
    t = np.asarray(t, dtype=float)
    at = np.clip(np.asarray(at, dtype=float), t[0], t[-1])
    values = [np.asarray(a, dtype=float) for a in (lengths, velocities, accelerations)]
    if len(t) == 1:
        return [np.repeat(rows[:1], len(at), axis=0) for rows in values[:derivatives]]
    k, s, h = _intervals(t, at)
    p0, v0, a0 = (rows[k] for rows in values)
    p1, v1, a1 = (rows[k + 1] for rows in values)
    h = h[:, None]
    v0, v1, a0, a1 = h * v0, h * v1, h * h * a0, h * h * a1     # in units of s
    s = s[:, None]
    s2 = s * s
    s3 = s2 * s
    out = [p0 + (p1 - p0) * (10 * s3 - 15 * s3 * s + 6 * s3 * s2)
           + v0 * (s - 6 * s3 + 8 * s3 * s - 3 * s3 * s2)
           + a0 * (0.5 * s2 - 1.5 * s3 + 1.5 * s3 * s - 0.5 * s3 * s2)
           + v1 * (-4 * s3 + 7 * s3 * s - 3 * s3 * s2)
           + a1 * (0.5 * s3 - s3 * s + 0.5 * s3 * s2)]
    if derivatives > 1:
        out.append(((p1 - p0) * (30 * s2 - 60 * s3 + 30 * s3 * s)
                    + v0 * (1 - 18 * s2 + 32 * s3 - 15 * s3 * s)
                    + a0 * (s - 4.5 * s2 + 6 * s3 - 2.5 * s3 * s)
                    + v1 * (-12 * s2 + 28 * s3 - 15 * s3 * s)
                    + a1 * (1.5 * s2 - 4 * s3 + 2.5 * s3 * s)) / h)
    if derivatives > 2:
        out.append(((p1 - p0) * (60 * s - 180 * s2 + 120 * s3)
                    + v0 * (-36 * s + 96 * s2 - 60 * s3)
                    + a0 * (1 - 9 * s + 18 * s2 - 10 * s3)
                    + v1 * (-24 * s + 84 * s2 - 60 * s3)
                    + a1 * (3 * s - 12 * s2 + 10 * s3)) / (h * h))
    return out


def _cubic_hermite(t, values, at):
    """Cubic Hermite interpolant of ``values`` (M, 8) at ``at``, finite-difference slopes."""
    slopes = np.gradient(values, t, axis=0)
    k, s, h = _intervals(t, at)
    s, h = s[:, None], h[:, None]
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * values[k] + (s3 - 2 * s2 + s) * h * slopes[k]
            + (-2 * s3 + 3 * s2) * values[k + 1] + (s3 - s2) * h * slopes[k + 1])


def resample(t, lengths, velocities, accelerations, tensions, rate):
    """
    Return the control-rate samples of a trajectory given at waypoints.

    Parameters
    ----------
    t : ndarray, shape (M,)
        Waypoint times [s], from 0, increasing, each on the grid k / rate.
    lengths, velocities, accelerations : ndarray, shape (M, 8)
        l [m], l_dot [m/s], l_ddot [m/s^2] at the waypoints.
    tensions : ndarray, shape (M, 8)
        Feedforward tensions [N] at the waypoints.
    rate : float
        Control rate [Hz].

    Returns
    -------
    t, lengths, velocities, accelerations, tensions : ndarrays, shapes (N,) and (N, 8)
        Samples at t_k = k / rate, k = 0 .. round(t[-1] rate); the waypoints are
        reproduced exactly.

    Raises
    ------
    WaypointError
        Times not from 0, not increasing, or off the control-rate grid; values
        that are not real numbers of shape (M, 8), or not finite.

    """
    t = real_array('waypoint times', t, error=WaypointError)
    rate = real('rate [Hz]', rate, error=WaypointError, low=0.0, low_open=True)
    grid = np.round(t * rate)
    if t.ndim != 1 or len(t) < 1 or grid[0] != 0.0 or np.any(np.diff(grid) < 1):
        raise WaypointError('waypoint times must start at 0 s and increase')
    m = len(t)
    lengths, velocities, accelerations, tensions = (
        real_array(name, value, shape=(m, 8), error=WaypointError)
        for name, value in (('lengths', lengths), ('velocities', velocities),
                            ('accelerations', accelerations), ('tensions', tensions)))
    if np.max(np.abs(t * rate - grid)) > 1e-3:      # 1 us at 1 kHz (Duration is ns)
        raise WaypointError('waypoint times must lie on the %g Hz grid (k / rate)' % rate)
    knots = grid / rate
    n = int(grid[-1]) + 1
    out_t = np.arange(n) / rate
    if len(knots) == n:       # one waypoint per sample: nothing to interpolate
        return (out_t, np.array(lengths, dtype=float), np.array(velocities, dtype=float),
                np.array(accelerations, dtype=float), np.array(tensions, dtype=float))
    lengths, velocities, accelerations, tensions = (
        np.asarray(a, dtype=float) for a in (lengths, velocities, accelerations, tensions))
    out = np.stack(evaluate(knots, lengths, velocities, accelerations, out_t, derivatives=3))
    force = (_cubic_hermite(knots, tensions, out_t) if len(knots) > 1
             else np.repeat(tensions, n, axis=0))
    on_grid = np.round(knots * rate).astype(int)
    # The waypoints themselves exactly (no rounding of the polynomial evaluation).
    out[0, on_grid], out[1, on_grid], out[2, on_grid] = lengths, velocities, accelerations
    force[on_grid] = tensions
    return out_t, out[0], out[1], out[2], force
