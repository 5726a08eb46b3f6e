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
Projection of the cable-length error onto what a pose can produce.

The robot has 8 actuated lengths for 5 degrees of freedom q = (x, y, z, psi,
theta). To first order a pose change moves the lengths by ``dl = J_q dq``, with
``J_q = dl/dq`` (8 x 5) the pose columns of the Jacobian of Eq. (32). Only the
part of a length error in the range of J_q can be removed by moving the platform;
the part in its orthogonal complement, the null space of J_q^T (3 dimensions
away from singularities), is geometric inconsistency: the model's 8 lengths of a
pose and the real robot's differ there by attachment-point and home-length
errors, and no pose reconciles them.

The same 3 directions are internal forces: a tension change ``df`` with
``J_q^T df = 0`` exerts no generalised force along x, y, z, psi, theta (the
cable wrench is ``-J^T f``, Eq. 55). One of them is the internal force of the
tension distribution (``-J^T n = 0`` with all 7 columns of Eq. 32); the other two
change only the moments about x and y, which the parallelograms of the pairs
take up as a constraint (the platform stays level; the simulated robot treats
them so). A PID acting on the whole error therefore pushes internal force
wherever the geometry is off: the integral action winds up along the null
space until a cable goes slack or the tension guard trips (with 1 mm of
attachment error the Eq. 65 circle slackened a cable: minimum tension 0 N in
the simulation, 1.4 N with the projection).

Method chosen: the PID of Eq. (60) acts on the projected error

    e_P = P e,   e_dot_P = P e_dot,   P = J_q (J_q^T J_q)^-1 J_q^T = U U^T,   (*)

(U: left singular vectors of J_q; P is the orthogonal projector onto range(J_q)),
and its integral state is projected with the same P every cycle, so that what it
accumulated at one pose does not become internal force at the next. The
internal force is then set by the tension feedforward alone: the tension
distribution's ``f_ff`` (Eq. 60, its null-space part chosen to keep every cable
between f_min and f_max), which the drives realise with their own current loop
(cyclic synchronous torque, CiA 402), i.e. torque feedback at the drive. Why not
the alternatives: a weighted pseudo-inverse metric changes nothing here (the
gains are equal on all cables, r_w equal); estimating the geometry online adds a
model the tension guard cannot check, and the self-calibration
(:mod:`cdpr_kinematics.calibration`) removes the inconsistency offline instead.

P is computed outside the loop: along a trajectory when it is prepared
(:meth:`JointSpaceController.prepare`; every :data:`STRIDE`-th sample, linearly
interpolated in between, since P changes on the time scale of the motion) and once
for a hold pose at engage; the loop interpolates the table rows like the other
reference rows.
"""

from cdpr_kinematics.jacobian import pose_jacobian
from cdpr_kinematics.validation import finite_result, ModelInputError
import numpy as np

__all__ = ['STRIDE', 'identity_projectors', 'range_projectors', 'range_projectors_along']

#: Samples between two exact projectors along a trajectory (10 ms at 1 kHz: at
#: 0.2 m/s the platform moves 2 mm, P changes by ~1e-3 between them).
STRIDE = 10


def range_projectors(q, params):
    """
    Return the projectors onto the range of dl/dq at each pose, Eq. (*) above.

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Poses [m, m, m, rad, rad].
    params : RobotParams
        Model parameters (the controller's).

    Returns
    -------
    ndarray, shape (..., 8, 8)
        Symmetric, idempotent, rank 5 (away from singular poses) [1].

    Raises
    ------
    ModelInputError
        Poses that are not finite real numbers of shape (..., 5), or a Jacobian
        that is not finite.

    """
    jac = pose_jacobian(q, params)                         # (..., 8, 5), Eq. (32)
    # Columns of mixed units (-, m): the range does not depend on their scaling.
    # Q of the reduced QR is an orthonormal basis of it (stacked QR: numpy >= 1.22).
    basis = np.linalg.qr(jac)[0]                           # (..., 8, 5)
    projector = np.matmul(basis, np.swapaxes(basis, -1, -2))
    return finite_result('error projector', projector, ModelInputError)


def range_projectors_along(q, params, stride=STRIDE):
    """
    Return the projectors along a sampled motion: exact every ``stride`` samples.

    Parameters
    ----------
    q : array_like, shape (N, 5)
        Poses of the samples [m, m, m, rad, rad].
    params : RobotParams
        Model parameters.
    stride : int
        Samples between exact projectors (and the last sample); linear
        interpolation in between.

    Returns
    -------
    ndarray, shape (N, 8, 8)

    """
    q = np.asarray(q, dtype=float)
    n = len(q)
    exact = np.unique(np.r_[np.arange(0, n, stride), n - 1])
    projectors = range_projectors(q[exact], params)
    if len(exact) == 1:
        return np.broadcast_to(projectors, (n, 8, 8)).copy()
    index = np.arange(n)
    left = np.minimum(np.searchsorted(exact, index, side='right') - 1, len(exact) - 2)
    frac = ((index - exact[left]) / (exact[left + 1] - exact[left]))[:, None, None]
    return projectors[left] + frac * (projectors[left + 1] - projectors[left])


def identity_projectors(n):
    """Return ``n`` identity matrices, shape (n, 8, 8): no projection."""
    return np.broadcast_to(np.eye(8), (n, 8, 8)).copy()
