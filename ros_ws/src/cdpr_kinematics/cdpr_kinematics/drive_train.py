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
Drive-train dynamics of the winches, Eq. (59)-(60).

Conventions (SI): motor angle ``theta_m = l / r_w`` (positive = paying cable
out), so ``r_w theta_m_dot = l_dot``. Newton's law for one drive, Eq. (59)::

    tau_m + tau_f + r_w f = I_m theta_m_ddot,   tau_f = -(K_c sign(theta_m_dot) + K_v theta_m_dot)

(the cable tension f pulls the cable out, i.e. drives the winch in the
positive direction), hence Eq. (60)::

    tau_m = I_m / r_w l_ddot + K_c sign(l_dot / r_w) + K_v / r_w l_dot - r_w f

Units: K_c [N m], K_v [N m s/rad], I_m [kg m^2] (for a parallel pair the inertia
of both winches on the one motor), r_w [m], f [N] (pairs: f_i1 + f_i2).
r_w and I_m are not given in the paper: the defaults are documented in
``config/robot.yaml``.
"""

from cdpr_kinematics.validation import as_batch, finite_result, ModelInputError
import numpy as np

__all__ = [
    'cable_lengths_from_motor_angles', 'cable_tensions_from_torques', 'friction_torques',
    'motor_angles_from_cable_lengths', 'motor_torques',
]


def _friction_sign(l_dot, smoothing):
    if smoothing is None or smoothing == 0.0:
        return np.sign(l_dot)
    if not smoothing > 0.0:
        raise ModelInputError('friction smoothing velocity must be >= 0 m/s, got %r'
                              % (smoothing,))
    return np.tanh(l_dot / smoothing)


def friction_torques(l_dot, params, smoothing=None):
    """
    Return the torque the motor needs against friction, K_c sign(w) + K_v w, w = l_dot / r_w.

    Parameters
    ----------
    l_dot : array_like, shape (..., 8)
        Cable velocities [m/s].
    params : RobotParams
        Robot parameters (r_w, K_c, K_v).
    smoothing : float, optional
        If > 0, ``sign`` is replaced by ``tanh(l_dot / smoothing)`` [m/s]
        (for feedforward without chattering at rest). None or 0: exact sign.

    Returns
    -------
    ndarray, shape (..., 8)
        [N m], the negative of tau_f of Eq. (59).

    """
    l_dot = as_batch('cable velocities l_dot', l_dot, (8,))
    return finite_result('friction torques', params.K_c * _friction_sign(l_dot, smoothing)
                         + params.K_v / params.r_w * l_dot, ModelInputError)


def motor_torques(l_dot, l_ddot, tensions, params, smoothing=None):
    """
    Return the motor torques, Eq. (60).

    Parameters
    ----------
    l_dot : array_like, shape (..., 8)
        Cable velocities [m/s].
    l_ddot : array_like, shape (..., 8)
        Cable accelerations [m/s^2].
    tensions : array_like, shape (..., 8)
        Actuated cable tensions f_c [N] (Eq. 33; pairs summed).
    params : RobotParams
        Robot parameters (r_w, I_m, K_c, K_v).
    smoothing : float, optional
        Velocity scale [m/s] of a tanh in place of sign (see :func:`friction_torques`).

    Returns
    -------
    ndarray, shape (..., 8)
        Motor torques [N m], positive in the paying-out direction.

    """
    l_ddot = as_batch('cable accelerations l_ddot', l_ddot, (8,))
    tensions = as_batch('cable tensions', tensions, (8,))
    return finite_result('motor torques', params.I_m / params.r_w * l_ddot
                         + friction_torques(l_dot, params, smoothing)
                         - params.r_w * tensions, ModelInputError)


def cable_tensions_from_torques(torques, l_dot, l_ddot, params, smoothing=None):
    """
    Return the cable tensions that explain measured motor torques (inverse of Eq. 60).

    ``f = (I_m / r_w l_ddot + K_c sign(l_dot / r_w) + K_v / r_w l_dot - tau_m) / r_w``.

    Parameters
    ----------
    torques : array_like, shape (..., 8)
        Motor torques [N m].
    l_dot : array_like, shape (..., 8)
        Cable velocities [m/s].
    l_ddot : array_like, shape (..., 8)
        Cable accelerations [m/s^2].
    params : RobotParams
        Robot parameters.
    smoothing : float, optional
        As in :func:`motor_torques`.

    Returns
    -------
    ndarray, shape (..., 8)
        Estimated tensions [N] (not clipped: negative means the model or the
        measurement is off, a slack cable cannot push).

    """
    torques = as_batch('motor torques', torques, (8,))
    l_ddot = as_batch('cable accelerations l_ddot', l_ddot, (8,))
    return finite_result('cable tensions', (params.I_m / params.r_w * l_ddot
                                            + friction_torques(l_dot, params, smoothing)
                                            - torques) / params.r_w, ModelInputError)


def motor_angles_from_cable_lengths(lengths, params):
    """
    Return the motor angles theta_m = l / r_w [rad] (shape (..., 8)) of cable lengths [m].

    The zero of the encoder is the zero cable length; a homing offset is the
    caller's business.
    """
    lengths = as_batch('cable lengths', lengths, (8,))
    return finite_result('motor angles', lengths / params.r_w, ModelInputError)


def cable_lengths_from_motor_angles(angles, params):
    """Return the cable lengths l = r_w theta_m [m] (shape (..., 8)) of motor angles [rad]."""
    angles = as_batch('motor angles', angles, (8,))
    return finite_result('cable lengths', angles * params.r_w, ModelInputError)
