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
Why a goal is rejected or aborted: the ``REASON_*`` codes of ``cdpr_msgs/GoalStatus``.

Shared by the goal checks (:mod:`cdpr_planning.goal_check`, which raise with them),
the controller's refusals (:mod:`cdpr_common.controller_status`) and everything that
reads a GoalStatus. No ROS import here; a test compares the values with the .msg file.
"""

import enum


class Reason(enum.IntEnum):
    """Why a goal is rejected or aborted; values of cdpr_msgs/GoalStatus REASON_*."""

    NONE = 0
    NOT_FINITE = 1
    OUT_OF_RANGE = 2
    OUTSIDE_WORKSPACE = 3
    CABLE_LIMITS = 4
    TENSION_LIMITS = 5
    BUSY = 6
    FAULT = 7
    NOT_HOMED = 8
    TIMEOUT = 9
