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
Waypoints every 10 ms give the 1 kHz cable trajectory back (quintic Hermite).

Bounds, physically: lengths far below the encoder resolution (1.4 um), rates
and accelerations below what the PID sees as noise, feedforward tensions within
0.1 N; the waypoints exactly. On the circle of Eq. (65) and on point-to-point
moves, including one whose time law has jerk steps between waypoints.
"""

from cdpr_kinematics.params import load_robot_params
from cdpr_planning import circle, goal_check, waypoints
from cdpr_planning.cable_trajectory import sample_cable_trajectory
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


def test_the_hermite_basis_is_scipys_quintic():
    from scipy.interpolate import BPoly
    rng = np.random.default_rng(11)
    t = np.cumsum(rng.uniform(0.005, 0.02, 12)) - 0.005
    t[0] = 0.0
    values = [rng.normal(size=(12, 8)) for _ in range(3)]
    at = np.linspace(0.0, t[-1], 777)
    ours = waypoints.evaluate(t, *values, at, derivatives=3)
    for j in range(8):
        poly = BPoly.from_derivatives(t, np.stack([v[:, j] for v in values], axis=1))
        for order in range(3):
            np.testing.assert_allclose(ours[order][:, j], poly(at, order), rtol=1e-9,
                                       atol=1e-9 * 10 ** (2 * order))
