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
"""Tests of the pose trajectories: circle (Eq. 65) and point-to-point moves."""

import math

from cdpr_planning.circle import circle_trajectory
from cdpr_planning.limits import LimitsError, MotionLimits
from cdpr_planning.point_to_point import min_move_duration, point_to_point
from cdpr_planning.pose_trajectory import HoldTrajectory, TrajectoryError
import numpy as np
import pytest


def _finite_difference_check(trajectory, times, h=1e-5):
    q_p, qd_p, _ = trajectory.evaluate(times + h)
    q_m, qd_m, _ = trajectory.evaluate(times - h)
    _, qd, qdd = trajectory.evaluate(times)
    np.testing.assert_allclose(qd, (q_p - q_m) / (2 * h), rtol=1e-5, atol=1e-7)
    np.testing.assert_allclose(qdd, (qd_p - qd_m) / (2 * h), rtol=1e-4, atol=1e-5)


def test_circle_matches_eq65_pointwise():
    traj = circle_trajectory()
    assert traj.duration == 5.0
    t = np.random.default_rng(2).uniform(0.0, 5.0, 40)
    q, _, _ = traj.evaluate(t)
    tau = t / 5.0
    s = 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5
    np.testing.assert_allclose(q[:, 0], 0.3 * np.cos(2 * np.pi * s), atol=1e-12)
    np.testing.assert_allclose(q[:, 1], 0.3 * np.sin(2 * np.pi * s), atol=1e-12)
    np.testing.assert_allclose(q[:, 2], 0.1)
    np.testing.assert_allclose(q[:, 3], np.radians(10) * np.sin(2 * np.pi * s), atol=1e-12)
    np.testing.assert_allclose(q[:, 4], np.radians(90 + 30 * np.sin(2 * np.pi * s)),
                               atol=1e-12)


def test_circle_is_closed_and_at_rest_at_both_ends():
    traj = circle_trajectory()
    q, qd, qdd = traj.evaluate(np.array([0.0, 5.0]))
    np.testing.assert_allclose(q[0], [0.3, 0.0, 0.1, 0.0, math.pi / 2], atol=1e-12)
    np.testing.assert_allclose(q[1], q[0], atol=1e-12)
    np.testing.assert_allclose(qd, 0.0, atol=1e-12)
    np.testing.assert_allclose(qdd, 0.0, atol=1e-12)


def test_circle_rates_are_derivatives_of_the_pose():
    t = np.random.default_rng(3).uniform(0.01, 4.99, 30)
    _finite_difference_check(circle_trajectory(), t)


def test_circle_peak_speed_is_path_length_times_quintic_peak():
    # Path length 2 pi r, peak ds/dt = 15/8 / T: v_max = 2 pi 0.3 * 15 / 40.
    _, qd, _ = circle_trajectory().evaluate(np.linspace(0.0, 5.0, 5001))
    speed = np.linalg.norm(qd[:, :3], axis=1)
    assert speed.max() == pytest.approx(2 * np.pi * 0.3 * 15.0 / 8.0 / 5.0, rel=1e-6)


def test_point_to_point_reaches_goal_at_rest_and_respects_limits():
    rng = np.random.default_rng(4)
    limits = MotionLimits(linear_velocity=0.2, angular_velocity=0.5, linear_acceleration=0.5,
                          angular_acceleration=2.0)
    for _ in range(5):
        start = np.r_[rng.uniform(-0.2, 0.2, 3), rng.uniform(-0.3, 0.3), rng.uniform(1.2, 2.0)]
        goal = np.r_[rng.uniform(-0.2, 0.2, 3), rng.uniform(-0.3, 0.3), rng.uniform(1.2, 2.0)]
        traj = point_to_point(start, goal, limits)
        t = np.linspace(0.0, traj.duration, 20001)
        q, qd, qdd = traj.evaluate(t)
        np.testing.assert_allclose(q[0], start)
        np.testing.assert_allclose(q[-1], goal, atol=1e-12)
        np.testing.assert_allclose(qd[[0, -1]], 0.0, atol=1e-12)
        ratios = [np.linalg.norm(qd[:, :3], axis=1).max() / limits.linear_velocity,
                  np.abs(qd[:, 3:]).max() / limits.angular_velocity,
                  np.linalg.norm(qdd[:, :3], axis=1).max() / limits.linear_acceleration,
                  np.abs(qdd[:, 3:]).max() / limits.angular_acceleration]
        assert max(ratios) <= 1.0 + 1e-6
        # Minimum time: one limit is reached.
        assert max(ratios) == pytest.approx(1.0, rel=1e-4)
        _finite_difference_check(traj, rng.uniform(0.01, traj.duration - 0.01, 10))


def test_point_to_point_duration_is_max_of_requested_and_minimum():
    start = np.array([0.0, 0.0, 0.1, 0.0, 1.5])
    goal = np.array([0.2, 0.0, 0.1, 0.0, 1.5])
    t_min = min_move_duration(start, goal, MotionLimits())
    assert point_to_point(start, goal, duration=0.0).duration == pytest.approx(t_min)
    assert point_to_point(start, goal, duration=t_min / 2).duration == pytest.approx(t_min)
    assert point_to_point(start, goal, duration=3 * t_min).duration == pytest.approx(3 * t_min)


def test_point_to_point_rejects_bad_input():
    start = np.array([0.0, 0.0, 0.1, 0.0, 1.5])
    with pytest.raises(TrajectoryError):
        point_to_point(start, [0.0, np.nan, 0.1, 0.0, 1.5])
    with pytest.raises(TrajectoryError):
        point_to_point(start, [0.0, 0.1, 0.1])
    with pytest.raises(TrajectoryError):
        point_to_point(start, start, duration=-1.0)
    with pytest.raises(TrajectoryError):
        point_to_point(start, start, duration=math.inf)


def test_motion_limits_overrides_only_lower_the_limits():
    base = MotionLimits()
    slower = base.with_overrides(linear_velocity=0.1, angular_acceleration=1e6)
    assert slower.linear_velocity == 0.1
    assert slower.angular_acceleration == base.angular_acceleration
    assert slower.angular_velocity == base.angular_velocity
    with pytest.raises(LimitsError):
        base.with_overrides(linear_velocity=-1.0)
    with pytest.raises(LimitsError):
        MotionLimits(linear_velocity=0.0)


def test_hold_trajectory_is_constant():
    pose = [0.1, 0.0, 0.1, 0.0, 1.5]
    q, qd, qdd = HoldTrajectory(pose, 1.0).evaluate(np.linspace(-1, 2, 7))
    np.testing.assert_allclose(q, np.tile(pose, (7, 1)))
    assert not qd.any() and not qdd.any()
