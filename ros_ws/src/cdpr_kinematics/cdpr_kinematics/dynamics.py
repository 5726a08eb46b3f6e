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
generalized cable force. Sign (checked physically: the tensions that hold
the platform at the centre against gravity come out positive,
test_tension_distribution): the cable force on the platform is ``+f s`` with
s from platform to base, while ``l_dot = J X_dot`` carries a leading minus
(Eq. 32), so ``Q = -J^T f``. The printed Eq. (34) has ``+f_c . delta l_dot``
on its right side and Eq. (55) ``+J^T f_c``: both have the wrong sign (a
pulling cable does positive work while it shortens).

Corrections to the printed equations, following physics:

- Eq. (57) writes the velocity-product term as a quadratic form ``X_dot^T C
  X_dot`` and keeps only a ``[z]x I`` term; the full vector used here is
  ``c = sum_b m H_c^T (H_c_dot X_dot) + H_w^T (w_b x I_b w_b)`` with
  ``I_b = R I_c R^T``. ``w x I w`` vanishes only for a diagonal I_c, the
  centripetal term only for a centre of mass on the z axis (Table 1: c = 0,
  as the paper assumes in Section 5).
"""

import math

from cdpr_kinematics.geometry import generalized_coordinates
from cdpr_kinematics.jit import kernel, kernel_array
from cdpr_kinematics.validation import as_batch, finite_result, ModelInputError
import numpy as np

__all__ = [
    'body_constants', 'coriolis_vector', 'dynamics_terms', 'gravity_vector', 'mass_matrix',
    'platform_wrench',
]

#: The unused M of a kernel call without it (output argument).
_NO_MATRIX = np.empty((7, 7))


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


def _body_array(params):
    """Return the bodies as rows (mass, sigma, offset, com (3), inertia (9)), cached."""
    array = params.cache.get('dynamics_body_array')
    if array is None:
        array = np.array([(body.mass, body.sigma, body.offset) + body.com
                          + sum(body.inertia, ()) for body in body_constants(params)])
        array.setflags(write=False)
        params.cache['dynamics_body_array'] = array
    return array


def _gravity(params):
    gravity = params.cache.get('gravity_array')
    if gravity is None:
        gravity = np.array(params.g, dtype=float)
        gravity.setflags(write=False)
        params.cache['gravity_array'] = gravity
    return gravity


@kernel
def _terms_one(psi, theta, qd, bodies, gravity, want_m, want_c, m_out, c_out, g_out):
    """
    Fill M (7, 7) if ``want_m``, c (7,) (zeros unless ``want_c``) and G (7,) of one pose.

    The closed-form blocks of Eq. (56)-(58), summed over the bodies (rows of
    ``bodies``: mass, sigma, offset, centre of mass, inertia row-major).
    """
    # Accumulated over the bodies; H_c columns (Eq. 37, 42, 49):
    # e_x, e_y, e_z, col3 = e_x x r, col4 = e_y x r, col5 = z x r, col6 = sigma col5.
    mt = 0.0                                  # total mass
    sx = sy = sz = 0.0                        # sum m r
    k33 = k44 = k55 = k34 = k35 = k45 = 0.0   # sum m col_i . col_j
    s6x = s6y = 0.0                           # sum m sigma col5 (x, y)
    k36 = k46 = k56 = k66 = 0.0
    j0 = j1 = j2 = j3 = j4 = j5 = 0.0         # rotational part: w00 w01 w02 w11 w12 w22
    j60 = j61 = j62 = 0.0                     # sum sigma I_w[:, 2]
    j66 = 0.0
    for i in range(7):
        c_out[i] = 0.0
    for b in range(bodies.shape[0]):
        m, sg, offset = bodies[b, 0], bodies[b, 1], bodies[b, 2]
        cx, cy, cz = bodies[b, 3], bodies[b, 4], bodies[b, 5]
        i00, i01, i02 = bodies[b, 6], bodies[b, 7], bodies[b, 8]
        i10, i11, i12 = bodies[b, 9], bodies[b, 10], bodies[b, 11]
        i22 = bodies[b, 14]
        a = psi + sg * theta + offset
        co, si = math.cos(a), math.sin(a)
        rx, ry, rz = co * cx - si * cy, si * cx + co * cy, cz
        mt += m
        sx += m * rx
        sy += m * ry
        sz += m * rz
        s6x -= m * sg * ry
        s6y += m * sg * rx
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
            j0 += w00
            j1 += w01
            j2 += w02
            j3 += w11
            j4 += w12
            j5 += i22
            j60 += sg * w02
            j61 += sg * w12
            j62 += sg * i22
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
    if want_m:
        # Eq. (56): m H_c^T H_c + H_w^T I_w H_w, summed over the bodies.
        rows = (
            (mt, 0.0, 0.0, 0.0, sz, -sy, s6x),
            (0.0, mt, 0.0, -sz, 0.0, sx, s6y),
            (0.0, 0.0, mt, sy, -sx, 0.0, 0.0),
            (0.0, -sz, sy, k33 + j0, k34 + j1, k35 + j2, k36 + j60),
            (sz, 0.0, -sx, k34 + j1, k44 + j3, k45 + j4, k46 + j61),
            (-sy, sx, 0.0, k35 + j2, k45 + j4, k55 + j5, k56 + j62),
            (s6x, s6y, 0.0, k36 + j60, k46 + j61, k56 + j62, k66 + j66),
        )
        for i in range(7):
            for j in range(7):
                m_out[i, j] = rows[i][j]
    # Eq. (58): G = -sum m H_c^T g; col3 . g = (e_x x r) . g etc.
    gx, gy, gz = gravity[0], gravity[1], gravity[2]
    g_out[0] = -mt * gx
    g_out[1] = -mt * gy
    g_out[2] = -mt * gz
    g_out[3] = -(-sz * gy + sy * gz)
    g_out[4] = -(sz * gx - sx * gz)
    g_out[5] = -(-sy * gx + sx * gy)
    g_out[6] = -(s6x * gx + s6y * gy)


def _terms_single(q, qd, params, want_m=True):
    """
    Return (M, c, G) of one pose, arrays (7, 7), (7,), (7,), by the compiled kernel.

    ``q`` and ``qd`` are float arrays of shape (5,); ``qd=None``: at rest (c = 0).
    ``M`` is None unless ``want_m``.
    """
    m_out = np.empty((7, 7)) if want_m else _NO_MATRIX
    c_out = np.empty(7)
    g_out = np.empty(7)
    _terms_one(float(q[3]), float(q[4]), np.zeros(5) if qd is None else kernel_array(qd),
               _body_array(params), _gravity(params), want_m, qd is not None, m_out, c_out,
               g_out)
    return (m_out if want_m else None), c_out, g_out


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


def _finite(terms):
    """Raise ModelInputError if M, c or G overflowed (huge rates); return them."""
    for name, value in zip(('mass matrix M', 'velocity products c', 'gravity G'), terms):
        if value is not None:
            finite_result(name, value, ModelInputError)
    return terms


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
        return finite_result('mass matrix M', _terms_single(q, None, params)[0], ModelInputError)
    return finite_result('mass matrix M', _terms_batch(q, np.zeros_like(q), params)[0],
                         ModelInputError)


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
        return finite_result('velocity products c',
                             _terms_single(q, qd, params, want_m=False)[1], ModelInputError)
    return finite_result('velocity products c', _terms_batch(q, qd, params)[1], ModelInputError)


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
        return finite_result('gravity G', _terms_single(q, None, params, want_m=False)[2],
                             ModelInputError)
    return finite_result('gravity G', _terms_batch(q, np.zeros_like(q), params)[2],
                         ModelInputError)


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
        return _finite(_terms_single(q, qd, params))
    return _finite(_terms_batch(q, qd, params))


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
    return finite_result('platform wrench',
                         np.einsum('...ij,...j->...i', m_out, xdd) + c_out + g_out,
                         ModelInputError)
