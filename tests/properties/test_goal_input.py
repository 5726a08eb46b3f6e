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
Properties of the goal boundary: a bad field is only a GoalRejected with a Reason.

Any request (fields of every type) either plans a finite trajectory or is
rejected with :class:`GoalRejected` and a :class:`Reason`; a field that is not a
finite number always is rejected (NOT_FINITE or OUT_OF_RANGE), naming the field.
"""

import math

from cdpr_kinematics.params import load_robot_params
from cdpr_planning.goal_check import (check_request_numbers, GoalRejected, GoalRequest,
                                      plan_checked_move, Reason)
from cdpr_planning.limits import LimitsError, MotionLimits
from hypothesis import given, settings, strategies as st
import numpy as np
from strategies import bad_real, bad_vector, finite_floats

PARAMS = load_robot_params()
HOME = (0.0, 0.0, 0.1, 0.0, math.pi / 2)
FIELDS = ('duration', 'max_linear_velocity', 'max_angular_velocity',
          'max_linear_acceleration', 'max_angular_acceleration')
TYPE_REASONS = (Reason.NOT_FINITE, Reason.OUT_OF_RANGE)

#: A pose near the home pose (most plan; some leave the workspace).
near_pose = st.tuples(*[st.floats(-0.3, 0.3)] * 3, st.floats(-0.5, 0.5), st.floats(1.0, 2.1))
small_limit = st.one_of(st.just(0.0), st.floats(0.2, 5.0))


@given(field=st.sampled_from(FIELDS), value=bad_real())
def test_a_bad_scalar_is_rejected_naming_it(field, value):
    request = GoalRequest(pose=HOME, **{field: value})
    try:
        plan_checked_move(HOME, request, PARAMS)
    except GoalRejected as rejection:
        assert rejection.reason in TYPE_REASONS
        assert field in rejection.message
    else:
        raise AssertionError('%s = %r was accepted' % (field, value))


@given(pose=bad_vector(5))
def test_a_bad_goal_pose_is_rejected(pose):
    try:
        plan_checked_move(HOME, GoalRequest(pose=pose), PARAMS)
    except GoalRejected as rejection:
        assert rejection.reason in TYPE_REASONS and 'pose' in rejection.message
    else:
        raise AssertionError('pose %r was accepted' % (pose,))


@given(current=bad_vector(5))
def test_a_bad_current_pose_is_not_finite(current):
    try:
        plan_checked_move(current, GoalRequest(pose=HOME), PARAMS)
    except GoalRejected as rejection:
        assert rejection.reason is Reason.NOT_FINITE and 'current pose' in rejection.message
    else:
        raise AssertionError('current pose %r was accepted' % (current,))


@given(pose=st.tuples(*[st.one_of(finite_floats, bad_real())] * 5),
       scalars=st.tuples(*[st.one_of(finite_floats, bad_real())] * 5))
def test_only_goal_rejected_escapes_the_number_check(pose, scalars):
    try:
        check_request_numbers(GoalRequest(pose, *scalars), PARAMS)
    except GoalRejected as rejection:
        assert isinstance(rejection.reason, Reason) and rejection.reason != Reason.NONE


@settings(max_examples=8)      # each plan samples and checks a whole motion
@given(pose=near_pose, duration=st.one_of(st.just(0.0), st.floats(0.05, 1.0)),
       limits=st.tuples(*[small_limit] * 4))
def test_an_accepted_goal_plans_a_finite_trajectory(pose, duration, limits):
    try:
        trajectory = plan_checked_move(HOME, GoalRequest(pose, duration, *limits), PARAMS,
                                       rate=100.0)
    except GoalRejected as rejection:
        assert isinstance(rejection.reason, Reason) and rejection.reason != Reason.NONE
        return
    for values in (trajectory.q, trajectory.qd, trajectory.qdd, trajectory.lengths):
        assert np.all(np.isfinite(values))
    np.testing.assert_allclose(trajectory.q[-1], pose, atol=1e-9)


@given(value=bad_real(), which=st.sampled_from(('linear_velocity', 'angular_acceleration')))
def test_limits_raise_limits_error_only(value, which):
    for call in (lambda: MotionLimits(**{which: value}),
                 lambda: MotionLimits().with_overrides(**{which: value})):
        try:
            call()
        except LimitsError as error:
            assert which in str(error)
        else:
            raise AssertionError('%s = %r was accepted' % (which, value))
