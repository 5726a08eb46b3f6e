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
"""The warm-started forward kinematics against the closed form (Eq. 10-23)."""

import math

from cdpr_kinematics.fk_tracking import FkTracker
from cdpr_kinematics.forward_kinematics import forward_kinematics, NoRealSolutionError
from cdpr_kinematics.inverse_kinematics import cable_lengths
from cdpr_kinematics.params import load_robot_params
from cdpr_planning.cable_trajectory import sample_cable_trajectory
from cdpr_planning.circle import circle_trajectory
import numpy as np
import pytest

PARAMS = load_robot_params()


def _circle_poses():
    """Return the poses of the circle of Eq. (65) at 1 kHz, shape (N, 5)."""
    return np.asarray(sample_cable_trajectory(circle_trajectory(period=5.0), PARAMS).q)


def test_tracking_agrees_with_the_closed_form_along_the_circle_on_exact_lengths():
    poses = _circle_poses()
    lengths = cable_lengths(poses, PARAMS)                       # exact, Eq. (9)
    tracker = FkTracker(PARAMS)
    tracked = np.array([tracker.update(row)[0] for row in lengths])
    assert tracker.closed_form_calls == 1                    # only the first sample
    closed = np.array([forward_kinematics(row, PARAMS).pose for row in lengths[::25]])
    assert np.max(np.abs(tracked[::25] - closed)) < 1e-9
    assert np.max(np.abs(tracked - poses)) < 1e-9


def test_noisy_lengths_give_the_least_squares_pose_of_the_closed_form():
    poses = _circle_poses()[::10]
    rng = np.random.default_rng(1)
    lengths = cable_lengths(poses, PARAMS) + rng.normal(0.0, 5e-5, (len(poses), 8))
    tracker = FkTracker(PARAMS)
    for row in lengths:
        pose, rms = tracker.update(row)
        result = forward_kinematics(row, PARAMS)
        # Both stop on a step below 1e-6 of the same Gauss-Newton iteration.
        assert np.max(np.abs(pose - result.pose)) < 1e-8
        assert rms == pytest.approx(result.rms, rel=1e-6, abs=1e-12)


def test_a_jump_falls_back_to_the_closed_form_and_impossible_lengths_raise():
    tracker = FkTracker(PARAMS)
    first = np.array([0.3, 0.0, 0.1, 0.0, 0.5 * math.pi])
    tracker.update(cable_lengths(first, PARAMS))
    far = np.array([-0.3, 0.2, -0.1, 0.4, 1.2])
    pose, _ = tracker.update(cable_lengths(far, PARAMS))
    np.testing.assert_allclose(pose, far, atol=1e-9)
    assert tracker.closed_form_calls >= 1
    with pytest.raises(NoRealSolutionError):
        tracker.update(np.full(8, 0.01))
    tracker.reset()
    pose, _ = tracker.update(cable_lengths(first, PARAMS))
    np.testing.assert_allclose(pose, first, atol=1e-9)
    with pytest.raises(ValueError, match='max_iterations'):
        FkTracker(PARAMS, max_iterations=0)
