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
Time laws s(tau) on the normalised time tau = t / T, and their minimum durations.

The quintic law of Eq. (65), ``s = 10 tau^3 - 15 tau^4 + 6 tau^5``, starts and ends
at rest with zero acceleration. Its derivatives with respect to tau peak at

- ``max ds/dtau = 15/8`` (at tau = 1/2),
- ``max |d2s/dtau2| = 10 / sqrt(3)`` (at tau = 1/2 -+ sqrt(3)/6),

so a path of length D covered in time T has a peak speed ``15/8 D/T`` and a peak
path acceleration ``10/sqrt(3) D/T^2``; :func:`quintic_min_duration` inverts these.
"""

import math

from cdpr_kinematics.validation import real, real_array
import numpy as np

#: Peak of ds/dtau of the quintic law (at tau = 1/2).
QUINTIC_PEAK_VELOCITY = 15.0 / 8.0
#: Peak of |d2s/dtau2| of the quintic law (at tau = 1/2 -+ sqrt(3)/6).
QUINTIC_PEAK_ACCELERATION = 10.0 / math.sqrt(3.0)


class TimeLawError(ValueError):
    """Invalid argument of a time law (not a number, non-finite, negative duration or limit)."""


def quintic(tau):
    """
    Evaluate the quintic time law of Eq. (65) and its derivatives.

    Parameters
    ----------
    tau : array_like, shape (...)
        Normalised time t / T [-]; values outside [0, 1] are clamped (rest).

    Returns
    -------
    s, ds, dds : ndarray, shape (...)
        Path parameter s [-], ds/dtau [-] and d2s/dtau2 [-]. Divide ``ds`` by T
        and ``dds`` by T^2 to get the time derivatives.

    """
    tau = real_array('quintic: tau', tau, error=TimeLawError, finite=False)
    if not np.all(np.isfinite(tau)):
        raise TimeLawError('quintic: tau must be finite')
    inside = (tau > 0.0) & (tau < 1.0)
    u = np.clip(tau, 0.0, 1.0)
    u2 = u * u
    u3 = u2 * u
    # Eq. (65): s = 10 tau^3 - 15 tau^4 + 6 tau^5.
    s = u3 * (10.0 - 15.0 * u + 6.0 * u2)
    ds = np.where(inside, 30.0 * u2 * (1.0 - 2.0 * u + u2), 0.0)
    dds = np.where(inside, 60.0 * u * (1.0 - 3.0 * u + 2.0 * u2), 0.0)
    return s, ds, dds


def quintic_in_time(t, duration):
    """
    Evaluate the quintic law of Eq. (65) at times t for a motion of given duration.

    Parameters
    ----------
    t : array_like, shape (...)
        Time since the start of the motion [s]; clamped to [0, duration].
    duration : float
        Duration T of the motion [s], > 0.

    Returns
    -------
    s, s_dot, s_ddot : ndarray, shape (...)
        Path parameter [-], its rate [1/s] and its second derivative [1/s^2].

    """
    duration = real('quintic: duration [s]', duration, error=TimeLawError, low=0.0,
                    low_open=True)
    t = real_array('quintic: time t', t, error=TimeLawError, finite=False)
    s, ds, dds = quintic(t / duration)
    return s, ds / duration, dds / (duration * duration)


def quintic_min_duration(distance, max_velocity, max_acceleration):
    """
    Shortest duration of a quintic move over ``distance`` under the given limits.

    Parameters
    ----------
    distance : float
        Length of the path in the limited quantity [m or rad], >= 0.
    max_velocity : float
        Limit on the magnitude of the rate [m/s or rad/s], > 0.
    max_acceleration : float
        Limit on the magnitude of the path acceleration [m/s^2 or rad/s^2], > 0.

    Returns
    -------
    float
        T_min = max(15/8 D / v_max, sqrt(10/sqrt(3) D / a_max)) [s]; 0 for D = 0.

    """
    values = tuple(real('quintic_min_duration: %s' % name, value, error=TimeLawError,
                        finite=False)
                   for name, value in (('distance', distance), ('max_velocity', max_velocity),
                                       ('max_acceleration', max_acceleration)))
    if not all(math.isfinite(v) for v in values):
        raise TimeLawError('quintic_min_duration: arguments must be finite, got %r'
                           % (values,))
    distance, max_velocity, max_acceleration = values
    if distance < 0.0:
        raise TimeLawError('quintic_min_duration: distance must be >= 0, got %g' % distance)
    if max_velocity <= 0.0 or max_acceleration <= 0.0:
        raise TimeLawError('quintic_min_duration: limits must be > 0, got v=%g, a=%g'
                           % (max_velocity, max_acceleration))
    if distance == 0.0:
        return 0.0
    t_velocity = QUINTIC_PEAK_VELOCITY * distance / max_velocity
    t_acceleration = math.sqrt(QUINTIC_PEAK_ACCELERATION * distance / max_acceleration)
    return max(t_velocity, t_acceleration)
