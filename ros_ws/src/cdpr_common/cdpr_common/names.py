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
Names shared by every part of the stack: joints, topics, frames, services.

The offline simulation writes the same topic names and message types as the ROS
graph, so the names live here, in the shared ROS glue, with no ROS import. The
joint order is the model's (the paper's actuated cable order, Eq. (8),
``l = (l1, l2, l3, l4, l13, l23, l33, l43)``): :data:`JOINT_NAMES`,
:data:`PHYSICAL_CABLE_NAMES` and :data:`POSE_COORDINATES` are defined in
:mod:`cdpr_kinematics.geometry` and re-exported here.
"""

# The model's own order (Eq. 8), defined beside the pair map of Eq. (33); here for the
# ROS side, so that every topic, frame and joint name comes from this one module.
from cdpr_kinematics.geometry import (  # noqa: F401 (re-exported)
    JOINT_NAMES, PHYSICAL_CABLE_NAMES, POSE_COORDINATES)

# Topics (relative names, so that a namespace can be pushed by launch).
TOPIC_POSE_GOAL = 'cdpr/pose_goal'              # cdpr_msgs/PoseGoal
TOPIC_GOAL_STATUS = 'cdpr/goal_status'          # cdpr_msgs/GoalStatus
TOPIC_CABLE_TRAJECTORY = 'cdpr/cable_trajectory'  # trajectory_msgs/JointTrajectory (effort: N)
TOPIC_CONTROL_SAMPLES = 'cdpr/control_samples'  # cdpr_msgs/ControlSamples (every loop cycle)
TOPIC_JOINT_STATES = 'cdpr/joint_states'        # sensor_msgs/JointState (newest, 100 Hz)
TOPIC_POSE = 'cdpr/pose'                        # cdpr_msgs/SchoenfliesPoseStamped (FK)
TOPIC_DESIRED_POSE = 'cdpr/desired_pose'        # cdpr_msgs/SchoenfliesPoseStamped
TOPIC_CABLE_TENSIONS = 'cdpr/cable_tensions'    # cdpr_msgs/CableTensions
TOPIC_IMU = 'cdpr/imu'                          # sensor_msgs/Imu
TOPIC_EE_ANGLE = 'cdpr/end_effector_angle'      # cdpr_msgs/EndEffectorAngle
TOPIC_MARKERS = 'cdpr/markers'                  # visualization_msgs/MarkerArray
TOPIC_CONTROLLER_STATUS = 'cdpr/controller_status'  # cdpr_msgs/ControllerStatus (latched)
TOPIC_DIAGNOSTICS = '/diagnostics'              # diagnostic_msgs/DiagnosticArray

ACTION_MOVE_TO_POSE = 'cdpr/move_to_pose'       # cdpr_msgs/action/MoveToPose

# Frames.
FRAME_BASE = 'cdpr_base'            # T_A, at the centre O of the base cuboid
FRAME_PLATFORM = 'cdpr_platform'    # T_B, at P, x on the bisectrix of theta
FRAME_SUBPLATFORM_1 = 'cdpr_subplatform_1'  # T_p1, angle theta1
FRAME_SUBPLATFORM_2 = 'cdpr_subplatform_2'  # T_p2, angle theta2
FRAME_END_EFFECTOR = 'cdpr_end_effector'    # T_ee, angle phi
