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
Limits that a planned motion must respect (SI units).

:class:`MotionLimits` bounds the task-space rates of a motion: the linear limits
apply to the Euclidean norm of (x_dot, y_dot, z_dot), the angular limits to each of
psi_dot and theta_dot separately. The defaults keep a point-to-point move well
inside the acceleration boxes of the paper's Scenario 2 / 3 (Eq. 64): 1.5 m/s^2 and
150 rad/s^2.

Cable-length and internal-angle limits are robot parameters (``params.l_min``,
``l_max``, ``theta_min``, ``theta_max``).
"""

import dataclasses
import math

from cdpr_kinematics.validation import real


class LimitsError(ValueError):
    """A limit is not a number (str, None, bool, container), not finite or out of range."""


def _check_positive(name, value, upper=math.inf):
    return real(name, value, error=LimitsError, low=0.0, low_open=True, high=upper)


@dataclasses.dataclass(frozen=True)
class MotionLimits:
    """
    Velocity and acceleration limits of a task-space motion.

    Attributes
    ----------
    linear_velocity : float
        Limit of |(x_dot, y_dot, z_dot)| [m/s].
    angular_velocity : float
        Limit of |psi_dot| and |theta_dot| [rad/s].
    linear_acceleration : float
        Limit of |(x_ddot, y_ddot, z_ddot)| [m/s^2].
    angular_acceleration : float
        Limit of |psi_ddot| and |theta_ddot| [rad/s^2].

    """

    linear_velocity: float = 0.5
    angular_velocity: float = 1.5
    linear_acceleration: float = 1.0
    angular_acceleration: float = 10.0

    def __post_init__(self):
        """Validate every limit (finite, > 0, below a physical sanity bound)."""
        _check_positive('linear_velocity [m/s]', self.linear_velocity, 10.0)
        _check_positive('angular_velocity [rad/s]', self.angular_velocity, 100.0)
        _check_positive('linear_acceleration [m/s^2]', self.linear_acceleration, 100.0)
        _check_positive('angular_acceleration [rad/s^2]', self.angular_acceleration, 1000.0)

    def with_overrides(self, linear_velocity=0.0, angular_velocity=0.0,
                       linear_acceleration=0.0, angular_acceleration=0.0):
        """
        Return a copy where every non-zero argument replaces the configured limit.

        This is the PoseGoal / MoveToPose convention: 0 means "configured default".
        A requested limit above the configured one is clamped to the configured one
        (a goal may slow a motion down, never speed it up beyond the configuration).

        Raises
        ------
        LimitsError
            An argument that is not a real number, not finite, or negative.

        """
        changes = {}
        for name, value in (('linear_velocity', linear_velocity),
                            ('angular_velocity', angular_velocity),
                            ('linear_acceleration', linear_acceleration),
                            ('angular_acceleration', angular_acceleration)):
            value = real('%s (0 = default)' % name, value, error=LimitsError, low=0.0)
            if value > 0.0:
                changes[name] = min(value, getattr(self, name))
        return dataclasses.replace(self, **changes)
