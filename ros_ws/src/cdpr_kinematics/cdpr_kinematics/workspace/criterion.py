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
Dynamic feasibility of poses, Eq. (61)-(63), batched over poses and box vertices.

A pose X is dynamically feasible when for every acceleration X_dd of the box
[X_dd]_r (Eq. 61) some tensions f in [f_min, f_max] (Eq. 62) satisfy the
dynamic equation. With the physical sign (derived in :mod:`cdpr_kinematics.dynamics`;
the printed Eq. 55/63 have ``+J^T f``, which would pull the platform down)::

    -J(X)^T f = w(X_dd) = M(X) X_dd + c(X, X_dot) + G(X)             (Eq. 63)

``c`` is the full Coriolis/centripetal vector at the given velocity; it is zero
at rest, and zero at any velocity when the centres of mass lie on the z axis
(the paper's ``C(X) = 0``). ``w`` is affine in ``X_dd``, so the box is feasible
iff every vertex is (each vertex with its own tensions).

Kernel (one factorization per pose, shared by all vertices): ``J^T`` (7x8) has
rank 7, so the solutions of ``-J^T f = w`` are ``f_p(w) + lambda n`` with ``n``
the unit null vector of ``J^T`` and ``f_p`` one particular solution
(:func:`tension_solutions`: an LU solve of the first seven cable columns, the
complete QR of J where that block is badly conditioned). Each vertex gives an
interval of ``lambda`` [N]; the pose is feasible iff no interval is empty.
``f_p`` is linear in ``w`` and ``w`` affine in the acceleration, so ``f_p`` is
computed once per pose for the constant part and the five acceleration columns
of M, then evaluated at every vertex by one matrix product. (The contract's
``feasible_tension_interval`` takes one wrench per Jacobian; passing 32 vertices
would factor each Jacobian 32 times.) M, c and G do not depend on the position
p (translation invariance of the rigid-body model, Eq. 56-58), so they are
evaluated once per distinct orientation and velocity of a batch.

The tension margin of a vertex is the largest, over ``lambda``, of the smallest
distance of the tensions to their bounds [N] (a one-dimensional Chebyshev
problem, solved exactly by its dual: the minimum over pairs of an increasing and a
decreasing bound line of their intersection height); the pose margin is the
minimum over vertices. Positive: feasible with that slack; negative: the
tightest bound is violated by at least that much.
"""

import dataclasses
import math

from cdpr_kinematics import dynamics
from cdpr_kinematics.jacobian import jacobian
from cdpr_kinematics.jit import kernel_array
from cdpr_kinematics.workspace.acceleration_box import AccelerationBox, GENERALIZED_COLUMNS
from cdpr_kinematics.workspace.box_margin import box_margin
from cdpr_kinematics.workspace.errors import TensionLimitsError, WorkspaceError
from cdpr_kinematics.workspace.reasons import Reason
import numpy as np

#: |R_ii| below this times max |R_ii| marks J^T as rank deficient.
SINGULAR_TOLERANCE = 1e-10
#: Null-vector components below this are treated as zero.
_ZERO_COMPONENT = 1e-12
#: Tension slack [N] below which an interval counts as empty (rounding only).
FEASIBILITY_TOLERANCE = 1e-9
#: Columns of M for the pose accelerations (x, y, z, psi, theta), as an index array.
_POSE_COLUMNS = np.array(GENERALIZED_COLUMNS, dtype=np.intp)
#: Norm of (x, 1) above which the LU fast path hands over to the QR path.
_LU_CONDITION_LIMIT = 1e4


def tension_limits(params, f_min=None, f_max=None):
    """
    Return validated tension bounds of the actuated cables, Eq. (62).

    Parameters
    ----------
    params : RobotParams
        Supplies the defaults ``params.f_min``, ``params.f_max``.
    f_min, f_max : float or array_like, shape (8,), optional
        Bounds [N]; a scalar applies to all cables.

    Returns
    -------
    f_min, f_max : ndarray, shape (8,)
        [N], ``0 <= f_min <= f_max``, finite.

    Raises
    ------
    TensionLimitsError
        For wrong shapes, NaN, negative bounds or f_min > f_max.

    """
    if f_min is None and f_max is None:
        cached = params.cache.get('workspace.tension_limits')
        if cached is None:
            cached = _validate_limits(params, None, None)
            params.cache['workspace.tension_limits'] = cached
        return cached
    return _validate_limits(params, f_min, f_max)


def _validate_limits(params, f_min, f_max):
    out = []
    for name, value, default in (('f_min', f_min, params.f_min), ('f_max', f_max, params.f_max)):
        try:
            array = np.array(default if value is None else value, dtype=float)
        except (TypeError, ValueError) as error:
            raise TensionLimitsError('%s must be 1 or 8 numbers [N], got %r'
                                     % (name, value)) from error
        if array.ndim == 0 or array.shape == (1,):
            array = np.full(8, float(array.reshape(-1)[0]))
        if array.shape != (8,):
            raise TensionLimitsError('%s must have 1 or 8 values [N] (one per actuated cable), '
                                     'got shape %s' % (name, array.shape))
        if not np.all(np.isfinite(array)) or np.any(array < 0.0):
            raise TensionLimitsError('%s must be finite and >= 0 N (cables only pull), got %s'
                                     % (name, array.tolist()))
        array.setflags(write=False)
        out.append(array)
    bad = np.flatnonzero(out[0] > out[1])
    if bad.size:
        k = int(bad[0])
        raise TensionLimitsError('f_min[%d] = %g N exceeds f_max[%d] = %g N; need f_min <= f_max'
                                 % (k, out[0][k], k, out[1][k]))
    return out[0], out[1]


def factor_cable_jacobian(J):
    """
    Factor J^T for the tension distribution (complete QR of J).

    Parameters
    ----------
    J : ndarray, shape (..., 8, 7)
        Jacobian of Eq. (32).

    Returns
    -------
    Q1 : ndarray, shape (..., 8, 7)
        Orthonormal basis of the range of J.
    R1 : ndarray, shape (..., 7, 7)
        Upper triangular factor (identity where singular, to keep solves defined).
    n : ndarray, shape (..., 8)
        Unit null vector of J^T [-].
    singular : ndarray of bool, shape (...)
        True where J^T has rank < 7.

    """
    Q, R = np.linalg.qr(J, mode='complete')
    R1 = R[..., :7, :]
    diag = np.abs(np.diagonal(R1, axis1=-2, axis2=-1))
    singular = diag.min(axis=-1) <= SINGULAR_TOLERANCE * diag.max(axis=-1)
    if np.any(singular):
        R1 = R1.copy()
        R1[singular] = np.eye(7)
    return Q[..., :, :7], R1, Q[..., :, 7], singular


def _solve_by_qr(J, rhs):
    Q1, R1, n, singular = factor_cable_jacobian(J)
    parts = Q1 @ np.linalg.solve(np.swapaxes(R1, -1, -2), -rhs)
    return n, parts, singular


def tension_solutions(J, rhs):
    """
    Return the null vector and particular solutions of -J^T f = rhs.

    Fast path: with ``J^T = [A | b]`` (A the first seven cable columns), one LU
    solve of ``A [x | Y] = [b | -rhs]`` gives the null vector ``(-x, 1)`` and the
    particular solutions ``(Y, 0)`` (tension of cable 8 set to zero). Where A is
    singular or badly conditioned (``|x|`` large) the complete QR of J is used.

    Parameters
    ----------
    J : ndarray, shape (..., 8, 7)
        Jacobians of Eq. (32).
    rhs : ndarray, shape (..., 7, m)
        Right-hand sides [N, N m].

    Returns
    -------
    n : ndarray, shape (..., 8)
        Unit null vector of J^T [-].
    parts : ndarray, shape (..., 8, m)
        One solution f of ``-J^T f = rhs`` per column [N].
    singular : ndarray of bool, shape (...)
        True where J^T has rank < 7 (``n``, ``parts`` meaningless there).

    """
    JT = np.swapaxes(J, -1, -2)
    try:
        X = np.linalg.solve(JT[..., :7], np.concatenate([JT[..., 7:], -rhs], axis=-1))
    except np.linalg.LinAlgError:
        # An exactly singular leading block somewhere in the batch.
        return _solve_by_qr(J, rhs)
    x = X[..., :, 0]
    scale = np.sqrt(1.0 + np.einsum('...i,...i->...', x, x))
    good = scale < _LU_CONDITION_LIMIT
    n = np.concatenate([-x, np.ones(x.shape[:-1] + (1,))], axis=-1) / scale[..., None]
    parts = np.concatenate([X[..., :, 1:], np.zeros(X.shape[:-2] + (1, X.shape[-1] - 1))],
                           axis=-2)
    singular = np.zeros(x.shape[:-1], dtype=bool)
    if not np.all(good):
        if J.ndim == 2:
            return _solve_by_qr(J, rhs)
        bad = ~good
        n[bad], parts[bad], singular[bad] = _solve_by_qr(J[bad], rhs[bad])
    return n, parts, singular


def _lambda_intervals(F, n, f_min, f_max):
    """Return (lo, hi) (..., K) of lambda with f_min <= F + lambda n <= f_max (F (..., 8, K))."""
    n = n[..., :, None]                                  # (..., 8, 1)
    zero = np.abs(n) <= _ZERO_COMPONENT
    safe = np.where(zero, 1.0, n)
    a = (f_min[:, None] - F) / safe
    b = (f_max[:, None] - F) / safe
    lo = np.where(zero, -np.inf, np.minimum(a, b))
    hi = np.where(zero, np.inf, np.maximum(a, b))
    if np.any(zero):
        outside = zero & ((F < f_min[:, None] - FEASIBILITY_TOLERANCE)
                          | (F > f_max[:, None] + FEASIBILITY_TOLERANCE))
        lo = np.where(outside, np.inf, lo)
        hi = np.where(outside, -np.inf, hi)
    return lo.max(axis=-2), hi.min(axis=-2)


def _chebyshev_margin(F, n, f_min, f_max):
    """Return max over lambda of min slack [N], shape (..., K), for tensions F + lambda n."""
    n = n[..., :, None]                                  # (..., 8, 1)
    slack_lo = F - f_min[:, None]                        # slope +n in lambda
    slack_hi = f_max[:, None] - F                        # slope -n
    positive = n > 0.0
    rising = np.where(positive, slack_lo, slack_hi)      # slope +|n|
    falling = np.where(positive, slack_hi, slack_lo)     # slope -|n|
    s = np.abs(n)[..., 0]                                # (..., 8)
    zero = s <= _ZERO_COMPONENT
    # Pair (p rising, q falling): height (r_p s_q + f_q s_p) / (s_p + s_q).
    sp = s[..., :, None]
    sq = s[..., None, :]
    denom = sp + sq
    valid = ~(zero[..., :, None] | zero[..., None, :])
    weight_p = np.where(valid, sq / np.where(valid, denom, 1.0), 0.0)
    weight_q = np.where(valid, sp / np.where(valid, denom, 1.0), 0.0)
    heights = (rising[..., :, None, :] * weight_p[..., None]
               + falling[..., None, :, :] * weight_q[..., None])     # (..., 8, 8, K)
    heights = np.where(valid[..., None], heights, np.inf)
    margin = heights.min(axis=(-3, -2))
    if np.any(zero):
        flat = np.where(zero[..., None], np.minimum(slack_lo, slack_hi), np.inf).min(axis=-2)
        margin = np.minimum(margin, flat)
    return margin


@dataclasses.dataclass(frozen=True)
class TensionFeasibility:
    """
    Result of the tension part of Eq. (63) for a batch of poses.

    Attributes
    ----------
    feasible : ndarray of bool, shape (...)
        True where every box vertex has tensions in [f_min, f_max].
    singular : ndarray of bool, shape (...)
        True where J^T is rank deficient (then ``feasible`` is False).
    lo, hi : ndarray, shape (..., K) or None
        Interval of the null-space parameter lambda [N] per vertex (lo > hi:
        empty); None when the margin was computed instead.
    margin : ndarray, shape (...) or None
        Tension margin [N] (module doc); -inf where singular; None unless asked for.

    """

    feasible: np.ndarray
    singular: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    margin: object = None


def wrench_feasibility(J, wrench0, wrench_matrix, accelerations, f_min, f_max,
                       with_margin=False):
    """
    Check -J^T f = w0 + W a for every acceleration vertex a, f within bounds.

    Parameters
    ----------
    J : ndarray, shape (..., 8, 7)
        Jacobians of Eq. (32).
    wrench0 : ndarray, shape (..., 7)
        Acceleration-independent wrench c + G [N, N m].
    wrench_matrix : ndarray, shape (..., 7, m)
        Wrench per unit of each acceleration coordinate (columns of M) [kg, kg m, kg m^2].
    accelerations : ndarray, shape (K, m) or (..., K, m)
        Acceleration vertices [m/s^2, rad/s^2], shared or per pose.
    f_min, f_max : ndarray, shape (8,)
        Tension bounds [N].
    with_margin : bool
        Also compute the tension margin (64 pair heights per vertex; slower).

    Returns
    -------
    TensionFeasibility
        Per-pose feasibility, intervals and optional margin.

    """
    rhs = np.concatenate([wrench0[..., :, None], wrench_matrix], axis=-1)   # (..., 7, 1+m)
    n, parts, singular = tension_solutions(J, rhs)                          # (..., 8, 1+m)
    accelerations = np.asarray(accelerations, dtype=float)
    if accelerations.ndim == 2:
        F = parts[..., :, :1] + parts[..., :, 1:] @ accelerations.T         # (..., 8, K)
    else:
        F = parts[..., :, :1] + np.einsum('...im,...km->...ik', parts[..., :, 1:],
                                          accelerations)
    if with_margin:
        # The margin decides feasibility by itself (>= 0 iff every interval is non-empty).
        margin = np.where(singular, -np.inf, _chebyshev_margin(F, n, f_min, f_max).min(axis=-1))
        feasible = (margin >= -FEASIBILITY_TOLERANCE) & ~singular
        lo = hi = None
    else:
        lo, hi = _lambda_intervals(F, n, f_min, f_max)
        feasible = np.all(lo <= hi + FEASIBILITY_TOLERANCE, axis=-1) & ~singular
        margin = None
    return TensionFeasibility(feasible=feasible, singular=singular, lo=lo, hi=hi, margin=margin)


def single_pose_margin(J, wrench0, wrench_matrix, accelerations, f_min, f_max):
    """
    Return the tension margin of one pose [N] (compiled kernel, :mod:`.box_margin`).

    Same result as ``wrench_feasibility(..., with_margin=True).margin`` for one
    pose, to rounding (the planner's goal check calls this for every goal);
    falls back to it where the LU block is badly conditioned or a null-vector
    component vanishes.

    Parameters
    ----------
    J : ndarray, shape (8, 7)
        Jacobian of Eq. (32).
    wrench0 : ndarray, shape (7,)
        c + G [N, N m].
    wrench_matrix : ndarray, shape (7, 5)
        Columns of M for the pose accelerations.
    accelerations : ndarray, shape (K, 5)
        Box vertices [m/s^2, rad/s^2].
    f_min, f_max : ndarray, shape (8,)
        Tension bounds [N].

    Returns
    -------
    float
        Margin [N] (-inf at a singular pose); feasible iff >= -FEASIBILITY_TOLERANCE.

    """
    # The compiled kernel (one LU solve, every vertex and bound pair); NaN where
    # the LU block is badly conditioned: the batched path, with its QR fallback.
    margin = box_margin(kernel_array(J), kernel_array(wrench0), kernel_array(wrench_matrix),
                        kernel_array(accelerations), kernel_array(f_min), kernel_array(f_max),
                        _LU_CONDITION_LIMIT, _ZERO_COMPONENT)
    if margin == margin:
        return margin
    result = wrench_feasibility(J[None], wrench0[None], wrench_matrix[None], accelerations,
                                f_min, f_max, with_margin=True)
    return float(result.margin[0])


def _single_pose_wrench_terms(q, qd, params):
    """
    Return :func:`required_wrench_terms` of one pose from the model's compiled kernel.

    ``dynamics._terms_single`` is the kernel behind ``dynamics.dynamics_terms``
    for one pose; called directly it skips the Coriolis terms at rest and the
    batch validation (``q`` and ``qd`` have shape (5,)), with bitwise the same
    M and G (the test pins this to the public API). Returns None for
    non-finite input (the caller then takes the validating path).
    """
    rates = None if qd is None else np.asarray(qd, dtype=float)
    if not (math.isfinite(q.sum()) and (rates is None or math.isfinite(rates.sum()))):
        return None                # the checked path raises the model's input error
    m_out, c_out, g_out = dynamics._terms_single(q, rates, params)
    wrench0 = g_out if rates is None else g_out + c_out
    return wrench0, m_out[:, _POSE_COLUMNS]


def required_wrench_terms(q, params, qd=None):
    """
    Return the affine parts of the required wrench w = M X_dd + c + G, Eq. (56)-(58).

    Parameters
    ----------
    q : ndarray, shape (..., 5)
        Poses [m, m, m, rad, rad].
    params : RobotParams
        Model parameters.
    qd : ndarray, shape (..., 5), optional
        Pose rates [m/s, rad/s]; None: at rest (c = 0).

    Returns
    -------
    wrench0 : ndarray, shape (..., 7)
        c + G [N, N m].
    wrench_matrix : ndarray, shape (..., 7, 5)
        Columns of M for (x, y, z, psi, theta) [kg, kg m, kg m^2].

    """
    q = np.asarray(q, dtype=float)
    at_rest = qd is None or not np.any(np.asarray(qd) != 0.0)
    if q.ndim == 1:
        if q.shape == (5,) and (at_rest or np.shape(qd) == (5,)):
            terms = _single_pose_wrench_terms(q, None if at_rest else qd, params)
            if terms is not None:
                return terms
        M, c, G = dynamics.dynamics_terms(q, np.zeros(5) if at_rest else qd, params)
        return (G if at_rest else G + c), M[:, GENERALIZED_COLUMNS]
    # M, c, G depend on (psi, theta) and the rates only: evaluate per distinct row.
    keys = q[..., 3:].reshape(-1, 2)
    rates = np.zeros((keys.shape[0], 5)) if at_rest else \
        np.broadcast_to(np.asarray(qd, dtype=float), q.shape).reshape(-1, 5)
    keys = np.concatenate([keys, rates], axis=-1)
    if np.all(keys == keys[:1]):
        # One orientation and rate for the whole batch (a hull): no sorting needed.
        unique, inverse = keys[:1], np.zeros(keys.shape[0], dtype=np.intp)
    else:
        unique, inverse = np.unique(keys, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
    poses = np.zeros((unique.shape[0], 5))
    poses[:, 3:] = unique[:, :2]
    M, c, G = dynamics.dynamics_terms(poses, unique[:, 2:], params)
    wrench0 = (G if at_rest else G + c)[inverse].reshape(q.shape[:-1] + (7,))
    wrench_matrix = M[:, :, GENERALIZED_COLUMNS][inverse].reshape(q.shape[:-1] + (7, 5))
    return wrench0, wrench_matrix


def check_box(box):
    """Return ``box`` if it is an :class:`AccelerationBox`, else raise a WorkspaceError."""
    if not isinstance(box, AccelerationBox):
        raise WorkspaceError('acceleration box must be an AccelerationBox, got %r'
                             % type(box).__name__)
    return box


def tension_feasibility(q, box, params, qd=None, f_min=None, f_max=None, with_margin=False):
    """
    Evaluate the tension part of Eq. (63) for a batch of poses.

    Parameters
    ----------
    q : ndarray, shape (..., 5)
        Finite poses [m, m, m, rad, rad].
    box : AccelerationBox
        Required accelerations, Eq. (61).
    params : RobotParams
        Model parameters.
    qd : ndarray, shape (..., 5), optional
        Pose rates [m/s, rad/s]; None: at rest.
    f_min, f_max : float or ndarray, shape (8,), optional
        Tension bounds [N]; default from ``params``.
    with_margin : bool
        Also compute the tension margin [N].

    Returns
    -------
    TensionFeasibility
        Per-pose result.

    """
    check_box(box)
    if isinstance(f_min, np.ndarray) and isinstance(f_max, np.ndarray) \
            and not f_min.flags.writeable and not f_max.flags.writeable:
        f_lo, f_hi = f_min, f_max        # validated by tension_limits (read-only)
    else:
        f_lo, f_hi = tension_limits(params, f_min, f_max)
    J = jacobian(q, params)
    wrench0, wrench_matrix = required_wrench_terms(q, params, qd)
    return wrench_feasibility(J, wrench0, wrench_matrix, box.vertices(), f_lo, f_hi,
                              with_margin=with_margin)


__all__ = ['Reason', 'TensionFeasibility', 'factor_cable_jacobian', 'required_wrench_terms',
           'tension_feasibility', 'tension_limits', 'wrench_feasibility']
