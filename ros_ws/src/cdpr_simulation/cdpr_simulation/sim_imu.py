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
Simulated end-effector IMU: the yaw angle phi of the end-effector with bias and noise.

The prototype carries an LPMS-IG1 on the end-effector to measure its rotation
angle phi about the vertical axis (paper Sec. 6, Fig. 10). The simulated sensor
returns

    yaw = wrap(phi(psi, theta) + b(t) + n),   n ~ N(0, noise_std^2),

with phi from Eq. (6) of the TRUE platform configuration, a bias b (constant
plus an optional random walk, ``bias_random_walk`` in rad/sqrt(s)) and white
noise. The result is wrapped to [-pi, pi) (:func:`cdpr_kinematics.geometry.wrap_angle`)
as a yaw reading is. All randomness
comes from one seeded ``numpy.random.Generator`` owned by the instance.
"""

import math

from cdpr_kinematics import geometry
from cdpr_kinematics.geometry import wrap_angle
import numpy as np

__all__ = ['ImuConfigError', 'SimulatedImu', 'quaternion_from_yaw']


class ImuConfigError(ValueError):
    """A parameter of the simulated IMU is out of range."""


def quaternion_from_yaw(yaw):
    """
    Quaternion of a rotation by ``yaw`` about z, in ROS order (x, y, z, w).

    Parameters
    ----------
    yaw : array_like, shape (...)
        Rotation angle about the z axis [rad].

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternion (x, y, z, w) = (0, 0, sin(yaw/2), cos(yaw/2)).

    """
    half = 0.5 * np.asarray(yaw, dtype=float)
    quaternion = np.zeros(half.shape + (4,))
    quaternion[..., 2] = np.sin(half)
    quaternion[..., 3] = np.cos(half)
    return quaternion


class SimulatedImu:
    """
    Yaw sensor on the end-effector: Eq. (6) of the true pose, plus bias and noise.

    Parameters
    ----------
    params : RobotParams
        Parameters of the PLANT (eta, theta10, theta20, phi0 of Eq. 6).
    noise_std : float
        Standard deviation of the white measurement noise [rad], >= 0.
    bias : float
        Initial (constant) bias [rad], |bias| <= pi.
    bias_random_walk : float
        Random-walk intensity of the bias [rad/sqrt(s)], >= 0 (0 = constant bias).
    seed : int
        Seed of the noise generator.

    """

    def __init__(self, params, noise_std=0.0, bias=0.0, bias_random_walk=0.0, seed=0):
        values = {'noise_std': noise_std, 'bias': bias, 'bias_random_walk': bias_random_walk}
        for name, value in values.items():
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ImuConfigError('%s must be a finite number, got %r' % (name, value))
        if noise_std < 0.0 or bias_random_walk < 0.0:
            raise ImuConfigError('noise_std and bias_random_walk must be >= 0, got %r, %r'
                                 % (noise_std, bias_random_walk))
        if abs(bias) > math.pi:
            raise ImuConfigError('bias must be within [-pi, pi] rad, got %r' % bias)
        self._params = params
        # Eq. (6): phi = psi + (eta - 1/2) theta + offset.
        self._gain = float(params.eta) - 0.5
        self._offset = float(geometry.end_effector_angle(0.0, 0.0, params))
        self._noise_std = float(noise_std)
        self._bias = float(bias)
        self._bias_random_walk = float(bias_random_walk)
        self._rng = np.random.default_rng(seed)

    @property
    def bias(self):
        """Bias of the sensor now [rad]."""
        return self._bias

    def true_angle(self, psi, theta):
        """
        End-effector angle phi of a configuration, Eq. (6).

        Parameters
        ----------
        psi, theta : float
            Platform rotation and internal angle [rad].

        Returns
        -------
        float
            phi [rad], not wrapped.

        """
        return psi + self._gain * theta + self._offset                          # Eq. (6)

    def measure(self, psi, theta, dt=0.0):
        """
        Take one yaw sample at the true configuration (psi, theta).

        Parameters
        ----------
        psi, theta : float
            True platform rotation and internal angle [rad].
        dt : float
            Time since the previous sample [s], >= 0 (advances the bias random walk).

        Returns
        -------
        float
            Measured yaw [rad] in [-pi, pi).

        """
        if not (math.isfinite(psi) and math.isfinite(theta)):
            raise ImuConfigError('psi and theta must be finite, got %r, %r' % (psi, theta))
        if not math.isfinite(dt) or dt < 0.0:
            raise ImuConfigError('dt must be finite and >= 0 s, got %r' % dt)
        if self._bias_random_walk > 0.0 and dt > 0.0:
            self._bias += self._bias_random_walk * math.sqrt(dt) * self._rng.standard_normal()
        noise = self._noise_std * self._rng.standard_normal() if self._noise_std > 0.0 else 0.0
        yaw = self.true_angle(psi, theta) + self._bias + noise
        return yaw if -math.pi <= yaw < math.pi else wrap_angle(yaw)
