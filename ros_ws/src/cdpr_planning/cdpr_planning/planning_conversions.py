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
The planner's output as a ROS message: a cable trajectory as JointTrajectory waypoints.

Message modules are imported inside the function (as in
:mod:`cdpr_common.kinematics_conversions`, whose field helpers it uses), so that
this module imports without ROS.
"""

from cdpr_common import kinematics_conversions as conv, names
from cdpr_planning.waypoints import DEFAULT_STRIDE, waypoint_indices


def cable_trajectory_msg(trajectory, stamp, stride=DEFAULT_STRIDE):
    """
    Return a ``trajectory_msgs/JointTrajectory`` of a CableTrajectory, as waypoints.

    Positions [m], velocities [m/s], accelerations [m/s^2] of the 8 actuated
    cables and, as effort, the feedforward cable tension [N] (a cable 'joint'
    is linear, so its effort is a force), every ``stride``-th sample and the last
    (:mod:`cdpr_planning.waypoints`: the controller interpolates them
    back to the control rate; ``stride=1`` sends every sample).
    """
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    msg = JointTrajectory(header=conv.header(stamp), joint_names=list(names.JOINT_NAMES))
    index = waypoint_indices(len(trajectory.t), stride)
    lengths = trajectory.lengths[index]
    velocities = trajectory.velocities[index]
    accelerations = trajectory.accelerations[index]
    tensions = trajectory.tensions[index]
    points = []
    for k, t in enumerate(trajectory.t[index].tolist()):
        points.append(JointTrajectoryPoint(
            positions=conv.doubles(lengths[k]), velocities=conv.doubles(velocities[k]),
            accelerations=conv.doubles(accelerations[k]), effort=conv.doubles(tensions[k]),
            time_from_start=conv.duration_msg(t)))
    msg.points = points
    return msg
