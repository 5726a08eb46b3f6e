# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Rigid-body dynamics of the moving platform, Eq. (34)-(58).

Three bodies: sub-platform 1 (angle theta1), sub-platform 2 (theta2) and the
end-effector (phi), each with mass m, centre of mass c and inertia I_c in its
own frame (Table 1; off-axis centres of mass and full inertia matrices are
supported). Generalized velocity ``X_dot = (p_dot, w_x, w_y, psi_dot,
theta_dot)`` (Eq. 24); body b rotates with ``w_b = (w_x, w_y, psi_dot +
sigma_b theta_dot)`` with ``sigma = (-1/2, +1/2, eta - 1/2)`` (Eq. 26-28, 39,
46, 53). Per body (Eq. 37, 42, 49 and 39, 46, 53)::

    H_c = [E3, -[r]x, -sigma [r]x z],   H_w = [0, E3, sigma z],   r = R_z c

and the equation of motion is ``M X_ddot + c + G = Q`` where Q is the
generalized cable force. Sign (design notes Sec. 4): the cable force on the
platform is ``+f s`` with s from platform to base, while ``l_dot = J X_dot``
carries a leading minus (Eq. 32), so ``Q = -J^T f``. The printed Eq. (34) has
``+f_c . delta l_dot`` on its right side and Eq. (55) ``+J^T f_c``: both have
the wrong sign (a pulling cable does positive work while it shortens).

Corrections to the printed equations, following physics:

- Eq. (57) writes the velocity-product term as a quadratic form ``X_dot^T C
  X_dot`` and keeps only a ``[z]x I`` term; the full vector used here is
  ``c = sum_b m H_c^T (H_c_dot X_dot) + H_w^T (w_b x I_b w_b)`` with
  ``I_b = R I_c R^T``. ``w x I w`` vanishes only for a diagonal I_c, the
  centripetal term only for a centre of mass on the z axis (Table 1: c = 0,
  as the paper assumes in Section 5).
"""

import math

from cdpr_kinematics._validation import as_batch
from cdpr_kinematics.geometry import generalized_coordinates
import numpy as np

__all__ = [
    'body_constants', 'coriolis_vector', 'dynamics_terms', 'gravity_vector', 'mass_matrix',
    'platform_wrench',
]


class _Body:
    __slots__ = ('mass', 'com', 'inertia', 'sigma', 'offset', 'psi_gain')

    def __init__(self, mass, com, inertia, sigma, offset):
        self.mass = float(mass)
        self.com = tuple(float(v) for v in com)
        self.inertia = tuple(tuple(float(v) for v in row) for row in inertia)
        self.sigma = float(sigma)     # d(angle)/d(theta)
        self.offset = float(offset)   # angle = psi + sigma theta + offset


def body_constants(params):
    """
    Return the cached per-body constants (mass, COM, inertia, angle law) of ``params``.

    Angles: ``theta1 = psi - theta/2``, ``theta2 = psi + theta/2`` (Eq. 4-5),
    ``phi = psi + (eta - 1/2) theta + (phi0 - theta10) - eta (theta20 - theta10)`` (Eq. 6).
    """
    bodies = params.cache.get('dynamics_bodies')
    if bodies is None:
        phi_offset = (params.phi0 - params.theta10) - params.eta * (
            params.theta20 - params.theta10)
        bodies = (
            _Body(params.m_p1, params.c_p1, params.I_c1, -0.5, 0.0),
            _Body(params.m_p2, params.c_p2, params.I_c2, 0.5, 0.0),
            _Body(params.m_ee, params.c_ee, params.I_ce, params.eta - 0.5, phi_offset),
        )
        params.cache['dynamics_bodies'] = bodies
    return bodies


def _terms_single(q, qd, qdd, params, want_m, want_c, want_g):
    """Return (M, c, G) as nested lists for one pose: scalar fast path, closed-form blocks."""
    psi, theta = q[3], q[4]
    gx, gy, gz = params.cache.get('gravity_tuple') or params.cache.setdefault(
        'gravity_tuple', tuple(float(v) for v in params.g))
    # Accumulated over the bodies; H_c columns (Eq. 37, 42, 49):
    # e_x, e_y, e_z, col3 = e_x x r, col4 = e_y x r, col5 = z x r, col6 = sigma col5.
    mt = 0.0                                  # total mass
    sx = sy = sz = 0.0                        # sum m r
    k33 = k44 = k55 = k34 = k35 = k45 = 0.0   # sum m col_i . col_j
    s6x = s6y = 0.0                           # sum m sigma col5 (x, y)
    k36 = k46 = k56 = k66 = 0.0
    j = [0.0] * 6                             # rotational part: w00 w01 w02 w11 w12 w22
    j6 = [0.0, 0.0, 0.0]                      # sum sigma I_w[:, 2]
    j66 = 0.0
    c_out = [0.0] * 7
    for body in body_constants(params):
        m, sg = body.mass, body.sigma
        a = psi + sg * theta + body.offset
        co, si = math.cos(a), math.sin(a)
        cx, cy, cz = body.com
        rx, ry, rz = co * cx - si * cy, si * cx + co * cy, cz
        mt += m
        sx += m * rx
        sy += m * ry
        sz += m * rz
        s6x -= m * sg * ry
        s6y += m * sg * rx
        if want_m or want_c:
            (i00, i01, i02), (i10, i11, i12), (_, _, i22) = body.inertia
            # I_w = R I_c R^T (Eq. 36, 45, 52) for a rotation about z.
            t00 = co * i00 - si * i10
            t01 = co * i01 - si * i11
            t10 = si * i00 + co * i10
            t11 = si * i01 + co * i11
            w00 = t00 * co - t01 * si
            w01 = t00 * si + t01 * co
            w11 = t10 * si + t11 * co
            w02 = co * i02 - si * i12
            w12 = si * i02 + co * i12
        if want_m:
            xx, yy, zz = rx * rx, ry * ry, rz * rz
            k33 += m * (yy + zz)
            k44 += m * (xx + zz)
            k55 += m * (xx + yy)
            k34 -= m * rx * ry
            k35 -= m * rx * rz
            k45 -= m * ry * rz
            k36 -= m * sg * rx * rz
            k46 -= m * sg * ry * rz
            k56 += m * sg * (xx + yy)
            k66 += m * sg * sg * (xx + yy)
            j[0] += w00
            j[1] += w01
            j[2] += w02
            j[3] += w11
            j[4] += w12
            j[5] += i22
            j6[0] += sg * w02
            j6[1] += sg * w12
            j6[2] += sg * i22
            j66 += sg * sg * i22
        if want_c:
            om = qd[3] + sg * qd[4]
            om2 = om * om
            # H_c_dot X_dot = w x (w x r) = -om^2 (r_x, r_y, 0) for w = om z;
            # H_c^T of it, plus H_w^T (w x I_w w) with w x I_w w = om^2 (-I_yz, I_xz, 0).
            ax, ay = -om2 * rx, -om2 * ry
            c_out[0] += m * ax
            c_out[1] += m * ay
            c_out[3] += m * (-rz * ay) - om2 * w12
            c_out[4] += m * (rz * ax) + om2 * w02
            c_out[5] += m * (-ry * ax + rx * ay)
            c_out[6] += m * sg * (-ry * ax + rx * ay)
    m_out = None
    if want_m:
        # Eq. (56): m H_c^T H_c + H_w^T I_w H_w, summed over the bodies.
        m03, m04, m05 = 0.0, sz, -sy          # row x: col3..col5 x-components
        m13, m14, m15 = -sz, 0.0, sx
        m23, m24, m25 = sy, -sx, 0.0
        m_out = [
            [mt, 0.0, 0.0, m03, m04, m05, s6x],
            [0.0, mt, 0.0, m13, m14, m15, s6y],
            [0.0, 0.0, mt, m23, m24, m25, 0.0],
            [m03, m13, m23, k33 + j[0], k34 + j[1], k35 + j[2], k36 + j6[0]],
            [m04, m14, m24, k34 + j[1], k44 + j[3], k45 + j[4], k46 + j6[1]],
            [m05, m15, m25, k35 + j[2], k45 + j[4], k55 + j[5], k56 + j6[2]],
            [s6x, s6y, 0.0, k36 + j6[0], k46 + j6[1], k56 + j6[2], k66 + j66],
        ]
    g_out = None
    if want_g:
        # Eq. (58): G = -sum m H_c^T g; col3 . g = (e_x x r) . g etc.
        g_out = [-mt * gx, -mt * gy, -mt * gz,
                 -(-sz * gy + sy * gz), -(sz * gx - sx * gz), -(-sy * gx + sx * gy),
                 -(s6x * gx + s6y * gy)]
    return m_out, c_out, g_out


def _terms_batch(q, qd, params):
    """Return (M, c, G), shapes (..., 7, 7), (..., 7), (..., 7), vectorised."""
    shape = np.broadcast_shapes(q.shape, qd.shape)[:-1]
    m_out = np.zeros(shape + (7, 7))
    c_out = np.zeros(shape + (7,))
    g_out = np.zeros(shape + (7,))
    g = np.asarray(params.g, dtype=float)
    for body in body_constants(params):
        m, sg = body.mass, body.sigma
        a = q[..., 3] + sg * q[..., 4] + body.offset
        rot = np.zeros(a.shape + (3, 3))
        co, si = np.cos(a), np.sin(a)
        rot[..., 0, 0] = co
        rot[..., 0, 1] = -si
        rot[..., 1, 0] = si
        rot[..., 1, 1] = co
        rot[..., 2, 2] = 1.0
        r = rot @ np.asarray(body.com)                             # (..., 3)
        iw = rot @ np.asarray(body.inertia) @ np.swapaxes(rot, -1, -2)
        hc = np.zeros(a.shape + (3, 7))
        hc[..., 0, 0] = hc[..., 1, 1] = hc[..., 2, 2] = 1.0
        # -[r]x
        hc[..., 0, 4] = r[..., 2]
        hc[..., 0, 5] = -r[..., 1]
        hc[..., 1, 3] = -r[..., 2]
        hc[..., 1, 5] = r[..., 0]
        hc[..., 2, 3] = r[..., 1]
        hc[..., 2, 4] = -r[..., 0]
        hc[..., 0, 6] = -sg * r[..., 1]
        hc[..., 1, 6] = sg * r[..., 0]
        hw = np.zeros((3, 7))
        hw[:, 3:6] = np.eye(3)
        hw[2, 6] = sg
        hct = np.swapaxes(hc, -1, -2)
        m_out += m * (hct @ hc) + hw.T @ iw @ hw                   # Eq. (56)
        om = qd[..., 3] + sg * qd[..., 4]
        om2 = (om * om)[..., None]
        acc = np.zeros(om.shape + (3,))
        acc[..., 0:2] = -om2 * r[..., 0:2]
        gyro = np.zeros(om.shape + (3,))
        gyro[..., 0] = -om2[..., 0] * iw[..., 1, 2]
        gyro[..., 1] = om2[..., 0] * iw[..., 0, 2]
        c_out += m * np.einsum('...ji,...j->...i', hc, acc) + gyro @ hw
        g_out -= m * np.einsum('...ji,j->...i', hc, g)            # Eq. (58)
    return m_out, c_out, g_out


def _pose(q):
    return as_batch('pose q', q, (5,))


def mass_matrix(q, params):
    """
    Return the mass matrix M(X), Eq. (56).

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Pose [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (..., 7, 7)
        Symmetric positive definite [kg, kg m, kg m^2].

    """
    q = _pose(q)
    if q.ndim == 1:
        return np.array(_terms_single(q.tolist(), None, None, params, True, False, False)[0])
    return _terms_batch(q, np.zeros_like(q), params)[0]


def coriolis_vector(q, qd, params):
    """
    Return the full velocity-product vector c(X, X_dot) (Eq. 57, corrected).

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
    ndarray, shape (..., 7)
        [N, N, N, N m, N m, N m, N m]; satisfies ``X_dot . c = X_dot . M_dot X_dot / 2``.

    """
    q = _pose(q)
    qd = as_batch('pose rate qd', qd, (5,))
    if q.ndim == 1 and qd.ndim == 1:
        return np.array(_terms_single(q.tolist(), qd.tolist(), None, params,
                                      False, True, False)[1])
    return _terms_batch(q, qd, params)[1]


def gravity_vector(q, params):
    """
    Return the gravity vector G(X) = -sum m H_c^T g, Eq. (58).

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Pose [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (..., 7)
        [N, N, N, N m, N m, N m, N m]; G[2] = total weight for g = (0, 0, -g).

    """
    q = _pose(q)
    if q.ndim == 1:
        return np.array(_terms_single(q.tolist(), None, None, params, False, False, True)[2])
    return _terms_batch(q, np.zeros_like(q), params)[2]


def dynamics_terms(q, qd, params):
    """
    Return (M, c, G) in one call (shares the trigonometry).

    Parameters
    ----------
    q, qd : array_like, shape (..., 5)
        Pose [m, rad] and pose rates [m/s, rad/s].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    M : ndarray, shape (..., 7, 7)
    c : ndarray, shape (..., 7)
    G : ndarray, shape (..., 7)

    """
    q = _pose(q)
    qd = as_batch('pose rate qd', qd, (5,))
    if q.ndim == 1 and qd.ndim == 1:
        m_out, c_out, g_out = _terms_single(q.tolist(), qd.tolist(), None, params,
                                            True, True, True)
        return np.array(m_out), np.array(c_out), np.array(g_out)
    return _terms_batch(q, qd, params)


def platform_wrench(q, qd, qdd, params):
    """
    Return the generalized force the cables must supply, M X_ddot + c + G (Eq. 55).

    The tensions then solve ``-J^T f = platform_wrench`` (see module doc for
    the sign).

    Parameters
    ----------
    q, qd, qdd : array_like, shape (..., 5)
        Pose [m, rad], rates [m/s, rad/s], accelerations [m/s^2, rad/s^2].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (..., 7)
        [N, N, N, N m, N m, N m, N m].

    """
    qdd = as_batch('pose acceleration qdd', qdd, (5,))
    m_out, c_out, g_out = dynamics_terms(q, qd, params)
    xdd = generalized_coordinates(qdd)
    return np.einsum('...ij,...j->...i', m_out, xdd) + c_out + g_out
