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
"""Tests of the geometry: attachment points (Eq. 1-3) and platform angles (Eq. 4-6)."""

import math

from cdpr_kinematics.geometry import (base_attachment_points,
                                      configuration_from_subplatform_angles, end_effector_angle,
                                      generalized_coordinates, ModelInputError,
                                      platform_attachment_points, platform_attachment_points_local,
                                      rotation_z, subplatform_angles, wrap_angle,
                                      yaw_from_quaternion)
from cdpr_kinematics.params import RobotParams
import numpy as np
import pytest

PARAMS = RobotParams()


def test_base_points_share_anchors_as_in_eq_1():
    a = base_attachment_points(PARAMS)
    np.testing.assert_array_equal(a[0, 2], a[2, 1])   # a13 = a32
    np.testing.assert_array_equal(a[1, 2], a[3, 1])   # a23 = a42
    np.testing.assert_array_equal(a[2, 2], a[0, 1])   # a33 = a12
    np.testing.assert_array_equal(a[3, 2], a[1, 1])   # a43 = a22
    assert np.all(a[:, 0, 2] == 0.5 * PARAMS.L_A3)
    # The corners span the base cuboid's top rectangle.
    np.testing.assert_allclose(np.ptp(a[:, 0, 0]), PARAMS.L_A1)
    np.testing.assert_allclose(np.ptp(a[:, 0, 1]), PARAMS.L_A2)


def test_parallel_pairs_form_parallelograms():
    """|A_i1 A_i2| = |B_i1 B_i2| and A_i1 A_i2 // B_i1 B_i2 (Section 2.1)."""
    a = base_attachment_points(PARAMS)
    b = platform_attachment_points_local(PARAMS)
    np.testing.assert_allclose(a[:, 0] - a[:, 1], b[:, 0] - b[:, 1], atol=1e-15)


def test_rotated_points_are_rigid_and_follow_their_subplatform():
    rng = np.random.default_rng(1)
    q = rng.uniform(-1.0, 1.0, size=(50, 5))
    b = platform_attachment_points(q, PARAMS)
    b0 = platform_attachment_points_local(PARAMS)
    assert b.shape == (50, 4, 3, 3)
    np.testing.assert_allclose(np.linalg.norm(b, axis=-1),
                               np.broadcast_to(np.linalg.norm(b0, axis=-1), (50, 4, 3)))
    theta1, theta2 = subplatform_angles(q[:, 3], q[:, 4])
    np.testing.assert_allclose(b[:, 0, 0], np.einsum('nij,j->ni', rotation_z(theta1), b0[0, 0]))
    np.testing.assert_allclose(b[:, 1, 0], np.einsum('nij,j->ni', rotation_z(theta2), b0[1, 0]))


def test_angles_round_trip_modulo_two_pi():
    rng = np.random.default_rng(2)
    psi = rng.uniform(-math.pi, math.pi, 1000)
    theta = rng.uniform(-math.pi + 1e-9, math.pi - 1e-9, 1000)
    theta1, theta2 = subplatform_angles(psi, theta)
    back_psi, back_theta = configuration_from_subplatform_angles(theta1 + 2 * math.pi,
                                                                 theta2 - 4 * math.pi)
    np.testing.assert_allclose(back_theta, theta, atol=1e-12)
    d_psi = np.angle(np.exp(1j * (back_psi - psi)))
    np.testing.assert_allclose(d_psi, 0.0, atol=1e-12)


def test_end_effector_angle_eq_6():
    # Home: theta1 = theta10, theta2 = theta20 gives phi0.
    psi0 = 0.5 * (PARAMS.theta10 + PARAMS.theta20)
    theta0 = PARAMS.theta20 - PARAMS.theta10
    assert end_effector_angle(psi0, theta0, PARAMS) == pytest.approx(PARAMS.phi0, abs=1e-15)
    # The gearbox amplifies the relative angle: d phi = eta d(theta2 - theta1) + d theta1.
    d = 1e-3
    gain = (end_effector_angle(psi0, theta0 + d, PARAMS)
            - end_effector_angle(psi0, theta0, PARAMS)) / d
    assert gain == pytest.approx(PARAMS.eta - 0.5)


def test_generalized_coordinates_eq_7():
    q = np.array([[0.1, 0.2, 0.3, 0.4, 0.5]])
    np.testing.assert_array_equal(generalized_coordinates(q),
                                  [[0.1, 0.2, 0.3, 0.0, 0.0, 0.4, 0.5]])


@pytest.mark.parametrize('bad', [np.zeros(4), np.zeros((3, 6)), [0.0, 0.0, np.nan, 0.0, 1.0],
                                 'pose'])
def test_bad_pose_is_rejected(bad):
    with pytest.raises(ModelInputError):
        platform_attachment_points(bad, PARAMS)


def test_yaw_from_quaternion_recovers_zyx_yaw_of_scipy_rotations():
    """Independent oracle: scipy's z-y-x Euler rotations, any scale and sign of q."""
    from scipy.spatial.transform import Rotation
    rng = np.random.default_rng(4)
    yaw = rng.uniform(-math.pi, math.pi, 200)
    pitch = rng.uniform(-1.4, 1.4, 200)
    roll = rng.uniform(-math.pi, math.pi, 200)
    q = Rotation.from_euler('ZYX', np.column_stack([yaw, pitch, roll])).as_quat()  # x, y, z, w
    got = wrap_angle(yaw_from_quaternion(*q.T) - yaw)
    np.testing.assert_allclose(got, 0.0, atol=1e-12)
    scaled = -2.5 * q
    np.testing.assert_allclose(wrap_angle(yaw_from_quaternion(*scaled.T) - yaw), 0.0,
                               atol=1e-12)
    # Broadcasting: one yaw quaternion per row against a scalar x = 0.
    half = 0.5 * yaw[:5]
    np.testing.assert_allclose(yaw_from_quaternion(0.0, 0.0, np.sin(half), np.cos(half)),
                               yaw[:5], atol=1e-12)


def test_yaw_from_quaternion_scalar_and_convention():
    """Scalars give a float; a half turn about z is -pi, as wrap_angle's [-pi, pi)."""
    got = yaw_from_quaternion(0.0, 0.0, math.sin(0.35), math.cos(0.35))
    assert isinstance(got, float)
    assert got == pytest.approx(0.7, abs=1e-15)
    assert yaw_from_quaternion(0.0, 0.0, 1.0, 0.0) == -math.pi
    assert yaw_from_quaternion(0, 0, 0, 1) == 0.0


@pytest.mark.parametrize('bad, word', [
    ((0.0, 0.0, 0.0, 0.0), 'norm'),
    ((0.0, float('nan'), 0.0, 1.0), 'quaternion y'),
    ((0.0, 0.0, 'z', 1.0), 'quaternion z'),
    ((np.zeros(3), 0.0, 0.0, np.ones(2)), 'broadcast'),
])
def test_yaw_from_quaternion_rejects_bad_input(bad, word):
    with pytest.raises(ModelInputError, match=word):
        yaw_from_quaternion(*bad)


def test_wrap_angle_convention_and_scalar_path_is_the_array_path():
    """[-pi, pi): +pi -> -pi; the float fast path equals the numpy path bit for bit."""
    pi = math.pi
    edges = [pi, -pi, 3 * pi, -3 * pi, 2 * pi, -2 * pi, 0.0, -0.0, 1e-300, -1e-300,
             np.nextafter(pi, 0.0), np.nextafter(-pi, 0.0), np.nextafter(pi, 4.0),
             np.nextafter(-pi, -4.0), 1e6, -1e6]
    rng = np.random.default_rng(7)
    angles = np.concatenate([edges, rng.uniform(-40.0, 40.0, 5000)])
    array = wrap_angle(angles)
    scalar = np.array([wrap_angle(float(a)) for a in angles])
    np.testing.assert_array_equal(scalar.view(np.int64), array.view(np.int64))
    assert all(type(wrap_angle(float(a))) is float for a in angles[:20])
    assert np.all(array >= -pi) and np.all(array < pi)
    assert wrap_angle(pi) == -pi and wrap_angle(-pi) == -pi and wrap_angle(3 * pi) == -pi
    # Same angle modulo 2 pi, within rounding of the reduction.
    turns = (angles - array) / (2.0 * pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-12)
    assert np.isnan(wrap_angle(float('nan'))) and np.isnan(wrap_angle(float('inf')))
    assert wrap_angle(np.zeros((2, 3))).shape == (2, 3)


def test_pair_map_of_eq_33_matches_names_and_lengths():
    """Each physical cable's length is its actuated cable's (pairs are parallelograms)."""
    from cdpr_kinematics.geometry import (
        ACTUATED_TO_PHYSICAL, JOINT_NAMES, PHYSICAL_CABLE_NAMES, PHYSICAL_TO_ACTUATED,
        STRANDS_PER_CABLE)
    from cdpr_kinematics.inverse_kinematics import cable_lengths
    assert PHYSICAL_TO_ACTUATED == (0, 0, 4, 1, 1, 5, 2, 2, 6, 3, 3, 7)
    assert STRANDS_PER_CABLE == (2, 2, 2, 2, 1, 1, 1, 1)
    for k, members in enumerate(ACTUATED_TO_PHYSICAL):
        for i, j in members:
            assert PHYSICAL_TO_ACTUATED[3 * i + j] == k
            # Eq. (8): cable_1 is the pair (cable_11, cable_12), cable_13 the single l_13.
            expected = 'cable_%d' % (i + 1) if len(members) == 2 else 'cable_%d3' % (i + 1)
            assert JOINT_NAMES[k] == expected
            assert PHYSICAL_CABLE_NAMES[3 * i + j] == 'cable_%d%d' % (i + 1, j + 1)
    assert sorted(PHYSICAL_TO_ACTUATED.count(k) for k in range(8)) == sorted(STRANDS_PER_CABLE)
    q = np.array([0.05, -0.03, 0.1, 0.2, 1.4])
    a = base_attachment_points(PARAMS).reshape(12, 3)
    b = platform_attachment_points(q, PARAMS).reshape(12, 3) + q[:3]
    physical = np.linalg.norm(b - a, axis=1)
    np.testing.assert_allclose(physical, cable_lengths(q, PARAMS)[list(PHYSICAL_TO_ACTUATED)],
                               rtol=0, atol=1e-12)
