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
Feedforward motor torques of the drive train, Eq. (60), and their inverse, Eq. (59).

Eq. (60):  tau = I_m / r_w l_ddot + K_c sign(l_dot / r_w) + K_v / r_w l_dot - r_w f,

with the motor angle theta_m = l / r_w (positive = paying cable out). The Coulomb
sign is smoothed as ``tanh(l_dot / v_eps)`` so the feedforward is continuous through
zero velocity (a hard sign would inject +-K_c steps at every reversal and chatter at
rest); for |l_dot| >> v_eps it equals Eq. (60).

Eq. (59) solved for the tension gives the tension a commanded torque implies for
the desired motion (the tension guard of the controller):

    f = (I_m / r_w l_ddot + K_c sgn(l_dot) + K_v / r_w l_dot - tau) / r_w.

Holding torques at rest: tau_hold = -r_w f_static, with f_static the tensions that
balance gravity at the pose (-J^T f = G, tension distribution of the model).

The vectorised Eq. (60) and its inverse are the model library's
(:func:`cdpr_kinematics.drive_train.motor_torques` and
``cable_tensions_from_torques`` with ``smoothing=v_eps``); this module adds the
in-place kernel the 1 kHz loop uses (:class:`DriveFeedforward`, checked against
the model in the tests) and the holding torques.
"""

from cdpr_kinematics import dynamics, jacobian, tension_distribution
import numpy as np


class FeedforwardError(ValueError):
    """Invalid argument of a feedforward computation."""


class DriveFeedforward:
    """
    Eq. (60) with precomputed coefficients and preallocated buffers (for the loop).

    Equals ``drive_train.motor_torques(..., smoothing=friction_velocity)`` of the
    model library, without allocating.

    Parameters
    ----------
    params : RobotParams
        r_w, I_m, K_c, K_v, each shape (8,).
    friction_velocity : float
        v_eps of the smoothed Coulomb sign [m/s].

    """

    def __init__(self, params, friction_velocity):
        """Precompute I_m / r_w, K_v / r_w and allocate scratch arrays."""
        self.friction_velocity = float(friction_velocity)
        if not np.isfinite(self.friction_velocity) or self.friction_velocity <= 0.0:
            raise FeedforwardError('friction_velocity must be finite and > 0 m/s, got %r'
                                   % friction_velocity)
        self.r_w = np.array(params.r_w, dtype=float)
        self.inertia = np.array(params.I_m, dtype=float) / self.r_w     # [kg m]
        self.coulomb = np.array(params.K_c, dtype=float)               # [N m]
        self.viscous = np.array(params.K_v, dtype=float) / self.r_w     # [N s]
        self._tmp = np.zeros_like(self.r_w)

    def drive_torques(self, l_dot, l_ddot, out):
        """
        Winch inertia and friction part of Eq. (60) (no tension term), in place.

        Parameters
        ----------
        l_dot, l_ddot : ndarray, shape (8,)
            Cable rate [m/s] and acceleration [m/s^2].
        out : ndarray, shape (8,)
            Receives I_m / r_w l_ddot + K_c tanh(l_dot / v_eps) + K_v / r_w l_dot [N m].

        """
        tmp = self._tmp
        np.multiply(self.inertia, l_ddot, out=out)
        np.divide(l_dot, self.friction_velocity, out=tmp)
        np.tanh(tmp, out=tmp)
        tmp *= self.coulomb
        out += tmp
        np.multiply(self.viscous, l_dot, out=tmp)
        out += tmp
        return out

    def torques(self, l_dot, l_ddot, tensions, out):
        """
        Full Eq. (60) in place: drive part - r_w f.

        Parameters
        ----------
        l_dot, l_ddot : ndarray, shape (8,)
            [m/s], [m/s^2].
        tensions : ndarray, shape (8,)
            Actuated cable tensions f_c [N].
        out : ndarray, shape (8,)
            Motor torques [N m].

        """
        self.drive_torques(l_dot, l_ddot, out)
        np.multiply(self.r_w, tensions, out=self._tmp)
        out -= self._tmp
        return out


def static_tensions(q, params, f_ref=None):
    """
    Tensions holding the platform at rest at pose q.

    Parameters
    ----------
    q : array_like, shape (5,)
        Pose [m, m, m, rad, rad].
    params : RobotParams
        Model parameters.
    f_ref : array_like, shape (8,), optional
        Reference pretension [N].

    Returns
    -------
    TensionSolution
        Of -J^T f = G(q) (Eq. 58; zero velocity and acceleration).

    """
    q = np.asarray(q, dtype=float)
    if q.shape != (5,) or not np.all(np.isfinite(q)):
        raise FeedforwardError('holding pose must be finite with shape (5,), got %s' % (q,))
    jac = jacobian.jacobian(q, params)
    wrench = dynamics.gravity_vector(q, params)
    return tension_distribution.distribute_tensions(jac, wrench, params.f_min, params.f_max,
                                                    f_ref=f_ref)


def holding_torques(q, params, f_ref=None):
    """
    Motor torques holding the platform at rest at pose q: -r_w f_static (Eq. 60).

    Returns
    -------
    torques : ndarray, shape (8,)
        [N m].
    feasible : bool
        Whether the static tensions are within [f_min, f_max].

    """
    solution = static_tensions(q, params, f_ref)
    return -np.asarray(params.r_w) * solution.tensions, bool(solution.feasible)


def holding_torques_batch(q, params, f_ref=None):
    """
    Return the holding torques of many poses at once, vectorised over the poses.

    Parameters
    ----------
    q : array_like, shape (N, 5)
        Poses [m, m, m, rad, rad].
    params : RobotParams
        Model parameters.
    f_ref : array_like, shape (8,), optional
        Reference pretension [N].

    Returns
    -------
    torques : ndarray, shape (N, 8)
        -r_w f_static [N m].
    feasible : ndarray of bool, shape (N,)

    """
    q = np.asarray(q, dtype=float).reshape(-1, 5)
    if not np.all(np.isfinite(q)):
        raise FeedforwardError('holding poses must be finite')
    jac = jacobian.jacobian(q, params)
    wrench = dynamics.gravity_vector(q, params)
    tensions, feasible, _ = tension_distribution.distribute_tensions_batch(
        jac, wrench, params.f_min, params.f_max, f_ref=f_ref)
    return -np.asarray(params.r_w) * tensions, feasible
