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
"""Tests of the inverse kinematics (Eq. 9) at position, velocity and acceleration level."""

from cdpr_kinematics.geometry import (
    base_attachment_points, generalized_coordinates, ModelInputError,
    platform_attachment_points_local, rotation_z)
from cdpr_kinematics.inverse_kinematics import (
    cable_accelerations, cable_lengths, cable_unit_vectors, cable_velocities,
    physical_cable_lengths)
from cdpr_kinematics.jacobian import jacobian, jacobian_dot
from cdpr_kinematics.params import RobotParams
from cdpr_kinematics.testing import random_poses
import numpy as np
import pytest

PARAMS = RobotParams()


def independent_lengths(q):
    """Eq. (9) written out with rotation matrices, one pose at a time."""
    a = base_attachment_points(PARAMS)
    b0 = platform_attachment_points_local(PARAMS)
    theta1, theta2 = q[3] - q[4] / 2, q[3] + q[4] / 2
    out = np.empty((4, 3))
    for i in range(4):
        rot = rotation_z(theta1 if i in (0, 2) else theta2)
        for j in range(3):
            out[i, j] = np.linalg.norm(a[i, j] - rot @ b0[i, j] - q[:3])
    return out


def test_lengths_match_an_independent_evaluation_of_eq_9():
    rng = np.random.default_rng(3)
    q = random_poses(rng, 200)
    physical = physical_cable_lengths(q, PARAMS)
    for k in range(0, 200, 20):
        np.testing.assert_allclose(physical[k], independent_lengths(q[k]), rtol=0, atol=1e-14)
    actuated = cable_lengths(q, PARAMS)
    # Order l1, l2, l3, l4, l13, l23, l33, l43 and l_i1 = l_i2 (parallel pairs).
    np.testing.assert_allclose(actuated[:, :4], physical[:, :, 0], atol=1e-14)
    np.testing.assert_allclose(actuated[:, :4], physical[:, :, 1], atol=1e-14)
    np.testing.assert_allclose(actuated[:, 4:], physical[:, :, 2], atol=1e-14)


def test_single_and_batched_paths_agree_for_any_batch_shape():
    rng = np.random.default_rng(4)
    q = random_poses(rng, 24).reshape(2, 3, 4, 5)
    batch = cable_lengths(q, PARAMS)
    assert batch.shape == (2, 3, 4, 8)
    for index in np.ndindex(2, 3, 4):
        np.testing.assert_allclose(cable_lengths(q[index], PARAMS), batch[index], atol=1e-15)


def test_velocities_and_accelerations_are_time_derivatives():
    rng = np.random.default_rng(5)
    q0 = random_poses(rng, 20)
    qd = rng.normal(0.0, 0.3, (20, 5))
    qdd = rng.normal(0.0, 1.0, (20, 5))
    h = 1e-5

    def pose(t):
        return q0 + qd * t + 0.5 * qdd * t * t

    fd_vel = (cable_lengths(pose(h), PARAMS) - cable_lengths(pose(-h), PARAMS)) / (2 * h)
    np.testing.assert_allclose(cable_velocities(q0, qd, PARAMS), fd_vel, atol=1e-8)
    fd_acc = (cable_velocities(pose(h), qd + qdd * h, PARAMS)
              - cable_velocities(pose(-h), qd - qdd * h, PARAMS)) / (2 * h)
    acc = cable_accelerations(q0, qd, qdd, PARAMS)
    np.testing.assert_allclose(acc, fd_acc, atol=1e-7)
    # l_ddot = J X_ddot + J_dot X_dot.
    xd, xdd = generalized_coordinates(qd), generalized_coordinates(qdd)
    via_j = (np.einsum('nij,nj->ni', jacobian(q0, PARAMS), xdd)
             + np.einsum('nij,nj->ni', jacobian_dot(q0, qd, PARAMS), xd))
    np.testing.assert_allclose(acc, via_j, atol=1e-12)


def test_unit_vectors_point_up_to_the_base():
    rng = np.random.default_rng(6)
    s = cable_unit_vectors(random_poses(rng, 100), PARAMS)
    np.testing.assert_allclose(np.linalg.norm(s, axis=-1), 1.0, atol=1e-15)
    assert np.all(s[..., 2] > 0.0)          # suspended: every cable pulls upwards


def test_whole_trajectory_in_one_call():
    t = np.linspace(0.0, 5.0, 5001)
    q = np.zeros((t.size, 5))
    q[:, 0] = 0.3 * np.cos(2 * np.pi * t / 5)
    q[:, 1] = 0.3 * np.sin(2 * np.pi * t / 5)
    q[:, 2] = 0.1
    q[:, 4] = np.pi / 2
    lengths = cable_lengths(q, PARAMS)
    assert lengths.shape == (5001, 8) and np.all(np.isfinite(lengths))


@pytest.mark.parametrize('bad', [np.zeros(3), np.full(5, np.inf), np.zeros((2, 4))])
def test_bad_input_is_rejected(bad):
    with pytest.raises(ModelInputError):
        cable_lengths(bad, PARAMS)
    with pytest.raises(ModelInputError):
        cable_velocities(np.zeros(5), bad, PARAMS)
