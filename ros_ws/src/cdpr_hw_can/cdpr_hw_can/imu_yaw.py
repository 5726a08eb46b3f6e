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
End-effector angle from the LPMS-IG1: yaw, unwrapping, offsets, error statistics.

The IMU on the end-effector measures its rotation phi about the vertical axis
(paper Sec. 6, Fig. 10).  From each orientation sample (a quaternion from the
vendor driver's sensor_msgs/Imu, from LP-BUS or from the CAN output):

1. yaw = atan2(2 (w z + x y), w^2 + x^2 - y^2 - z^2) (z-y-x Euler angles), in [-pi, pi)
   (:func:`cdpr_kinematics.geometry.yaw_from_quaternion`; an Euler yaw goes
   through :func:`cdpr_kinematics.geometry.wrap_angle`);
2. unwrapped across +-pi into a continuous angle (the end-effector turns more
   than a full turn: phi = psi + (eta - 1/2) theta + const, eta = 4.25);
3. phi_measured = sign * yaw_unwrapped - mounting_offset + zero_offset, where
   :meth:`EndEffectorAngleMonitor.zero` sets zero_offset so that phi_measured
   equals the model's phi (Eq. (6)) at a known pose (phi0 at the home pose);
4. error = phi_measured - phi_desired(psi, theta) (Eq. (6)), with running
   min / max / mean / RMS (the paper: -2.05 deg ... 2.81 deg, mean 0.54 deg).

The readers check every orientation axis before a yaw leaves them
(:func:`check_orientation`): a quaternion must be finite with a norm within
:data:`QUATERNION_NORM_TOLERANCE` of 1, Euler angles finite and within
+-(pi + :data:`EULER_TOLERANCE`) rad.  Anything else is refused with
:class:`ImuYawError` (the readers count it), never passed on.
"""

import dataclasses
import math

from cdpr_kinematics import geometry
from cdpr_kinematics import validation

#: Largest accepted | |q| - 1 | of a sensor quaternion (int16 output: ~2e-4).
QUATERNION_NORM_TOLERANCE = 0.02
#: Rounding margin of Euler angles beyond +-pi [rad] (float32, int16 scaling).
EULER_TOLERANCE = 1e-3
_EULER_LIMIT = math.pi + EULER_TOLERANCE


class ImuYawError(ValueError):
    """A non-finite, out-of-range or degenerate orientation sample."""


def check_orientation(fields, mapped=None):
    """
    Check the orientation fields of a decoded IMU sample (module docstring).

    Parameters
    ----------
    fields : dict
        ``'quaternion'`` (w, x, y, z) and / or ``'euler'`` (roll, pitch, yaw) [rad];
        other fields are ignored.
    mapped : dict, optional
        Field -> indices of the Euler components the sensor sends (a CAN mapping
        may carry the yaw alone; the others stay NaN and are not checked).  By
        default every component is checked.

    Raises
    ------
    ImuYawError
        A field of the wrong shape, non-finite, a quaternion that is not of unit
        norm within the tolerance, or an angle beyond +-pi.

    """
    if 'quaternion' in fields:
        q = validation.real_array('IMU quaternion', fields['quaternion'], shape=(4,),
                                  error=ImuYawError)
        norm = math.sqrt(float(q @ q))
        if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
            raise ImuYawError('IMU quaternion norm %.6g is not 1 (tolerance %g): %s'
                              % (norm, QUATERNION_NORM_TOLERANCE, q.tolist()))
    if 'euler' in fields:
        euler = validation.real_array('IMU Euler angles [rad]', fields['euler'], shape=(3,),
                                      error=ImuYawError, finite=False)
        if mapped is not None and 'euler' in mapped:
            euler = euler[list(mapped['euler'])]
        validation.real_array('IMU Euler angles [rad]', euler, error=ImuYawError,
                              low=-_EULER_LIMIT, high=_EULER_LIMIT)


def yaw_from_imu_message(msg):
    """
    Return the yaw [rad] of a sensor_msgs/Imu-shaped message (``msg.orientation``).

    Raises
    ------
    ImuYawError
        The message says it has no orientation (``orientation_covariance[0] ==
        -1``, REP 145), or the quaternion is not finite or not of unit norm
        (:func:`check_orientation`).

    """
    covariance = getattr(msg, 'orientation_covariance', None)
    if covariance is not None and len(covariance) and covariance[0] == -1.0:
        raise ImuYawError('IMU message without orientation (orientation_covariance[0] = -1)')
    o = msg.orientation
    check_orientation({'quaternion': (o.w, o.x, o.y, o.z)})
    return geometry.yaw_from_quaternion(o.x, o.y, o.z, o.w)


class YawUnwrapper:
    """Continuous angle from wrapped yaw samples (steps below pi between samples)."""

    def __init__(self):
        """Create an unwrapper with no sample yet."""
        self._last = None
        self._value = 0.0

    def update(self, yaw):
        """Add a wrapped yaw [rad]; return the unwrapped angle [rad]."""
        yaw = float(yaw)
        if not math.isfinite(yaw):
            raise ImuYawError('yaw sample is not finite')
        if self._last is None:
            self._value = yaw
        else:
            self._value += geometry.wrap_angle(yaw - self._last)
        self._last = yaw
        return self._value

    @property
    def value(self):
        """Return the last unwrapped angle [rad]."""
        return self._value


@dataclasses.dataclass
class ErrorStatistics:
    """Running min / max / mean / RMS of an angle error [rad]."""

    count: int = 0
    minimum: float = math.inf
    maximum: float = -math.inf
    total: float = 0.0
    total_squares: float = 0.0

    def update(self, error):
        """Add one error sample [rad]."""
        self.count += 1
        self.minimum = min(self.minimum, error)
        self.maximum = max(self.maximum, error)
        self.total += error
        self.total_squares += error * error

    @property
    def mean(self):
        """Return the mean error [rad] (NaN before the first sample)."""
        return self.total / self.count if self.count else math.nan

    @property
    def rms(self):
        """Return the RMS error [rad] (NaN before the first sample)."""
        return math.sqrt(self.total_squares / self.count) if self.count else math.nan

    def in_degrees(self):
        """Return (min, max, mean) [deg]."""
        return tuple(math.degrees(v) for v in (self.minimum, self.maximum, self.mean))


@dataclasses.dataclass(frozen=True)
class AngleSample:
    """One end-effector angle sample [rad]."""

    measured: float
    desired: float
    error: float


class EndEffectorAngleMonitor:
    """Measured end-effector angle phi and its error against Eq. (6) (module docstring)."""

    def __init__(self, params, mounting_offset=0.0, sign=1.0):
        """
        Create the monitor.

        Parameters
        ----------
        params : RobotParams
            Model parameters (eta, theta10, theta20, phi0 of Eq. (6)).
        mounting_offset : float
            Yaw of the IMU's x axis relative to the end-effector's x axis [rad].
        sign : float
            +1, or -1 if the IMU's z axis points down.

        """
        if sign not in (1.0, -1.0) or not math.isfinite(mounting_offset):
            raise ImuYawError('sign must be +1 or -1 and mounting_offset finite, got %r, %r'
                              % (sign, mounting_offset))
        self.params = params
        self.mounting_offset = float(mounting_offset)
        self.sign = float(sign)
        self.zero_offset = 0.0
        self.unwrapper = YawUnwrapper()
        self.stats = ErrorStatistics()

    def model_angle(self, psi, theta):
        """Return the model's end-effector angle phi [rad], Eq. (6)."""
        return float(geometry.end_effector_angle(psi, theta, self.params))

    def _raw(self, yaw):
        return self.sign * self.unwrapper.update(yaw) - self.mounting_offset

    def zero(self, yaw, psi=None, theta=None):
        """
        Zero the measurement against the model at a known pose.

        With ``psi``, ``theta`` [rad] the reference is Eq. (6) there; without
        them it is phi0 (the home configuration theta1 = theta10, theta2 = theta20).
        """
        reference = (self.params.phi0 if psi is None
                     else self.model_angle(psi, theta))
        self.zero_offset = reference - self._raw(yaw)
        self.stats = ErrorStatistics()
        return self.zero_offset

    def measured_angle(self, yaw):
        """Return phi_measured [rad] for a new wrapped yaw sample [rad]."""
        return self._raw(yaw) + self.zero_offset

    def update(self, yaw, psi, theta):
        """Add a yaw sample with the desired configuration; return an :class:`AngleSample`."""
        measured = self.measured_angle(yaw)
        desired = self.model_angle(psi, theta)
        error = measured - desired
        self.stats.update(error)
        return AngleSample(measured, desired, error)
