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
Jacobian of the Schoenflies CDPR, Eq. (24)-(32), and its time derivative.

``l_dot = J X_dot`` with ``X_dot = (x_dot, y_dot, z_dot, w_x, w_y, psi_dot, theta_dot)``
(Eq. 24; w_x = w_y = 0 for Schoenflies motion, but the columns are kept).
Row k of J, as printed in Eq. (32) with its leading minus::

    J_k = -[ s_k^T, (b_k x s_k)^T, sigma_k (b_k x s_k) . z ]

with ``sigma = -1/2`` on sub-platform 1 (i in {1, 3}) and ``+1/2`` on
sub-platform 2 (Eq. 26-27), ``s_k`` pointing from the platform to the base.
Hence the cable wrench on the platform is ``-J^T f``: cable k pulls the platform
with ``+f_k s_k``, towards the base, while Eq. (32) carries the leading minus (the
sign and the printed Eq. 55's: :mod:`cdpr_kinematics.dynamics`).

Note: Eq. (30) prints ``(b_3 x s_4)`` in the row of l4; that is a typo for
``(b_4 x s_4)`` (Eq. 32 has it right, and so does this code).

With calibration offsets (:mod:`cdpr_kinematics.params`) ``b_k`` is the
rotated calibrated anchor ``R_z(theta_sub) 0b_k`` (with its y component) and
``s_k`` the direction to the calibrated a_k; the rows keep the form of
Eq. (32), since ``d b_k / d theta = sigma_k z x b_k`` for any 0b_k. The length
offsets delta_k do not enter J (they are constant).
"""

import math

from cdpr_kinematics.geometry import (
    actuated_cable_geometry, platform_attachment_points)
from cdpr_kinematics.inverse_kinematics import actuated_cable_rates, actuated_cable_vectors
from cdpr_kinematics.jit import kernel, kernel_array
from cdpr_kinematics.validation import as_batch, finite_result, ModelInputError
import numpy as np

__all__ = ['jacobian', 'jacobian_dot', 'pose_jacobian', 'physical_cable_jacobian',
           'POSE_COLUMNS']

#: Columns of X (Eq. 7) that are pose coordinates (x, y, z, psi, theta).
POSE_COLUMNS = (0, 1, 2, 5, 6)


@kernel
def lengths_and_jacobian_one(q, rows, lengths, out):
    """
    Fill the cable lengths (8,) (Eq. 9) and J (8, 7) (Eq. 32) of one pose.

    ``rows`` as ``ActuatedCableGeometry.row_array``: (a_x, a_y, a_z, 0b_x,
    0b_y, 0b_z, delta, sub-platform 0 or 1, sigma) per cable. The operations
    of ``inverse_kinematics.cable_lengths`` in the same order (bitwise the
    same lengths); forward kinematics refines with the same kernel.
    ``lengths`` are the encoder lengths ``|a_k - b_k - p| + delta_k``; J is
    dl/dX of the geometric part (delta_k is constant). With 0b_y = 0 and
    delta = 0 (nominal) every product with them is an exact zero, so the
    results are those of the planar formulas to the bit.
    """
    x, y, z, psi, theta = q[0], q[1], q[2], q[3], q[4]
    t1 = psi - 0.5 * theta                                      # Eq. (4)-(5)
    t2 = psi + 0.5 * theta
    c1, s1, c2, s2 = math.cos(t1), math.sin(t1), math.cos(t2), math.sin(t2)
    for k in range(rows.shape[0]):
        ax, ay, az = rows[k, 0], rows[k, 1], rows[k, 2]
        bx0, by0, bz, delta = rows[k, 3], rows[k, 4], rows[k, 5], rows[k, 6]
        sub, sigma = rows[k, 7], rows[k, 8]
        c, s = (c1, s1) if sub == 0.0 else (c2, s2)
        bx = bx0 * c - by0 * s                                  # b_k rotated, Eq. (3)
        by = bx0 * s + by0 * c
        dx = ax - x - bx                                        # a_k - b_k - p, Eq. (9)
        dy = ay - y - by
        dz = az - z - bz
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        lengths[k] = length + delta
        inv = 1.0 / length
        sx, sy, sz = dx * inv, dy * inv, dz * inv               # s_k
        mx = by * sz - bz * sy                                  # b_k x s_k
        my = bz * sx - bx * sz
        mz = bx * sy - by * sx
        out[k, 0], out[k, 1], out[k, 2] = -sx, -sy, -sz
        out[k, 3], out[k, 4], out[k, 5] = -mx, -my, -mz
        out[k, 6] = -sigma * mz


def _rows_from_vectors(s, b, sigma):
    m = np.cross(b, s)
    out = np.empty(s.shape[:-1] + (7,))
    out[..., 0:3] = -s
    out[..., 3:6] = -m
    out[..., 6] = -sigma * m[..., 2]
    return out


def jacobian(q, params):
    """
    Return the Jacobian J with l_dot = J X_dot, Eq. (32).

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Pose [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (..., 8, 7)
        Rows in names.JOINT_NAMES order; columns (x, y, z, w_x, w_y, psi,
        theta); [-] in the translational columns, [m] in the others.

    """
    q = as_batch('pose q', q, (5,))
    geo = actuated_cable_geometry(params)
    if q.ndim == 1:
        out = np.empty((8, 7))
        lengths = np.empty(8)
        lengths_and_jacobian_one(kernel_array(q), geo.row_array, lengths, out)
        # An overflowing length gives unit vectors of 0 (finite, but wrong) or NaN;
        # with finite lengths every row is (unit vector, bounded moment arm).
        finite_result('cable lengths', lengths, ModelInputError)
        return out
    d, b = actuated_cable_vectors(q, params)
    length = finite_result('cable lengths', np.sqrt(np.sum(d * d, axis=-1, keepdims=True)),
                           ModelInputError)
    return finite_result('Jacobian J', _rows_from_vectors(d / length, b, geo.sigma),
                         ModelInputError)


def pose_jacobian(q, params):
    """
    Return dl/dq, the columns of J for the pose coordinates (x, y, z, psi, theta).

    Returns
    -------
    ndarray, shape (..., 8, 5)
        ``l_dot = pose_jacobian(q) q_dot`` [-, m].

    """
    return jacobian(q, params)[..., POSE_COLUMNS]


def jacobian_dot(q, qd, params):
    """
    Return the time derivative of J along the motion (q, qd).

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Pose [m, m, m, rad, rad].
    qd : array_like, shape (..., 5)
        Pose rates [m/s, m/s, m/s, rad/s, rad/s].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (..., 8, 7)
        ``J_dot``, so that ``l_ddot = J X_ddot + J_dot X_dot`` [1/s, m/s].

    """
    q = as_batch('pose q', q, (5,))
    qd = as_batch('pose rate qd', qd, (5,))
    geo = actuated_cable_geometry(params)
    _, b, length, s, ddot, bdot, _ = actuated_cable_rates(q, qd, params)
    sdot = (ddot - s * np.sum(s * ddot, axis=-1, keepdims=True)) / length[..., None]
    mdot = np.cross(bdot, s) + np.cross(b, sdot)
    out = np.empty(s.shape[:-1] + (7,))
    out[..., 0:3] = -sdot
    out[..., 3:6] = -mdot
    out[..., 6] = -geo.sigma * mdot[..., 2]
    return finite_result('J_dot', out, ModelInputError)


def physical_cable_jacobian(q, params):
    """
    Return the Jacobian of the 12 physical cable lengths, l_ij_dot = J12 X_dot.

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Pose [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (..., 12, 7)
        Rows l_11, l_12, l_13, l_21, ... (i-major, names.PHYSICAL_CABLE_NAMES);
        row ``-[s_ij, b_ij x s_ij, sigma_i (b_ij x s_ij) . z]`` (Eq. 29-30 per cable).
        For a simulator with per-cable tensions: the wrench is ``-J12^T f12``.

    """
    q = as_batch('pose q', q, (5,))
    geo = actuated_cable_geometry(params)
    b = platform_attachment_points(q, params)
    d = geo.a_all - b - q[..., None, None, :3]
    s = d / finite_result('cable lengths', np.sqrt(np.sum(d * d, axis=-1, keepdims=True)),
                          ModelInputError)
    sigma = np.repeat(np.array([-0.5, 0.5, -0.5, 0.5]), 3)
    rows = _rows_from_vectors(s.reshape(s.shape[:-3] + (12, 3)),
                              b.reshape(b.shape[:-3] + (12, 3)), sigma)
    return finite_result('physical cable Jacobian', rows, ModelInputError)
