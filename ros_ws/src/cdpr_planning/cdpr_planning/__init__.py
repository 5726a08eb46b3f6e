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
Pose trajectories of the Schoenflies CDPR and their 1 kHz cable-space samples.

Modules:

- :mod:`time_laws`: quintic time law of Eq. (65) and its minimum-time scaling.
- :mod:`limits`: velocity / acceleration limits of a motion.
- :mod:`pose_trajectory`: the :class:`PoseTrajectory` type (q, q_dot, q_ddot at times).
- :mod:`circle`: the paper's test circle, Eq. (65).
- :mod:`point_to_point`: straight moves from the current pose to a goal.
- :mod:`trajectory_file`: trajectories read from CSV or YAML files.
- :mod:`cable_trajectory`: sampling at 1 kHz into cable lengths, rates and feedforward.
- :mod:`goal_check`: validation of a goal before any motion (typed rejections).
- :mod:`goal_supervisor`: a goal's life cycle, one motion at a time (ROS-free).
- :mod:`excitation`: the excitation motion of the self-calibration.
- :mod:`planning_conversions`: a cable trajectory as a ROS message.
- :mod:`planner_node`: the planner node (goals, FK pose, markers, TF).
"""
