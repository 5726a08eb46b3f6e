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
"""Admission of received trajectories: the planner's motions pass, damaged ones are refused."""

import math

from cdpr_control.control_conversions import TrajectoryWaypoints
from cdpr_control.controller import JointSpaceController
from cdpr_control.trajectory_admission import TrajectoryAdmissionError
from cdpr_control.trajectory_preparation import prepare_motion
from cdpr_kinematics import inverse_kinematics, params as robot_params
from cdpr_planning import circle, point_to_point
from cdpr_planning.cable_trajectory import sample_cable_trajectory
import numpy as np
import pytest

PARAMS = robot_params.load_robot_params()
HOME = np.array([0.0, 0.0, 0.0, 0.0, 0.5 * math.pi])


@pytest.fixture(scope='module')
def controller():
    return JointSpaceController(PARAMS)


def waypoints(trajectory, stride=10):
    """Return the JointTrajectory points the planner sends: every 10th sample, the last."""
    index = list(range(0, len(trajectory.t), stride))
    if index[-1] != len(trajectory.t) - 1:
        index.append(len(trajectory.t) - 1)
    return TrajectoryWaypoints(trajectory.t[index], trajectory.lengths[index],
                               trajectory.velocities[index], trajectory.accelerations[index],
                               trajectory.tensions[index])


def move(goal, duration=0.0):
    return sample_cable_trajectory(point_to_point.point_to_point(HOME, np.array(goal),
                                                                 duration=duration), PARAMS)


def test_the_planners_circle_and_goals_are_admitted(controller):
    circle_motion = sample_cable_trajectory(circle.circle_trajectory(), PARAMS)
    for trajectory in (circle_motion, move([0.1, 0.1, 0.0, 0.0, 0.5 * math.pi]),
                       move([0.2, -0.1, 0.1, 0.3, 1.2])):
        motion = prepare_motion(controller, waypoints(trajectory), 1000.0, 10)
        np.testing.assert_allclose(motion.trajectory.lengths, trajectory.lengths, atol=1e-7)


def test_a_jump_of_the_pose_is_refused_as_outside_the_workspace(controller):
    trajectory = move([0.05, 0.0, 0.0, 0.0, 0.5 * math.pi], duration=1.0)
    points = waypoints(trajectory)
    # From t = 0.1 s on the lengths of a pose 5 mm further along x: consistent
    # lengths, but a jump that the interpolation makes a platform acceleration of
    # tens of m/s^2, which no positive tensions produce.
    shifted = trajectory.q[::10] + np.array([0.005, 0.0, 0.0, 0.0, 0.0])
    positions = points.positions.copy()
    positions[10:] = inverse_kinematics.cable_lengths(shifted[10:len(positions)], PARAMS)
    damaged = TrajectoryWaypoints(points.t, positions, points.velocities,
                                  points.accelerations, points.effort)
    with pytest.raises(TrajectoryAdmissionError,
                       match='outside the dynamic feasible workspace: tension limits'):
        prepare_motion(controller, damaged, 1000.0, 10)


def test_lengths_and_tensions_outside_their_limits_are_refused(controller):
    points = waypoints(move([0.05, 0.0, 0.0, 0.0, 0.5 * math.pi], duration=1.0))
    effort = points.effort.copy()
    effort[5, 3] = PARAMS.f_max[3] + controller.config.tension_tolerance + 1.0
    with pytest.raises(TrajectoryAdmissionError, match='feedforward tension .* of cable 3'):
        prepare_motion(controller, TrajectoryWaypoints(points.t, points.positions,
                                                       points.velocities,
                                                       points.accelerations, effort),
                       1000.0, 10)
    effort[5, 3] = -controller.config.tension_tolerance - 0.5     # a pushing cable
    with pytest.raises(TrajectoryAdmissionError, match='feedforward tension'):
        prepare_motion(controller, TrajectoryWaypoints(points.t, points.positions,
                                                       points.velocities,
                                                       points.accelerations, effort),
                       1000.0, 10)
    positions = points.positions.copy()
    positions[:, 6] = PARAMS.l_max[6] + 0.01
    with pytest.raises(TrajectoryAdmissionError, match='cable 6 length'):
        prepare_motion(controller, TrajectoryWaypoints(points.t, positions,
                                                       points.velocities,
                                                       points.accelerations, points.effort),
                       1000.0, 10)


@pytest.mark.parametrize('cable', [0, 5])
def test_lengths_that_fit_no_pose_are_refused(controller, cable):
    # 3 mm on one cable from the first point on: no jump, but no pose has these
    # 8 lengths (5 degrees of freedom): the PID would pull the cables apart.
    points = waypoints(move([0.05, 0.0, 0.0, 0.0, 0.5 * math.pi], duration=1.0))
    positions = points.positions.copy()
    positions[:, cable] += 0.003
    with pytest.raises(TrajectoryAdmissionError, match='fit no pose: cable'):
        prepare_motion(controller, TrajectoryWaypoints(points.t, positions,
                                                       points.velocities,
                                                       points.accelerations, points.effort),
                       1000.0, 10)
