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
Inverse kinematics of the Schoenflies CDPR, Eq. (9), at position, velocity, acceleration level.

Actuated cable order (names.JOINT_NAMES): ``l1, l2, l3, l4, l13, l23, l33, l43``
(Eq. 8); ``l_i = l_i1 = l_i2`` for the parallel pairs. Every function accepts
a single pose ``(5,)`` or a batch ``(..., 5)``; a whole trajectory is one call.
A single pose takes a scalar fast path (no small-array numpy overhead).

With calibration offsets (:mod:`cdpr_kinematics.params`) the anchors are
the calibrated ones and :func:`cable_lengths` returns the encoder lengths
``|a_k - p - R_z(theta_sub(k)) 0b_k| + delta_k``; the physical lengths, unit
vectors and rates are geometric (delta_k is a constant offset: it changes
no rate and no direction).
"""

import math

from cdpr_kinematics.geometry import (
    actuated_cable_geometry, platform_attachment_points, subplatform_angles)
from cdpr_kinematics.validation import as_batch, finite_result, ModelInputError
import numpy as np

__all__ = [
    'actuated_cable_rates', 'actuated_cable_vectors', 'cable_accelerations', 'cable_lengths',
    'cable_unit_vectors',
    'cable_velocities', 'physical_cable_lengths',
]


def _lengths_single(q, rows, calibrated):
    x, y, z, psi, theta = q
    t1 = psi - 0.5 * theta
    t2 = psi + 0.5 * theta
    if not (math.isfinite(t1) and math.isfinite(t2)):      # finite psi, theta can overflow
        raise ModelInputError('sub-platform angles psi -+ theta/2 overflow: psi = %r, '
                              'theta = %r' % (psi, theta))
    cs = ((math.cos(t1), math.sin(t1)), (math.cos(t2), math.sin(t2)))
    out = []
    if not calibrated:
        # Nominal: 0b_y = 0 and delta = 0 (the operations of the kernel with those zeros).
        for ax, ay, az, bx, _, bz, _, sub, _ in rows:
            c, s = cs[sub]
            dx = ax - x - bx * c
            dy = ay - y - bx * s
            dz = az - z - bz
            out.append(math.sqrt(dx * dx + dy * dy + dz * dz))
        return out
    for ax, ay, az, bx0, by0, bz, delta, sub, _ in rows:
        c, s = cs[sub]
        bx = bx0 * c - by0 * s                                  # Eq. (3)
        by = bx0 * s + by0 * c
        dx = ax - x - bx
        dy = ay - y - by
        dz = az - z - bz
        out.append(math.sqrt(dx * dx + dy * dy + dz * dz) + delta)
    return out


def actuated_cable_vectors(q, params):
    """
    Return the cable vectors d = a - b - p and the rotated anchors b of the 8 actuated cables.

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Pose [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    d : ndarray, shape (..., 8, 3)
        ``a_k - b_k - p`` [m], pointing from the platform to the base (Eq. 9).
    b : ndarray, shape (..., 8, 3)
        ``b_k = R_z(theta_sub) 0b_k`` relative to P [m] (Eq. 3; pairs: midpoint).

    """
    q = as_batch('pose q', q, (5,))
    geo = actuated_cable_geometry(params)
    theta1, theta2 = subplatform_angles(q[..., 3], q[..., 4])
    angles = np.stack([theta1, theta2], axis=-1)[..., geo.sub]     # (..., 8)
    c, s = np.cos(angles), np.sin(angles)
    b = np.empty(q.shape[:-1] + (8, 3))
    if geo.planar:
        b[..., 0] = geo.b_local[:, 0] * c
        b[..., 1] = geo.b_local[:, 0] * s
    else:
        b[..., 0] = geo.b_local[:, 0] * c - geo.b_local[:, 1] * s
        b[..., 1] = geo.b_local[:, 0] * s + geo.b_local[:, 1] * c
    b[..., 2] = geo.b_local[:, 2]
    d = geo.a - b - q[..., None, :3]
    return d, b


def cable_lengths(q, params):
    """
    Return the 8 actuated cable lengths, Eq. (9) (encoder lengths: plus delta_k).

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Pose (x, y, z, psi, theta) [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (..., 8)
        ``(l1, l2, l3, l4, l13, l23, l33, l43)`` [m]: ``|a_k - b_k - p| + delta_k``
        (delta_k = ``params.length_offsets``, zero when nominal).

    Raises
    ------
    ModelInputError
        Wrong shape or non-finite pose.

    """
    q = as_batch('pose q', q, (5,))
    geo = actuated_cable_geometry(params)
    if q.ndim == 1:
        out = _lengths_single(q.tolist(), geo.rows, geo.calibrated)
        return np.array(finite_result('cable lengths', out, ModelInputError))
    # Batched kernel on (..., 8) component arrays (cheaper than (..., 8, 3) norms).
    theta1, theta2 = subplatform_angles(q[..., 3], q[..., 4])
    c = np.stack([np.cos(theta1), np.cos(theta2)], axis=-1)[..., geo.sub]
    s = np.stack([np.sin(theta1), np.sin(theta2)], axis=-1)[..., geo.sub]
    bx = geo.b_local[:, 0]
    dx = geo.a[:, 0] - q[..., 0:1]
    dx -= bx * c
    dy = geo.a[:, 1] - q[..., 1:2]
    dy -= bx * s
    if not geo.planar:                                   # calibrated 0b_y, Eq. (3)
        by = geo.b_local[:, 1]
        dx += by * s
        dy -= by * c
    dz = (geo.a[:, 2] - geo.b_local[:, 2]) - q[..., 2:3]
    dx *= dx
    dy *= dy
    dz *= dz
    dx += dy
    dx += dz
    lengths = np.sqrt(dx, out=dx)
    if geo.calibrated:
        lengths += geo.delta
    return finite_result('cable lengths', lengths, ModelInputError)


def physical_cable_lengths(q, params):
    """
    Return the lengths of all 12 physical cables l_ij, Eq. (9).

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Pose [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (..., 4, 3)
        ``l[..., i-1, j-1]`` [m]; ``l_i1 = l_i2`` for every Schoenflies pose.
        Geometric lengths of the calibrated anchors (no length offsets
        delta_k: those belong to the encoders of the actuated cables).

    """
    q = as_batch('pose q', q, (5,))
    geo = actuated_cable_geometry(params)
    b = platform_attachment_points(q, params)
    d = geo.a_all - b - q[..., None, None, :3]
    return finite_result('physical cable lengths', np.sqrt(np.sum(d * d, axis=-1)),
                         ModelInputError)


def cable_unit_vectors(q, params):
    """
    Return the unit vectors s_ij = (a_ij - b_ij - p) / l_ij of the 12 cables.

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Pose [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (..., 4, 3, 3)
        ``s[..., i-1, j-1, :]`` [-], pointing from B_ij to A_ij (the direction
        of the cable force on the platform).

    """
    q = as_batch('pose q', q, (5,))
    geo = actuated_cable_geometry(params)
    b = platform_attachment_points(q, params)
    d = geo.a_all - b - q[..., None, None, :3]
    # A length that overflows would give a unit vector of 0 (finite, wrong).
    length = finite_result('cable lengths', np.sqrt(np.sum(d * d, axis=-1, keepdims=True)),
                           ModelInputError)
    return d / length


def actuated_cable_rates(q, qd, params):
    """
    Return the vectors and rates of the 8 actuated cables.

    Returns
    -------
    d, b : ndarray, shape (..., 8, 3)
        Cable vectors a - b - p and rotated anchors b [m].
    length : ndarray, shape (..., 8)
        Cable lengths [m].
    s : ndarray, shape (..., 8, 3)
        Unit vectors [-].
    ddot, bdot : ndarray, shape (..., 8, 3)
        Rates of d and b [m/s].
    w : ndarray, shape (..., 8)
        Angular rate of the cable's sub-platform about z [rad/s].

    """
    geo = actuated_cable_geometry(params)
    d, b = actuated_cable_vectors(q, params)
    length = finite_result('cable lengths', np.sqrt(np.sum(d * d, axis=-1)), ModelInputError)
    s = d / length[..., None]
    # Angular rate of each cable's sub-platform about z: psi_dot + sigma theta_dot.
    w = qd[..., 3:4] + geo.sigma * qd[..., 4:5]                    # (..., 8)
    bdot = np.empty_like(b)
    bdot[..., 0] = -w * b[..., 1]
    bdot[..., 1] = w * b[..., 0]
    bdot[..., 2] = 0.0
    ddot = -qd[..., None, :3] - bdot
    return d, b, length, s, ddot, bdot, w


def cable_velocities(q, qd, params):
    """
    Return the actuated cable velocities l_dot = J X_dot, Eq. (31)-(32).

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
    ndarray, shape (..., 8)
        [m/s], positive = cable getting longer.

    """
    q = as_batch('pose q', q, (5,))
    qd = as_batch('pose rate qd', qd, (5,))
    _, _, _, s, ddot, _, _ = actuated_cable_rates(q, qd, params)
    return finite_result('cable velocities', np.sum(s * ddot, axis=-1), ModelInputError)


def cable_accelerations(q, qd, qdd, params):
    """
    Return the actuated cable accelerations l_ddot = J X_ddot + J_dot X_dot.

    Computed directly from the time derivatives of Eq. (9):
    ``l_ddot = s . d_ddot + (|d_dot|^2 - l_dot^2) / l`` with ``d = a - b - p``.

    Parameters
    ----------
    q, qd, qdd : array_like, shape (..., 5)
        Pose [m, rad], its rates [m/s, rad/s] and accelerations [m/s^2, rad/s^2].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (..., 8)
        [m/s^2].

    """
    q = as_batch('pose q', q, (5,))
    qd = as_batch('pose rate qd', qd, (5,))
    qdd = as_batch('pose acceleration qdd', qdd, (5,))
    geo = actuated_cable_geometry(params)
    _, b, length, s, ddot, _, w = actuated_cable_rates(q, qd, params)
    wd = qdd[..., 3:4] + geo.sigma * qdd[..., 4:5]
    # b_ddot = wd z x b + w z x (w z x b) = wd z x b - w^2 (b_x, b_y, 0).
    bddot = np.empty_like(b)
    bddot[..., 0] = -wd * b[..., 1] - w * w * b[..., 0]
    bddot[..., 1] = wd * b[..., 0] - w * w * b[..., 1]
    bddot[..., 2] = 0.0
    dddot = -qdd[..., None, :3] - bddot
    ldot = np.sum(s * ddot, axis=-1)
    return finite_result(
        'cable accelerations',
        np.sum(s * dddot, axis=-1) + (np.sum(ddot * ddot, axis=-1) - ldot * ldot) / length,
        ModelInputError)
