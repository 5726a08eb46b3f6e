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
"""Why a pose is outside the dynamic feasible workspace (first failing check wins)."""

import enum


class Reason(enum.IntEnum):
    """Outcome of the workspace criterion for one pose, in the order of the checks."""

    FEASIBLE = 0
    #: A pose or velocity component is NaN or infinite.
    NOT_FINITE = 1
    #: P is outside the base cuboid |x| <= L_A1/2, |y| <= L_A2/2, |z| <= L_A3/2.
    OUTSIDE_BASE = 2
    #: theta is outside the mechanical range [theta_min, theta_max] of the robot.
    THETA_RANGE = 8
    #: J^T is rank deficient: no tension distribution exists (singular pose).
    SINGULAR = 3
    #: For some vertex of the acceleration box no tensions in [f_min, f_max] exist.
    TENSION_LIMITS = 4
    #: Two cables are closer than the clearance.
    CABLE_COLLISION = 5
    #: A cable is closer to the other sub-platform than the clearance.
    PLATFORM_COLLISION = 6
    #: Two cables passed through each other on the way from the reference pose.
    CABLE_CROSSING = 7

    def describe(self):
        """Return a short text for people (``'tension limits'``)."""
        return self.name.lower().replace('_', ' ')
