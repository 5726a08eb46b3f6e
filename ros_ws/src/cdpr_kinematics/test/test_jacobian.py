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
"""Tests of the Jacobian (Eq. 24-32) against finite differences of the kinematics."""

from cdpr_kinematics.geometry import (
    base_attachment_points, platform_attachment_points, SUBPLATFORM_OF_CABLE)
from cdpr_kinematics.inverse_kinematics import cable_lengths
from cdpr_kinematics.jacobian import (
    jacobian, jacobian_dot, physical_cable_jacobian, pose_jacobian)
from cdpr_kinematics.params import RobotParams
from cdpr_kinematics.testing import random_poses
import numpy as np
import pytest

PARAMS = RobotParams()


def test_jacobian_matches_finite_differences_of_ik():
    rng = np.random.default_rng(7)
    h = 1e-6
    for q in random_poses(rng, 30):
        fd = np.column_stack([(cable_lengths(q + h * e, PARAMS) - cable_lengths(q - h * e, PARAMS))
                              / (2 * h) for e in np.eye(5)])
        np.testing.assert_allclose(pose_jacobian(q, PARAMS), fd, atol=1e-9)


def _rotated_lengths(q, axis, angle):
    """Physical lengths after rotating the whole platform about x or y by ``angle``."""
    c, s = np.cos(angle), np.sin(angle)
    rot = {0: np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
           1: np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])}[axis]
    b = platform_attachment_points(q, PARAMS) @ rot.T
    return np.linalg.norm(base_attachment_points(PARAMS) - b - q[:3], axis=-1).reshape(12)


def test_tilt_columns_match_finite_differences_of_a_rigid_rotation():
    """Columns w_x, w_y (kept for the moment balance) of J12 and of J (pairs: mean)."""
    rng = np.random.default_rng(8)
    h = 1e-6
    for q in random_poses(rng, 10):
        j12 = physical_cable_jacobian(q, PARAMS)
        for axis in (0, 1):
            fd = (_rotated_lengths(q, axis, h) - _rotated_lengths(q, axis, -h)) / (2 * h)
            np.testing.assert_allclose(j12[:, 3 + axis], fd, atol=1e-9)
        j = jacobian(q, PARAMS)
        rows = j12.reshape(4, 3, 7)
        np.testing.assert_allclose(j[:4], 0.5 * (rows[:, 0] + rows[:, 1]), atol=1e-15)
        np.testing.assert_allclose(j[4:], rows[:, 2], atol=1e-15)


def test_theta_column_follows_the_subplatform():
    """Eq. (32): last column is -sigma (b x s).z with sigma = -1/2 (sub 1), +1/2 (sub 2)."""
    q = np.array([0.1, -0.1, 0.0, 0.2, 1.3])
    j = jacobian(q, PARAMS)
    sigma = np.where(np.array(SUBPLATFORM_OF_CABLE) == 0, -0.5, 0.5)
    np.testing.assert_allclose(j[:, 6], sigma * j[:, 5], atol=1e-15)


def test_jacobian_dot_matches_finite_differences():
    rng = np.random.default_rng(9)
    h = 1e-6
    q = random_poses(rng, 20)
    qd = rng.normal(0.0, 0.5, (20, 5))
    fd = (jacobian(q + h * qd, PARAMS) - jacobian(q - h * qd, PARAMS)) / (2 * h)
    np.testing.assert_allclose(jacobian_dot(q, qd, PARAMS), fd, atol=1e-8)


def test_single_pose_fast_path_equals_batch():
    rng = np.random.default_rng(10)
    q = random_poses(rng, 5)
    batch = jacobian(q, PARAMS)
    for k in range(5):
        np.testing.assert_allclose(jacobian(q[k], PARAMS), batch[k], atol=1e-15)


def test_transpose_has_rank_7_inside_the_workspace():
    rng = np.random.default_rng(11)
    sv = np.linalg.svd(jacobian(random_poses(rng, 200), PARAMS), compute_uv=False)
    assert np.all(sv[:, -1] / sv[:, 0] > 1e-6)


def test_bad_input_is_rejected():
    with pytest.raises(ValueError):
        jacobian(np.array([0.0, 0.0, np.nan, 0.0, 1.0]), PARAMS)
    with pytest.raises(ValueError):
        jacobian_dot(np.zeros(5), np.zeros(7), PARAMS)
