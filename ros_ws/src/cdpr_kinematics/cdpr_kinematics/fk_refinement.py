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
Gauss-Newton refinement of a forward-kinematics pose, as one compiled kernel.

Noisy cable lengths have no exact pose; the closed form of
:mod:`cdpr_kinematics.forward_kinematics` gives a starting pose ``q`` that
this module refines to the least-squares pose on all 8 lengths,

    min_q |r(q)|^2,    r(q) = l(q) - l_measured,

with Gauss-Newton steps ``q <- q - dq``, ``(J^T J) dq = J^T r``, where

- ``l_k(q) = |a_k - b_k(psi, theta) - p| + delta_k`` is the (encoder) length
  of cable k, Eq. (9) (midpoints a_k, b_k for a parallel pair, Eq. 30;
  calibrated anchors and length offsets delta_k, zero when nominal);
- ``J = dl/dq`` (8 x 5) holds the pose columns (x, y, z, psi, theta) of the
  Jacobian of Eq. (32): row k is ``-(s_k^T, (b_k x s_k).z, sigma_k (b_k x s_k).z)``
  with the cable direction ``s_k = (a_k - b_k - p) / l_k`` and
  ``sigma_k = d(theta_sub)/d(theta) = -1/2 or +1/2``.

Equations are numbered as in the paper.
The lengths and J are computed with the operations, in the order, of
``inverse_kinematics.cable_lengths`` and ``jacobian.jacobian`` for one pose,
so that they agree with them bitwise. The 5 x 5 normal equations are solved
by an LU factorisation with partial pivoting (what LAPACK dgesv does),
:func:`cdpr_kinematics.small_linalg.solve_in_place`.

Iterations stop when

- the lengths are exact already (every residual <= 1e-14 m): no step;
- the normal matrix is singular or the step not finite;
- a step no longer lowers the cost ``|r|^2`` (the step is then rejected);
- an accepted step is below 1e-6 (m, rad): Gauss-Newton converges linearly
  at a rate ~ residual x curvature (about 1e-3 for 1e-4 m of noise), so the
  error left is ~1e-9, far below the noise that caused the residual;
- ``max_iterations`` steps have been accepted.
"""

import math

from cdpr_kinematics.geometry import actuated_cable_geometry
from cdpr_kinematics.jacobian import lengths_and_jacobian_one, POSE_COLUMNS
from cdpr_kinematics.jit import kernel, kernel_array
from cdpr_kinematics.small_linalg import solve_in_place
import numpy as np

__all__ = ['cable_rows', 'gauss_newton', 'lengths_and_jacobian', 'refine_pose']

STEP_TOLERANCE = 1e-6       # [m, rad] a smaller accepted step ends the iterations
EXACT_TOLERANCE = 1e-14     # [m] residuals this small need no refinement


def cable_rows(params):
    """
    Return the cable constants of ``params`` as the kernels take them (cached).

    Parameters
    ----------
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (8, 9), read-only
        Row k: (a_x, a_y, a_z, 0b_x, 0b_y, 0b_z, delta, sub-platform 0 or 1,
        sigma) of cable k in names.JOINT_NAMES order; a [m] in the base
        frame, 0b [m] in the sub-platform frame (0b_y = 0 when nominal), the
        length offset delta [m], sigma [-] (-1/2 or +1/2); calibration
        included (``ActuatedCableGeometry.row_array``).

    """
    return actuated_cable_geometry(params).row_array


@kernel
def lengths_and_jacobian(q, rows):
    """
    Return the cable lengths (Eq. 9) and dl/dq (pose columns of Eq. 32) at one pose.

    Parameters
    ----------
    q : ndarray, shape (5,)
        Pose (x, y, z, psi, theta) [m, m, m, rad, rad].
    rows : ndarray, shape (8, 9)
        Cable constants, :func:`cable_rows`.

    Returns
    -------
    lengths : ndarray, shape (8,)
        ``l_k = |a_k - b_k - p| + delta_k`` [m].
    jac : ndarray, shape (8, 5)
        ``dl/dq``, columns (x, y, z, psi, theta) [-, -, -, m, m].

    """
    n = rows.shape[0]
    lengths = np.empty(n)
    full = np.empty((n, 7))
    lengths_and_jacobian_one(q, rows, lengths, full)
    jac = np.empty((n, 5))
    for k in range(n):
        for j in range(5):
            jac[k, j] = full[k, POSE_COLUMNS[j]]
    return lengths, jac


@kernel
def _sum_of_squares(v):
    total = 0.0
    for value in v:
        total += value * value
    return total


@kernel
def _normal_step(jac, residual):
    """
    Return (dq, ok): the solution of (J^T J) dq = J^T r, ok False if singular.

    Gaussian elimination with partial pivoting on the 5 x 5 normal matrix
    (:func:`~cdpr_kinematics.small_linalg.solve_in_place`). ``ok`` is False
    for an exactly zero pivot (as LAPACK dgesv reports) or a non-finite step.
    """
    n = jac.shape[1]
    a = np.empty((n, n))
    rhs = np.empty((n, 1))
    for i in range(n):
        for j in range(n):
            total = 0.0
            for k in range(jac.shape[0]):
                total += jac[k, i] * jac[k, j]
            a[i, j] = total
        total = 0.0
        for k in range(jac.shape[0]):
            total += jac[k, i] * residual[k]
        rhs[i, 0] = total
    ok = solve_in_place(a, rhs)
    dq = rhs[:, 0].copy()
    for value in dq:
        if not math.isfinite(value):
            return dq, False
    return dq, ok


@kernel
def gauss_newton(pose, lengths, rows, max_iterations):
    """
    Refine ``pose`` to the least-squares pose of the 8 ``lengths`` (see the module).

    Parameters
    ----------
    pose : ndarray, shape (5,)
        Starting pose (x, y, z, psi, theta) [m, m, m, rad, rad]; not modified.
    lengths : ndarray, shape (8,)
        Measured cable lengths [m].
    rows : ndarray, shape (8, 9)
        Cable constants, :func:`cable_rows`.
    max_iterations : int
        Maximum number of accepted Gauss-Newton steps (0: no refinement).

    Returns
    -------
    pose : ndarray, shape (5,)
        Refined pose [m, m, m, rad, rad] (angles not wrapped).
    residual : ndarray, shape (8,)
        ``l(pose) - lengths`` [m].
    cost : float
        ``|residual|^2`` [m^2].
    iterations : int
        Accepted steps.

    """
    q = pose.copy()
    model, jac = lengths_and_jacobian(q, rows)
    residual = model - lengths
    cost = _sum_of_squares(residual)
    iterations = 0
    if np.max(np.abs(residual)) <= EXACT_TOLERANCE:
        return q, residual, cost, iterations
    while iterations < max_iterations:
        dq, ok = _normal_step(jac, residual)
        if not ok:
            break
        trial = q - dq
        trial_model, trial_jac = lengths_and_jacobian(trial, rows)
        trial_residual = trial_model - lengths
        trial_cost = _sum_of_squares(trial_residual)
        if not trial_cost < cost:
            break
        iterations += 1
        q, residual, cost, jac = trial, trial_residual, trial_cost, trial_jac
        if np.max(np.abs(dq)) < STEP_TOLERANCE:
            break
    return q, residual, cost, iterations


def refine_pose(pose, lengths, params, max_iterations=8):
    """
    Return :func:`gauss_newton` of ``pose`` for the cables of ``params``.

    Parameters
    ----------
    pose : array_like, shape (5,)
        Starting pose [m, m, m, rad, rad].
    lengths : array_like, shape (8,)
        Measured cable lengths [m].
    params : RobotParams
        Robot parameters.
    max_iterations : int
        Maximum number of Gauss-Newton steps (0: residual of ``pose`` only).

    Returns
    -------
    tuple
        (pose (5,), residual (8,), cost [m^2], iterations), see :func:`gauss_newton`.

    """
    return gauss_newton(kernel_array(pose), kernel_array(lengths), cable_rows(params),
                        int(max_iterations))
