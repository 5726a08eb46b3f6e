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
Received cable trajectories: a damaged motion never reaches the loop.

The controller's boundary for motions is the ``cdpr/cable_trajectory`` message.
Properties: a malformed message gives only ``MessageConversionError``; a jump of
the pose by 5 mm or more within 10 ms (smaller hops are dynamically feasible, and
tracked), or lengths 2 mm off on one cable (they fit no pose), is refused before
anything moves; a message built from the planner's motion is admitted.
"""

import math

from cdpr_common import names
from cdpr_common.kinematics_conversions import MessageConversionError
from cdpr_control.control_conversions import TrajectoryWaypoints
from cdpr_control.controller import JointSpaceController
from cdpr_control.trajectory_preparation import prepare_motion
from cdpr_kinematics import inverse_kinematics, params as robot_params
from cdpr_planning import point_to_point
from cdpr_planning.cable_trajectory import sample_cable_trajectory
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

PARAMS = robot_params.load_robot_params()
HOME = np.array([0.0, 0.0, 0.0, 0.0, 0.5 * math.pi])
MOTION = sample_cable_trajectory(point_to_point.point_to_point(
    HOME, np.array([0.05, 0.02, 0.0, 0.0, 0.5 * math.pi]), duration=0.5), PARAMS)
CONTROLLER = JointSpaceController(PARAMS)
#: The planner's waypoints: every 10th sample and the last.
INDEX = np.unique(np.r_[np.arange(0, len(MOTION.t), 10), len(MOTION.t) - 1])
WAYPOINT_Q = MOTION.q[INDEX]


def _points(positions=None, effort=None):
    return TrajectoryWaypoints(MOTION.t[INDEX], MOTION.lengths[INDEX] if positions is None
                               else positions, MOTION.velocities[INDEX],
                               MOTION.accelerations[INDEX],
                               MOTION.tensions[INDEX] if effort is None else effort)


def test_the_undamaged_motion_is_admitted():
    motion = prepare_motion(CONTROLLER, _points(), 1000.0, 10)
    np.testing.assert_allclose(motion.trajectory.lengths, MOTION.lengths, atol=1e-6)


@settings(max_examples=25)
@given(start=st.integers(1, len(WAYPOINT_Q) - 1),
       size=st.floats(0.005, 0.05),
       direction=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
           lambda v: np.linalg.norm(v) > 0.2))
def test_a_jump_of_the_pose_is_never_admitted(start, size, direction):
    shift = np.zeros(5)
    shift[:3] = size * np.asarray(direction) / np.linalg.norm(direction)
    positions = MOTION.lengths[INDEX].copy()
    positions[start:] = inverse_kinematics.cable_lengths(WAYPOINT_Q[start:] + shift, PARAMS)
    with pytest.raises(ValueError):
        prepare_motion(CONTROLLER, _points(positions), 1000.0, 10)


@settings(max_examples=25)
@given(cable=st.integers(0, 7), start=st.integers(0, len(WAYPOINT_Q) - 1),
       offset=st.one_of(st.floats(0.002, 0.05), st.floats(-0.05, -0.002)))
def test_lengths_off_on_one_cable_are_never_admitted(cable, start, offset):
    positions = MOTION.lengths[INDEX].copy()
    positions[start:, cable] += offset
    with pytest.raises(ValueError):
        prepare_motion(CONTROLLER, _points(positions), 1000.0, 10)


@settings(max_examples=40)
@given(data=st.data())
def test_a_malformed_message_gives_only_the_conversion_error(rosless, data):
    from cdpr_control import control_conversions
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    msg = JointTrajectory()
    msg.joint_names = data.draw(st.one_of(
        st.just(list(names.JOINT_NAMES)), st.permutations(list(names.JOINT_NAMES)),
        st.lists(st.sampled_from(list(names.JOINT_NAMES) + ['other']), max_size=9)))
    n_points = data.draw(st.integers(0, 4))
    value = st.one_of(st.floats(0.5, 1.0), st.floats(), st.just(math.nan))
    for k in range(n_points):
        point = JointTrajectoryPoint()
        for key in ('positions', 'velocities', 'accelerations', 'effort'):
            setattr(point, key, data.draw(st.lists(value, min_size=0, max_size=9)))
        point.time_from_start.sec = data.draw(st.integers(0, 3))
        point.time_from_start.nanosec = data.draw(st.sampled_from([0, 10_000_000, 123]))
        msg.points.append(point)
    try:
        received = control_conversions.trajectory_from_msg(msg)
    except MessageConversionError:
        return
    for field in (received.t, received.lengths, received.velocities, received.tensions):
        assert np.isfinite(field).all()
