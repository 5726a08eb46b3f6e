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
"""Tests of the goal validation before motion (typed rejections)."""

import dataclasses
import pathlib
import re

from cdpr_kinematics.geometry import end_effector_angle
from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.workspace import feasible_theta_intervals, is_feasible
from cdpr_planning.cable_trajectory import sample_cable_trajectory
from cdpr_planning.circle import circle_trajectory
from cdpr_planning.goal_check import (angle_hint, check_cable_trajectory, check_start,
                                      GoalRejected, GoalRequest, plan_checked_move, Reason)
from cdpr_planning.limits import MotionLimits
from cdpr_planning.point_to_point import point_to_point
import numpy as np
import pytest

PARAMS = load_robot_params()
HOME = np.array([0.0, 0.0, 0.1, 0.0, np.pi / 2])
GOAL_STATUS = pathlib.Path(__file__).resolve().parents[2] / 'cdpr_msgs' / 'msg' / 'GoalStatus.msg'


def test_reason_codes_mirror_the_goal_status_message():
    constants = dict(re.findall(r'^uint8 REASON_(\w+)=(\d+)', GOAL_STATUS.read_text(), re.M))
    assert {name: int(value) for name, value in constants.items()} == {
        reason.name: int(reason) for reason in Reason}


def test_reachable_goal_is_planned_and_ends_at_the_goal():
    goal = (0.1, 0.05, 0.12, 0.1, 1.4)
    traj = plan_checked_move(HOME, GoalRequest(pose=goal, duration=1.5), PARAMS)
    np.testing.assert_allclose(traj.q[-1], goal, atol=1e-12)
    assert traj.duration == pytest.approx(1.5)


@pytest.mark.parametrize('request_, reason', [
    (GoalRequest(pose=(0.0, float('nan'), 0.1, 0.0, 1.5)), Reason.NOT_FINITE),
    (GoalRequest(pose=(0.0, 0.0, 0.1, 0.0, 1.5), duration=float('inf')), Reason.NOT_FINITE),
    (GoalRequest(pose=(0.0, 0.0, 0.1, 0.0, 1.5), duration=-1.0), Reason.OUT_OF_RANGE),
    (GoalRequest(pose=(0.0, 0.0, 0.1, 0.0, 1.5), max_linear_velocity=-0.1),
     Reason.OUT_OF_RANGE),
    (GoalRequest(pose=(0.0, 0.0, 0.1, 0.0, 3.1)), Reason.OUT_OF_RANGE),      # theta > max
    (GoalRequest(pose=(0.0, 0.0, 0.1, 4.0, 1.5)), Reason.OUT_OF_RANGE),      # psi > pi
    (GoalRequest(pose=(0.0, 0.0, 0.1)), Reason.OUT_OF_RANGE),                # wrong shape
    (GoalRequest(pose=(0.9, 0.0, 0.1, 0.0, 1.5)), Reason.OUTSIDE_WORKSPACE),  # outside base
    (GoalRequest(pose=(0.58, 0.58, -0.35, 0.0, 1.5)), Reason.OUTSIDE_WORKSPACE),
])
def test_bad_goals_are_rejected_with_their_reason(request_, reason):
    with pytest.raises(GoalRejected) as info:
        plan_checked_move(HOME, request_, PARAMS)
    assert info.value.reason is reason
    assert isinstance(info.value, ValueError) and info.value.message


def test_cable_length_limits_are_checked():
    short = PARAMS.replace(l_max=np.full(8, 0.9))
    with pytest.raises(GoalRejected) as info:
        plan_checked_move(HOME, GoalRequest(pose=(0.2, 0.0, 0.1, 0.0, 1.5)), short)
    assert info.value.reason is Reason.CABLE_LIMITS and info.value.time is not None


def test_infeasible_tensions_along_a_path_are_rejected():
    traj = sample_cable_trajectory(point_to_point(HOME, HOME + [0.05, 0, 0, 0, 0]), PARAMS)
    feasible = traj.tension_feasible.copy()
    feasible[100] = False
    broken = dataclasses.replace(traj, tension_feasible=feasible)
    with pytest.raises(GoalRejected) as info:
        check_cable_trajectory(broken, PARAMS)
    assert info.value.reason is Reason.TENSION_LIMITS
    assert info.value.time == pytest.approx(0.1)


def test_paper_circle_passes_the_checks():
    check_cable_trajectory(sample_cable_trajectory(circle_trajectory(), PARAMS), PARAMS)


def test_goal_limits_slow_the_move_down():
    request = GoalRequest(pose=(0.2, 0.0, 0.1, 0.0, np.pi / 2), max_linear_velocity=0.05)
    slow = plan_checked_move(HOME, request, PARAMS, base_limits=MotionLimits())
    assert np.linalg.norm(slow.qd[:, :3], axis=1).max() <= 0.05 * (1 + 1e-6)


def test_trajectory_must_start_at_the_current_pose():
    traj = point_to_point(HOME, HOME + [0.1, 0, 0, 0, 0])
    check_start(traj, HOME)
    with pytest.raises(GoalRejected) as info:
        check_start(traj, HOME + [0.01, 0, 0, 0, 0])
    assert info.value.reason is Reason.OUT_OF_RANGE


_OK_POSE = (0.05, 0.0, 0.1, 0.0, 1.5)


@pytest.mark.parametrize('field', ['duration', 'max_linear_velocity', 'max_angular_velocity',
                                   'max_linear_acceleration', 'max_angular_acceleration'])
@pytest.mark.parametrize('value', ['abc', [1.0], None, {}, True, '1.0', object()])
def test_a_scalar_that_is_not_a_number_is_out_of_range_naming_the_field(field, value):
    request = GoalRequest(pose=_OK_POSE, **{field: value})
    with pytest.raises(GoalRejected) as exc:
        plan_checked_move(HOME, request, PARAMS)
    assert exc.value.reason is Reason.OUT_OF_RANGE
    assert field in exc.value.message


@pytest.mark.parametrize('pose', ['abc', None, {}, [1.0], (0.0, 0.0, 0.1, 0.0, True),
                                  (0.0, 0.0, 0.1, 0.0, '1.5'), [[0.0], [0.0], 0.1, 0.0, 1.5]])
def test_a_goal_pose_that_is_not_five_numbers_is_out_of_range(pose):
    with pytest.raises(GoalRejected) as exc:
        plan_checked_move(HOME, GoalRequest(pose=pose), PARAMS)
    assert exc.value.reason is Reason.OUT_OF_RANGE and 'pose' in exc.value.message


@pytest.mark.parametrize('current', ['abc', None, {}, [1.0], (0.0, 0.0, 0.1, 0.0, '1.57'),
                                     (0.0, 0.0, 0.1, 0.0, float('nan'))])
def test_an_unusable_current_pose_is_not_finite(current):
    with pytest.raises(GoalRejected) as exc:
        plan_checked_move(current, GoalRequest(pose=_OK_POSE), PARAMS)
    assert exc.value.reason is Reason.NOT_FINITE and 'current pose' in exc.value.message
    trajectory = circle_trajectory()
    with pytest.raises(GoalRejected) as exc:
        check_start(trajectory, current)
    assert exc.value.reason is Reason.NOT_FINITE


def test_a_request_of_another_type_is_rejected():
    with pytest.raises(GoalRejected) as exc:
        plan_checked_move(HOME, {'pose': _OK_POSE}, PARAMS)
    assert exc.value.reason is Reason.OUT_OF_RANGE


@pytest.mark.parametrize('value', ['abc', None, [0.5], True, float('nan'), -1.0])
def test_limits_refuse_what_is_not_a_finite_positive_number(value):
    from cdpr_planning.limits import LimitsError
    with pytest.raises(LimitsError, match='linear_velocity'):
        MotionLimits(linear_velocity=value)
    with pytest.raises(LimitsError, match='angular_velocity'):
        MotionLimits().with_overrides(angular_velocity=value)


@pytest.mark.parametrize('call', [
    lambda: point_to_point(HOME, _OK_POSE, duration='abc'),
    lambda: point_to_point(HOME, _OK_POSE, duration=True),
    lambda: point_to_point(HOME, ['a'] * 5),
    lambda: point_to_point(HOME, _OK_POSE, limits={'linear_velocity': 1.0}),
    lambda: circle_trajectory(period='5'),
    lambda: circle_trajectory(radius=None),
    lambda: circle_trajectory().evaluate('abc'),
])
def test_planning_entry_points_raise_trajectory_error_for_bad_types(call):
    from cdpr_planning.pose_trajectory import TrajectoryError
    with pytest.raises(TrajectoryError):
        call()


def test_time_laws_and_waypoints_raise_their_errors_for_bad_types():
    from cdpr_planning import time_laws, waypoints
    for call in (lambda: time_laws.quintic('abc'), lambda: time_laws.quintic([None]),
                 lambda: time_laws.quintic_in_time(0.5, '1'),
                 lambda: time_laws.quintic_in_time(0.5, True),
                 lambda: time_laws.quintic_min_duration(1.0, None, 1.0)):
        with pytest.raises(time_laws.TimeLawError):
            call()
    for call in (lambda: waypoints.waypoint_indices('10'),
                 lambda: waypoints.waypoint_indices(10.5),
                 lambda: waypoints.waypoint_indices(10, True),
                 lambda: waypoints.resample([0.0, 0.01], 'abc', 0, 0, 0, 1000.0),
                 lambda: waypoints.resample([0.0, 0.01], *([np.zeros((2, 8))] * 4), 'abc')):
        with pytest.raises(waypoints.WaypointError):
            call()


def _interval_hint(message):
    """Return the (theta_lo, theta_hi) pairs [rad] named by a rejection message."""
    pairs = re.findall(r'theta in \[([-\d.]+), ([-\d.]+)\] rad\)', message)
    return [(float(a), float(b)) for a, b in pairs]


def test_theta_out_of_range_names_the_phi_interval_feasible_at_the_position():
    with pytest.raises(GoalRejected) as info:
        plan_checked_move(HOME, GoalRequest(pose=(0.1, 0.05, 0.1, 0.0, 3.1)), PARAMS)
    assert info.value.reason == Reason.OUT_OF_RANGE
    message = info.value.message
    assert 'feasible at rest' in message and 'phi in [' in message
    intervals = _interval_hint(message)
    assert intervals
    # A goal inside a named interval works (at the goal, at rest).
    lo, hi = intervals[-1]
    theta = 0.5 * (lo + hi)
    assert PARAMS.theta_min - 1e-4 <= lo < hi <= PARAMS.theta_max + 1e-4   # 4 decimals
    goal = (0.1, 0.05, 0.1, 0.0, theta)
    assert is_feasible(goal, None, PARAMS, clearance=PARAMS.cable_diameter).feasible


def _partly_feasible_goal():
    """Return a goal position whose static theta set is one run, not the whole range."""
    for x, y in ((-0.5, 0.52), (0.52, -0.5), (-0.52, -0.45), (0.45, 0.52)):
        theta, _ = feasible_theta_intervals(PARAMS, [x, y, 0.0], 0.0,
                                            clearance=PARAMS.cable_diameter)
        if len(theta) == 1 and theta[0, 1] - theta[0, 0] < 2.0:
            lo, hi = theta[0]
            bad = lo - 0.3 if lo - 0.3 > PARAMS.theta_min else hi + 0.3
            if bad < PARAMS.theta_max:
                return (x, y, 0.0, 0.0, bad), theta[0]
    pytest.fail('no partly feasible position found')


def test_goal_outside_the_workspace_at_its_theta_names_the_feasible_phi_interval():
    goal, expected = _partly_feasible_goal()
    with pytest.raises(GoalRejected) as info:
        plan_checked_move(HOME, GoalRequest(pose=goal), PARAMS)
    assert info.value.reason == Reason.OUTSIDE_WORKSPACE
    message = info.value.message
    assert 'at P = %s m' % np.round(goal[:3], 4).tolist() in message
    np.testing.assert_allclose(_interval_hint(message), [expected], atol=1e-4)
    phi = end_effector_angle(0.0, np.array(expected), PARAMS)
    assert 'phi in [%.1f, %.1f] deg' % tuple(np.degrees(np.sort(phi))) in message
    inside = goal[:4] + (float(np.mean(expected)),)
    assert is_feasible(inside, None, PARAMS, clearance=PARAMS.cable_diameter).feasible


def test_angle_hint_is_empty_when_the_angle_is_not_what_fails():
    assert angle_hint((0.0, 0.0, 0.1, 0.0, 1.5), PARAMS) == ''        # feasible theta
    assert angle_hint((0.9, 0.0, 0.1, 0.0, 1.5), PARAMS) == ''        # outside the base
    assert 'no theta' in angle_hint((0.58, 0.58, -0.38, 0.0, 1.5), PARAMS)


def test_goal_check_keeps_the_cables_one_diameter_apart():
    # Near the wall two cable axes pass between 0 and 2 mm apart: the paper's
    # criterion (centre lines) accepts the pose, the goal check does not.
    thin = PARAMS.replace(cable_diameter=0.0)
    for x in np.linspace(0.45, 0.6, 31):
        pose = (x, 0.0, 0.0, 0.0, 0.5 * np.pi)
        paper = is_feasible(pose, None, PARAMS, clearance=0.0)
        physical = is_feasible(pose, None, PARAMS, clearance=PARAMS.cable_diameter)
        if paper.feasible and not physical.feasible:
            break
    else:
        pytest.fail('no pose between the two criteria')
    with pytest.raises(GoalRejected, match='clearance 0.002 m'):
        plan_checked_move(HOME, GoalRequest(pose=pose), PARAMS)
    assert plan_checked_move(HOME, GoalRequest(pose=pose), thin).q[-1][0] == pose[0]
