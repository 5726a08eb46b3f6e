# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Waypoints every 10 ms give the 1 kHz cable trajectory back (quintic Hermite).

Bounds, physically: lengths far below the encoder resolution (1.4 um), rates
and accelerations below what the PID sees as noise, feedforward tensions within
0.1 N; the waypoints exactly. On the circle of Eq. (65) and on point-to-point
moves, including one whose time law has jerk steps between waypoints.
"""

from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.planning import circle, goal_check, waypoints
from cdpr_kinematics.planning.cable_trajectory import sample_cable_trajectory
import numpy as np
import pytest

PARAMS = load_robot_params()
HOME = np.array([0.0, 0.0, 0.1, 0.0, 0.5 * np.pi])


def _trajectories():
    yield sample_cable_trajectory(circle.circle_trajectory(period=5.0), PARAMS)
    yield goal_check.plan_checked_move(HOME, goal_check.GoalRequest(
        pose=(0.1, 0.05, 0.12, 0.1, 1.4), duration=1.5), PARAMS)
    yield goal_check.plan_checked_move(HOME, goal_check.GoalRequest(   # limits: jerk steps
        pose=(0.03, -0.02, 0.12, 0.05, 0.5 * np.pi + 0.05)), PARAMS)


@pytest.mark.parametrize('trajectory', list(_trajectories()), ids=['circle', 'p2p', 'limits'])
def test_waypoints_give_the_control_rate_samples_back(trajectory):
    index = waypoints.waypoint_indices(len(trajectory.t))
    assert index[0] == 0 and index[-1] == len(trajectory.t) - 1
    assert np.all(np.diff(index) <= waypoints.DEFAULT_STRIDE)
    t, lengths, rates, accelerations, tensions = waypoints.resample(
        trajectory.t[index], trajectory.lengths[index], trajectory.velocities[index],
        trajectory.accelerations[index], trajectory.tensions[index], trajectory.rate)
    np.testing.assert_allclose(t, trajectory.t, atol=1e-12)
    np.testing.assert_array_equal(lengths[index], trajectory.lengths[index])
    assert np.abs(lengths - trajectory.lengths).max() < 1e-8            # m
    assert np.abs(rates - trajectory.velocities).max() < 1e-5           # m/s
    assert np.abs(accelerations - trajectory.accelerations).max() < 1e-2  # m/s^2
    assert np.abs(tensions - trajectory.tensions).max() < 0.1           # N


def test_every_sample_as_a_waypoint_is_returned_as_it_is():
    trajectory = next(_trajectories())
    out = waypoints.resample(trajectory.t, trajectory.lengths, trajectory.velocities,
                             trajectory.accelerations, trajectory.tensions, trajectory.rate)
    np.testing.assert_array_equal(out[1], trajectory.lengths)
    np.testing.assert_array_equal(out[4], trajectory.tensions)


@pytest.mark.parametrize('times, match', [
    ([0.01, 0.02], 'start at 0'), ([0.0, 0.02, 0.01], 'increase'),
    ([0.0, 0.0105], 'grid')])
def test_a_bad_time_base_is_refused(times, match):
    values = np.zeros((len(times), 8))
    with pytest.raises(waypoints.WaypointError, match=match):
        waypoints.resample(times, values, values, values, values, 1000.0)
