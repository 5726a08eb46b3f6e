# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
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
polynomial that matches l, l_dot and l_ddot at both ends (``scipy.interpolate.
BPoly.from_derivatives``). For the smooth motions of the planner that is exact
far below the encoder resolution (the tests bound it); the feedforward tensions,
a smooth function of the motion, are interpolated by cubic Hermite on their
values and finite-difference slopes.

Shapes: N samples, M waypoints, 8 cables; SI units (s, m, m/s, m/s^2, N).
"""

import numpy as np
from scipy.interpolate import BPoly, CubicHermiteSpline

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

    """
    n, stride = int(n), int(stride)
    if n < 1 or stride < 1:
        raise WaypointError('need n >= 1 samples and stride >= 1, got %r, %r' % (n, stride))
    index = np.arange(0, n, stride)
    if index[-1] != n - 1:
        index = np.append(index, n - 1)
    return index


def evaluate(t, lengths, velocities, accelerations, at, derivatives=1):
    """
    Evaluate the quintic Hermite interpolant of waypoints (and its derivatives).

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
    lengths, velocities, accelerations = (np.asarray(a, dtype=float)
                                          for a in (lengths, velocities, accelerations))
    out = [np.empty((len(at), lengths.shape[1])) for _ in range(derivatives)]
    if len(t) == 1:
        for order, rows in enumerate((lengths, velocities, accelerations)[:derivatives]):
            out[order][:] = rows[0]
        return out
    for j in range(lengths.shape[1]):
        poly = BPoly.from_derivatives(       # quintic Hermite: l, l_dot, l_ddot at both ends
            t, np.stack([lengths[:, j], velocities[:, j], accelerations[:, j]], axis=1))
        for order in range(derivatives):
            out[order][:, j] = poly(at, order)
    return out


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
        Times not from 0, not increasing, or off the control-rate grid.

    """
    t = np.asarray(t, dtype=float)
    rate = float(rate)
    grid = np.round(t * rate)
    if t.ndim != 1 or len(t) < 1 or grid[0] != 0.0 or np.any(np.diff(grid) < 1):
        raise WaypointError('waypoint times must start at 0 s and increase')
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
    slopes = np.gradient(tensions, knots, axis=0) if len(knots) > 1 else np.zeros_like(tensions)
    force = (CubicHermiteSpline(knots, tensions, slopes, axis=0)(out_t) if len(knots) > 1
             else np.repeat(tensions, n, axis=0))
    on_grid = np.round(knots * rate).astype(int)
    # The waypoints themselves exactly (no rounding of the polynomial evaluation).
    out[0, on_grid], out[1, on_grid], out[2, on_grid] = lengths, velocities, accelerations
    force[on_grid] = tensions
    return out_t, out[0], out[1], out[2], force
