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
"""The test helpers shared by the packages' tests (cdpr_kinematics.testing)."""

from cdpr_kinematics.testing import POSE_BOX_HIGH, POSE_BOX_LOW, random_poses
import numpy as np
import pytest


def test_random_poses_fill_the_box_column_by_column():
    poses = random_poses(np.random.default_rng(3), 4000)
    assert poses.shape == (4000, 5)
    assert np.all(poses >= POSE_BOX_LOW) and np.all(poses < POSE_BOX_HIGH)
    # Uniform: every coordinate reaches both ends of its range.
    span = np.subtract(POSE_BOX_HIGH, POSE_BOX_LOW)
    np.testing.assert_array_less(poses.min(axis=0) - POSE_BOX_LOW, 0.01 * span)
    np.testing.assert_array_less(POSE_BOX_HIGH - poses.max(axis=0), 0.01 * span)
    # A seed gives the draws of five rng.uniform(low_k, high_k, n) in the order x..theta.
    rng = np.random.default_rng(3)
    expected = np.column_stack([rng.uniform(lo, hi, 4000)
                                for lo, hi in zip(POSE_BOX_LOW, POSE_BOX_HIGH)])
    np.testing.assert_array_equal(poses, expected)


def test_random_poses_take_a_narrower_box_and_reject_a_wrong_one():
    low, high = (-0.1, -0.1, -0.1, -0.2, 1.0), (0.1, 0.1, 0.0, 0.2, 2.0)
    poses = random_poses(np.random.default_rng(1), 500, low, high)
    assert np.all(poses >= low) and np.all(poses < high)
    with pytest.raises(ValueError, match='5 entries'):
        random_poses(np.random.default_rng(1), 5, low[:4], high)
