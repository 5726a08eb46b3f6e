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
Properties of the model library's entry points: finite in, finite out or ModelInputError.

Finite input can overflow (a pose of 1e200 m, rates of 1e200 m/s): every entry
point then raises :class:`ModelInputError` (documented), never returns inf or
NaN; bad types raise ModelInputError too.
"""

from cdpr_kinematics import drive_train, dynamics, geometry, inverse_kinematics, jacobian
from cdpr_kinematics.forward_kinematics import forward_kinematics, NoRealSolutionError
from cdpr_kinematics.params import RobotParams
from cdpr_kinematics.tension_distribution import distribute_tensions
from cdpr_kinematics.validation import ModelInputError
from hypothesis import given, strategies as st
import numpy as np
from strategies import bad_vector, finite_floats

PARAMS = RobotParams()
#: Every finite size, with the awkward ones (overflow, denormals) often.
sizes = st.one_of(finite_floats, st.sampled_from([1e200, -1e200, 1e308, -1e308, 1e154, 5e-324]))
pose = st.lists(sizes, min_size=5, max_size=5)
vector8 = st.lists(sizes, min_size=8, max_size=8)


def _finite_or_refused(call):
    """Call; the result (arrays, tuples of arrays) must be finite, or ModelInputError."""
    try:
        out = call()
    except ModelInputError:
        return
    for value in (out if isinstance(out, tuple) else (out,)):
        assert np.all(np.isfinite(value)), value


@given(q=pose)
def test_pose_functions(q):
    for call in (inverse_kinematics.cable_lengths, inverse_kinematics.physical_cable_lengths,
                 inverse_kinematics.cable_unit_vectors, jacobian.jacobian,
                 jacobian.physical_cable_jacobian, geometry.platform_attachment_points,
                 dynamics.mass_matrix, dynamics.gravity_vector):
        _finite_or_refused(lambda: call(q, PARAMS))
    _finite_or_refused(lambda: geometry.generalized_coordinates(q))
    _finite_or_refused(lambda: geometry.end_effector_angle(q[3], q[4], PARAMS))


@given(q=pose, qd=pose, qdd=pose)
def test_rate_functions(q, qd, qdd):
    _finite_or_refused(lambda: inverse_kinematics.cable_velocities(q, qd, PARAMS))
    _finite_or_refused(lambda: inverse_kinematics.cable_accelerations(q, qd, qdd, PARAMS))
    _finite_or_refused(lambda: jacobian.jacobian_dot(q, qd, PARAMS))
    _finite_or_refused(lambda: dynamics.coriolis_vector(q, qd, PARAMS))
    _finite_or_refused(lambda: dynamics.dynamics_terms(q, qd, PARAMS))
    _finite_or_refused(lambda: dynamics.platform_wrench(q, qd, qdd, PARAMS))


@given(q=st.lists(pose, min_size=1, max_size=4))
def test_batches(q):
    _finite_or_refused(lambda: inverse_kinematics.cable_lengths(q, PARAMS))
    _finite_or_refused(lambda: jacobian.jacobian(q, PARAMS))
    _finite_or_refused(lambda: dynamics.mass_matrix(q, PARAMS))


@given(a=vector8, b=vector8, c=vector8)
def test_drive_train(a, b, c):
    _finite_or_refused(lambda: drive_train.motor_torques(a, b, c, PARAMS))
    _finite_or_refused(lambda: drive_train.cable_tensions_from_torques(a, b, c, PARAMS))
    _finite_or_refused(lambda: drive_train.friction_torques(a, PARAMS))
    _finite_or_refused(lambda: drive_train.motor_angles_from_cable_lengths(a, PARAMS))
    _finite_or_refused(lambda: drive_train.cable_lengths_from_motor_angles(a, PARAMS))


@given(wrench=st.lists(sizes, min_size=7, max_size=7), scale=sizes)
def test_tension_distribution(wrench, scale):
    jac = jacobian.jacobian([0.05, -0.02, 0.1, 0.1, 1.5], PARAMS)
    try:
        solution = distribute_tensions(jac * (scale or 1.0), wrench, PARAMS.f_min, PARAMS.f_max)
    except ModelInputError:
        return
    assert np.all(np.isfinite(solution.tensions))


@given(lengths=vector8)
def test_forward_kinematics(lengths):
    try:
        result = forward_kinematics(lengths, PARAMS)
    except (ModelInputError, NoRealSolutionError):
        return
    assert np.all(np.isfinite(result.pose)) and np.isfinite(result.phi)


@given(q=bad_vector(5))
def test_bad_poses_raise_model_input_error(q):
    for call in (inverse_kinematics.cable_lengths, jacobian.jacobian, dynamics.mass_matrix):
        try:
            call(q, PARAMS)
        except ModelInputError:
            continue
        raise AssertionError('%s accepted %r' % (call.__name__, q))


def test_the_issue_case_is_refused():
    try:
        inverse_kinematics.cable_lengths([1e200, 0, 0, 0, 1.5708], PARAMS)
    except ModelInputError as error:
        assert 'not finite' in str(error)
    else:
        raise AssertionError('1e200 m gave a result')
