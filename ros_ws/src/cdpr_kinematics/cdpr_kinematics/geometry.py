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
Geometry of the Schoenflies CDPR: attachment points and platform angles.

Conventions (SI units):

- Pose ``q = (x, y, z, psi, theta)`` [m, m, m, rad, rad], shape ``(..., 5)``.
- Generalized coordinate ``X = (x, y, z, 0, 0, psi, theta)``, Eq. (7); the two
  zeros are rotations about x and y, kept so that the model balances the
  moments about x and y too.
- ``a_ij``: base attachment points in T_A, Eq. (1); ``b_ij``: platform
  attachment points relative to P, rotated into T_A, Eq. (2)-(3).
  Index ``[i-1, j-1]`` for cable l_ij.
- Sub-platform 1 carries i in {1, 3} (angle theta1), sub-platform 2 carries
  i in {2, 4} (angle theta2).

Calibration (``params.base_anchor_offsets``, ``platform_anchor_offsets``,
``length_offsets``, see :mod:`cdpr_kinematics.params`): the model's geometry
is :class:`ActuatedCableGeometry`, the nominal points of Eq. (1)-(2) plus the
offsets of each actuated cable. :func:`base_attachment_points` and
:func:`platform_attachment_points_local` stay the nominal Eq. (1)-(2) (the
structure: which points coincide, the plates, the closed-form FK, the
simulator's truth); :func:`platform_attachment_points` and the
``a_all``/``b_all`` of :class:`ActuatedCableGeometry` are calibrated. For
the 12 physical cables a pair's offsets move both of its cables (the
parallelogram A_i1 A_i2 B_i2 B_i1 is kept, so l_i1 = l_i2 still) and a
single cable's offsets move a_i3/b_i3 only (a_13 = a_32 of Eq. 1 may then
differ by the offsets).
"""

import math

from cdpr_kinematics.validation import as_batch, finite_result, ModelInputError, real_array
import numpy as np

__all__ = [
    'ACTUATED_TO_PHYSICAL', 'JOINT_NAMES', 'ModelInputError', 'PHYSICAL_CABLE_NAMES',
    'POSE_COORDINATES', 'PHYSICAL_TO_ACTUATED', 'STRANDS_PER_CABLE',
    'SUBPLATFORM_OF_CABLE', 'THETA_RATE_COEFFICIENT',
    'actuated_cable_geometry', 'base_attachment_points', 'configuration_from_subplatform_angles',
    'end_effector_angle', 'generalized_coordinates',
    'platform_attachment_points',
    'platform_attachment_points_local', 'rotation_z', 'subplatform_angles', 'wrap_angle',
    'yaw_from_quaternion',
]

#: Actuated cable lengths, Eq. (8); index k of every length-8 vector (the joint names of
#: every ROS message, re-exported by cdpr_common.names).
JOINT_NAMES = (
    'cable_1', 'cable_2', 'cable_3', 'cable_4',
    'cable_13', 'cable_23', 'cable_33', 'cable_43',
)

#: The 12 physical cables l_ij, i in 1..4 (row), j in 1..3 (column).
PHYSICAL_CABLE_NAMES = tuple(
    'cable_%d%d' % (i, j) for i in range(1, 5) for j in range(1, 4))

#: Pose coordinates of the Schoenflies platform (SI: m, m, m, rad, rad).
POSE_COORDINATES = ('x', 'y', 'z', 'psi', 'theta')

#: Sub-platform (0: theta1, 1: theta2) of each actuated cable, JOINT_NAMES order.
SUBPLATFORM_OF_CABLE = (0, 1, 0, 1, 0, 1, 0, 1)

#: d(theta_sub)/d(theta) of each sub-platform, Eq. (4)-(5): theta1 = psi - theta/2.
THETA_RATE_COEFFICIENT = (-0.5, 0.5)

#: The pair map of Eq. (33): (i, j) (0-based) of the physical cables l_ij behind each
#: actuated cable k (JOINT_NAMES order, Eq. 8). k = 0..3 are the parallel pairs
#: (l_i1, l_i2), one actuated cable of two strands at the midpoints of Eq. (30);
#: k = 4..7 the single cables l_i3.
ACTUATED_TO_PHYSICAL = (((0, 0), (0, 1)), ((1, 0), (1, 1)), ((2, 0), (2, 1)),
                        ((3, 0), (3, 1)), ((0, 2),), ((1, 2),), ((2, 2),), ((3, 2),))

#: Actuated cable k of each physical cable l_ij, i-major (PHYSICAL_CABLE_NAMES):
#: (0, 0, 4, 1, 1, 5, 2, 2, 6, 3, 3, 7). Tensions sum into f_c by it, Eq. (33).
PHYSICAL_TO_ACTUATED = tuple(
    next(k for k, members in enumerate(ACTUATED_TO_PHYSICAL) if (i, j) in members)
    for i in range(4) for j in range(3))

#: Strands (physical cables) per actuated cable: 2 for a pair, 1 for a single cable.
STRANDS_PER_CABLE = tuple(len(members) for members in ACTUATED_TO_PHYSICAL)


def wrap_angle(angle):
    """
    Return angles wrapped to [-pi, pi): the one angle wrap of the stack.

    ``mod(angle + pi, 2 pi) - pi`` (floor modulo, as numpy's and Python's
    ``%``), so an angle of exactly +pi (or any odd multiple of pi) comes out
    as -pi, and an angle within one rounding step below +pi may too (the sum
    ``angle + pi`` rounds to 2 pi). The modulo of a tiny negative sum rounds
    up to 2 pi (an angle one ulp below -pi would give +pi): that result is
    mapped to -pi, so the interval holds for every finite input. Angles
    already in the range come back with a rounding error of at most one ulp
    of pi (about 4e-16 rad), not bit for bit. NaN and +-inf give NaN.

    The half-open interval is a choice, not physics: every consumer here
    compares angles modulo 2 pi (yaw errors, unwrapping steps below pi,
    Eq. 4-6 angles with theta in (0, pi)), so +pi and -pi are the same
    reading; one convention makes recorded and simulated values agree.

    Parameters
    ----------
    angle : float or array_like, shape (...)
        Angles [rad].

    Returns
    -------
    float or ndarray, shape (...)
        The same angles in [-pi, pi) [rad]; a float for a scalar input.
        A Python ``float`` takes a scalar path (the loops call this per
        sample) that is bit for bit the array path (pinned by a test).

    """
    if isinstance(angle, float):
        wrapped = (angle + math.pi) % (2.0 * math.pi) - math.pi
        return -math.pi if wrapped >= math.pi else wrapped
    wrapped = np.mod(np.asarray(angle, dtype=float) + math.pi, 2.0 * math.pi) - math.pi
    if np.ndim(wrapped) == 0:
        return -math.pi if wrapped >= math.pi else wrapped
    wrapped[wrapped >= math.pi] = -math.pi
    return wrapped


def yaw_from_quaternion(x, y, z, w):
    """
    Return the yaw [rad] in [-pi, pi) of quaternions given as (x, y, z, w).

    The yaw is the rotation about z of the z-y-x (yaw-pitch-roll) Euler
    decomposition, ``atan2(2 (w z + x y), w^2 + x^2 - y^2 - z^2)``. Both
    arguments of ``atan2`` are homogeneous of degree 2 in the quaternion, so
    a quaternion that is not of unit norm gives the yaw of ``q / |q|``, and
    ``q`` and ``-q`` give the same yaw. For unit quaternions the second
    argument equals the textbook ``1 - 2 (y^2 + z^2)``. The result is
    wrapped with :func:`wrap_angle`, so a yaw of exactly +pi comes out as -pi.

    Parameters
    ----------
    x, y, z, w : float or array_like, shape (...)
        Quaternion components in the field order of geometry_msgs/Quaternion
        (vector part first, scalar part last); broadcast against each other.

    Returns
    -------
    float or ndarray, shape (...)
        Yaw [rad]; a float when all four inputs are scalars.

    Raises
    ------
    ModelInputError
        A component that is not a real number or not finite (named ``x``,
        ``y``, ``z`` or ``w``), components that do not broadcast, or a
        quaternion of norm below 1e-6 (no orientation).

    """
    parts = [real_array('quaternion %s' % name, value, error=ModelInputError)
             for name, value in zip('xyzw', (x, y, z, w))]
    try:
        x, y, z, w = np.broadcast_arrays(*parts)
    except ValueError:
        raise ModelInputError('quaternion components x, y, z, w do not broadcast: shapes %s'
                              % [p.shape for p in parts]) from None
    norm_sq = x * x + y * y + z * z + w * w
    if np.any(norm_sq < 1e-12):
        raise ModelInputError('quaternion norm %.3g below 1e-6: not an orientation'
                              % math.sqrt(float(np.min(norm_sq))))
    yaw = wrap_angle(np.arctan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z))
    return float(yaw) if yaw.ndim == 0 else yaw


def base_attachment_points(params):
    """
    Return the nominal base attachment points a_ij, Eq. (1) (no calibration offsets).

    Returns
    -------
    ndarray, shape (4, 3, 3)
        ``a[i-1, j-1]`` in T_A [m].

    """
    hx, hy, hz = 0.5 * params.L_A1, 0.5 * params.L_A2, 0.5 * params.L_A3
    lower1 = hz - params.L_B2                    # i in {1, 3}: a_i2
    lower2 = hz - params.L_B2 + params.dL_B      # i in {2, 4}: a_i2
    corners = ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))
    a = np.empty((4, 3, 3))
    for i, (cx, cy) in enumerate(corners):
        a[i, 0] = (cx, cy, hz)
        a[i, 1] = (cx, cy, lower1 if i % 2 == 0 else lower2)
    # Eq. (1): a_13 = a_32, a_23 = a_42, a_33 = a_12, a_43 = a_22.
    a[0, 2] = a[2, 1]
    a[1, 2] = a[3, 1]
    a[2, 2] = a[0, 1]
    a[3, 2] = a[1, 1]
    return a


def platform_attachment_points_local(params):
    """
    Return the nominal platform attachment points 0b_ij in the sub-platform frames, Eq. (2).

    No calibration offsets (``actuated_cable_geometry(params).b_all`` has them).

    Returns
    -------
    ndarray, shape (4, 3, 3)
        ``b0[i-1, j-1]`` relative to P [m], before the rotation of Eq. (3).

    """
    hb1, hb2 = 0.5 * params.L_B1, 0.5 * params.L_B2
    b = np.zeros((4, 3, 3))
    for i in range(4):
        bx = hb1 if i < 2 else -hb1
        low = -hb2 if i % 2 == 0 else -hb2 + params.dL_B
        b[i, 0] = (bx, 0.0, hb2)
        b[i, 1] = (bx, 0.0, low)
        b[i, 2] = (bx, 0.0, low)
    return b


def rotation_z(angle):
    """
    Return the rotation matrix about z, R_z(angle).

    Parameters
    ----------
    angle : array_like, shape (...)
        Angle [rad].

    Returns
    -------
    ndarray, shape (..., 3, 3)

    """
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(angle.shape + (3, 3))
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    out[..., 2, 2] = 1.0
    return out


def subplatform_angles(psi, theta):
    """
    Return the sub-platform angles (theta1, theta2) [rad], Eq. (4)-(5).

    ``theta1 = psi - theta/2``, ``theta2 = psi + theta/2``; any broadcastable shapes.
    """
    psi = np.asarray(psi, dtype=float)
    theta = np.asarray(theta, dtype=float)
    return psi - 0.5 * theta, psi + 0.5 * theta


def configuration_from_subplatform_angles(theta1, theta2):
    """
    Return (psi, theta) [rad] from the sub-platform angles, inverse of Eq. (4)-(5).

    ``theta = theta2 - theta1`` and ``psi = theta1 + theta/2``, both wrapped
    to [-pi, pi) so that angles from atan2 give the configuration modulo 2 pi.
    """
    theta = wrap_angle(np.asarray(theta2, dtype=float) - np.asarray(theta1, dtype=float))
    psi = wrap_angle(np.asarray(theta1, dtype=float) + 0.5 * theta)
    return psi, theta


def end_effector_angle(psi, theta, params):
    """
    Return the end-effector angle phi [rad], Eq. (6).

    ``phi = psi + (eta - 1/2) theta + (phi0 - theta10) - eta (theta20 - theta10)``.
    """
    offset = (params.phi0 - params.theta10) - params.eta * (params.theta20 - params.theta10)
    psi = real_array('psi', psi, error=ModelInputError)
    theta = real_array('theta', theta, error=ModelInputError)
    return finite_result('end-effector angle phi', psi + (params.eta - 0.5) * theta + offset,
                         ModelInputError)


def generalized_coordinates(q):
    """
    Return X = (x, y, z, 0, 0, psi, theta), Eq. (7).

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Pose [m, m, m, rad, rad].

    Returns
    -------
    ndarray, shape (..., 7)

    """
    q = as_batch('pose q', q, (5,))
    out = np.zeros(q.shape[:-1] + (7,))
    out[..., :3] = q[..., :3]
    out[..., 5:] = q[..., 3:]
    return out


def platform_attachment_points(q, params):
    """
    Return b_ij = R_z(theta_sub) 0b_ij relative to P in T_A orientation, Eq. (3).

    ``0b_ij`` with the calibration offsets (``ActuatedCableGeometry.b_all``).

    Parameters
    ----------
    q : array_like, shape (..., 5)
        Pose [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    ndarray, shape (..., 4, 3, 3)
        [m]. Add ``q[..., None, None, :3]`` for positions in T_A.

    """
    q = as_batch('pose q', q, (5,))
    theta1, theta2 = subplatform_angles(q[..., 3], q[..., 4])
    b0 = actuated_cable_geometry(params).b_all
    angles = np.stack([theta1, theta2, theta1, theta2], axis=-1)  # (..., 4) per i
    c, s = np.cos(angles)[..., None], np.sin(angles)[..., None]
    out = np.empty(q.shape[:-1] + (4, 3, 3))
    out[..., 0] = c * b0[:, :, 0] - s * b0[:, :, 1]
    out[..., 1] = s * b0[:, :, 0] + c * b0[:, :, 1]
    out[..., 2] = b0[:, :, 2]
    # psi -+ theta/2 can overflow (psi, theta near 1e308): cos(inf) is NaN.
    return finite_result('platform attachment points', out, ModelInputError)


class ActuatedCableGeometry:
    """
    Constants of the 8 actuated cables (with the calibration), cached per parameter object.

    For a parallel pair the midpoints ``a_i = (a_i1 + a_i2)/2`` and
    ``b_i = (b_i1 + b_i2)/2`` are used (Eq. 30); since A_i1 A_i2 B_i2 B_i1 is a
    parallelogram, ``|a_i - b_i - p| = l_i1 = l_i2`` for every Schoenflies pose.
    The calibration offsets of ``params`` are added to a_k and 0b_k; the
    encoder length of cable k is ``|a_k - p - R_z(theta_sub(k)) 0b_k| + delta_k``.

    Attributes
    ----------
    a : ndarray, shape (8, 3)
        Base anchors [m] (Eq. 1 plus ``base_anchor_offsets``).
    b_local : ndarray, shape (8, 3)
        Platform anchors in the sub-platform frame [m] (Eq. 2 plus
        ``platform_anchor_offsets``; the y component is zero when nominal).
    delta : ndarray, shape (8,)
        Length offsets [m] (``length_offsets``).
    sub : ndarray of int, shape (8,)
        Sub-platform index (0 or 1). sigma : ndarray, shape (8,),
        d(theta_sub)/d(theta) (-1/2 or +1/2).
    a_all, b_all : ndarray, shape (4, 3, 3)
        The 12 physical cables' base points in T_A and platform points in the
        sub-platform frames [m]: Eq. (1)-(2) with a pair's offsets on both of
        its cables (j = 1, 2) and a single's on j = 3.
    calibrated : bool
        True if any offset is non-zero; False: every array is Eq. (1)-(2).
    planar : bool
        True if every 0b_k has a zero y component (the fast paths skip it).
    rows : tuple of tuple, shape (8, 9)
        Plain floats per cable for the single-pose fast paths: (a_x, a_y, a_z,
        0b_x, 0b_y, 0b_z, delta, sub-platform 0 or 1, sigma).
    row_array : ndarray, shape (8, 9)
        The same rows as one read-only array, for the compiled kernels.

    """

    def __init__(self, params):
        """Compute the constants from ``params``."""
        a_all = base_attachment_points(params)
        b_all = platform_attachment_points_local(params)
        base_offsets = np.asarray(params.base_anchor_offsets, dtype=float)
        platform_offsets = np.asarray(params.platform_anchor_offsets, dtype=float)
        delta = np.array(params.length_offsets, dtype=float)
        a = np.empty((8, 3))
        b = np.empty((8, 3))
        for k, members in enumerate(ACTUATED_TO_PHYSICAL):
            if len(members) == 2:                                       # Eq. (30)
                (i, j), (m, n) = members
                a[k] = 0.5 * (a_all[i, j] + a_all[m, n])
                b[k] = 0.5 * (b_all[i, j] + b_all[m, n])
            else:
                ((i, j),) = members
                a[k] = a_all[i, j]
                b[k] = b_all[i, j]
        self.calibrated = bool(np.any(base_offsets != 0.0) or np.any(platform_offsets != 0.0)
                               or np.any(delta != 0.0))
        if self.calibrated:
            a = a + base_offsets
            b = b + platform_offsets
            for k, members in enumerate(ACTUATED_TO_PHYSICAL):
                for i, j in members:
                    a_all[i, j] += base_offsets[k]
                    b_all[i, j] += platform_offsets[k]
        self.planar = bool(np.all(b[:, 1] == 0.0))
        self.a = a
        self.b_local = b
        self.delta = delta
        self.sub = np.array(SUBPLATFORM_OF_CABLE)
        self.sigma = np.array([THETA_RATE_COEFFICIENT[s] for s in SUBPLATFORM_OF_CABLE])
        self.a_all = a_all
        self.b_all = b_all
        # Plain-float tuples for the single-pose fast paths.
        self.rows = tuple(
            (float(a[k, 0]), float(a[k, 1]), float(a[k, 2]), float(b[k, 0]), float(b[k, 1]),
             float(b[k, 2]), float(delta[k]), SUBPLATFORM_OF_CABLE[k],
             THETA_RATE_COEFFICIENT[SUBPLATFORM_OF_CABLE[k]])
            for k in range(8))
        # The same rows as one array (8, 9), for the compiled kernels.
        self.row_array = np.array(self.rows, dtype=float)
        for array in (self.a, self.b_local, self.delta, self.sub, self.sigma, self.a_all,
                      self.b_all, self.row_array):
            array.setflags(write=False)


def actuated_cable_geometry(params):
    """Return the cached :class:`ActuatedCableGeometry` of ``params``."""
    geometry = params.cache.get('actuated_cable_geometry')
    if geometry is None:
        geometry = ActuatedCableGeometry(params)
        params.cache['actuated_cable_geometry'] = geometry
    return geometry
