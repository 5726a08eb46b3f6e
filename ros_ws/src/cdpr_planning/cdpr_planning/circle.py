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
The test circle of the paper's experiment, Eq. (65).

    x = 300 cos(2 pi s) mm,      psi = 10 sin(2 pi s) deg,
    y = 300 sin(2 pi s) mm,      theta = 30 sin(2 pi s) + 90 deg,
    z = 100 mm,                  s = 10 (t/T)^3 - 15 (t/T)^4 + 6 (t/T)^5,  T = 5 s.

Frame T_A has its origin O at the centre of the base cuboid and z pointing up, so
z = +0.1 m is 0.1 m above the centre (0.3 m below the top of the 0.8 m high base,
where the cables leave their pulleys); the model library's base attachment points
(Eq. 1) use the same convention.
"""

import math

from cdpr_kinematics.validation import real
from cdpr_planning.pose_trajectory import PathTrajectory, TrajectoryError
import numpy as np

CIRCLE_NAME = 'circle'
CIRCLE_RADIUS = 0.300            # m
CIRCLE_HEIGHT = 0.100            # m
CIRCLE_PSI_AMPLITUDE = math.radians(10.0)
CIRCLE_THETA_MEAN = math.radians(90.0)
CIRCLE_THETA_AMPLITUDE = math.radians(30.0)
CIRCLE_PERIOD = 5.0              # s


def circle_path(s, radius=CIRCLE_RADIUS, height=CIRCLE_HEIGHT,
                psi_amplitude=CIRCLE_PSI_AMPLITUDE, theta_mean=CIRCLE_THETA_MEAN,
                theta_amplitude=CIRCLE_THETA_AMPLITUDE):
    """
    Evaluate the geometric path of Eq. (65) and its derivatives in s.

    Parameters
    ----------
    s : array_like, shape (...)
        Path parameter [-], one turn for s in [0, 1].
    radius, height : float
        Circle radius and height z [m].
    psi_amplitude, theta_mean, theta_amplitude : float
        Angles of Eq. (65) [rad].

    Returns
    -------
    q, dq_ds, d2q_ds2 : ndarray, shape (..., 5)
        Pose [m, m, m, rad, rad] and its first and second derivatives in s.

    """
    w = 2.0 * math.pi
    s = np.asarray(s, dtype=float)
    c = np.cos(w * s)
    sn = np.sin(w * s)
    zero = np.zeros_like(s)
    # Eq. (65).
    q = np.stack([radius * c, radius * sn, zero + height,
                  psi_amplitude * sn, theta_mean + theta_amplitude * sn], axis=-1)
    dq = w * np.stack([-radius * sn, radius * c, zero,
                       psi_amplitude * c, theta_amplitude * c], axis=-1)
    ddq = -w * w * np.stack([radius * c, radius * sn, zero,
                             psi_amplitude * sn, theta_amplitude * sn], axis=-1)
    return q, dq, ddq


def circle_trajectory(period=CIRCLE_PERIOD, radius=CIRCLE_RADIUS, height=CIRCLE_HEIGHT):
    """
    Return the circle of Eq. (65) as a :class:`PathTrajectory`.

    Parameters
    ----------
    period : float
        T of Eq. (65) [s] (paper: 5 s).
    radius : float
        Radius [m] (paper: 0.3 m).
    height : float
        z in frame T_A [m] (paper: 0.1 m).

    Returns
    -------
    PathTrajectory
        Starts and ends at rest at (radius, 0, height, 0, pi/2).

    Raises
    ------
    TrajectoryError
        An argument that is not a finite number (or a period <= 0, a radius < 0).

    """
    period = real('circle period [s]', period, error=TrajectoryError, low=0.0, low_open=True)
    radius = real('circle radius [m]', radius, error=TrajectoryError, low=0.0)
    height = real('circle height [m]', height, error=TrajectoryError)

    def path(s):
        return circle_path(s, radius=radius, height=height)
    return PathTrajectory(path, period, name=CIRCLE_NAME)
