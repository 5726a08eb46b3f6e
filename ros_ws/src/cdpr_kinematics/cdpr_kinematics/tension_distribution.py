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
Cable tension distribution: tensions within bounds that produce a required wrench.

The tensions f (m cables) solve ``-J^T f = w`` (J as in Eq. 32,
``w = M X_ddot + c + G`` from :mod:`cdpr_kinematics.dynamics`, which derives the sign) with
``f_min <= f <= f_max`` (Eq. 62).

Two methods are offered.

- ``'nullspace'`` (exact, fast) for one degree of redundancy (8 cables, rank 7):
  every solution is ``f = f_p + lambda n`` with the unit null vector n of
  J^T (signed so that ``sum(n) >= 0``: increasing lambda raises the internal
  pretension) and the minimum-norm particular solution f_p. The bounds give
  an interval ``[lo, hi]`` of lambda; the problem is feasible iff ``lo <= hi``.
  Choice inside the interval (for control):

  * default (``f_ref=None``): the lambda that maximises the smallest distance
    of any tension to its bounds (exact 1-D max-min). Every cable stays as
    far as possible from going slack and from overload, and the choice is
    continuous along a trajectory, as a controller needs;
  * with a reference ``f_ref`` (e.g. a pretension): the tension closest to it
    in the 2-norm, ``lambda = clip(n . (f_ref - f_p), lo, hi)`` (Pott's
    closed-form method for ``f_ref = (f_min + f_max)/2``, made exact for one
    redundancy by clipping to the feasible interval instead of failing).
- ``'lp'`` (general, any number of cables; scipy HiGHS): maximise the
  margin t subject to ``-J^T f = w`` and ``f_min + t <= f <= f_max - t``.
  Feasible iff the optimal t >= 0.

One wrench goes through the compiled kernel of
:mod:`cdpr_kinematics.tension_nullspace`; many at once through the
vectorised :func:`feasible_tension_interval` (an SVD per pose), with the
same choice of lambda.

Infeasible results are returned, not raised: ``feasible`` is False and
``violated = (cable index, 'f_min' | 'f_max')`` names the worst bound.
"""

from dataclasses import dataclass
import math

from cdpr_kinematics.jit import kernel_array
from cdpr_kinematics.tension_nullspace import nullspace_tensions, OK, SINGULAR
from cdpr_kinematics.validation import as_batch, finite_result, ModelInputError
import numpy as np

__all__ = ['TensionInterval', 'TensionSolution', 'distribute_tensions',
           'feasible_tension_interval']

#: Names of the bounds in ``TensionSolution.violated``, by the kernel's bound code.
_BOUND_NAMES = ('f_min', 'f_max')

#: Relative rank tolerance of J^T (smallest / largest singular value).
RANK_TOLERANCE = 1e-10


@dataclass(frozen=True)
class TensionSolution:
    """
    Result of :func:`distribute_tensions`.

    Attributes
    ----------
    tensions : ndarray, shape (m,)
        Cable tensions [N] (also returned when infeasible: the least-bad choice).
    feasible : bool
        True if ``f_min <= tensions <= f_max`` and the wrench is produced.
    interval : tuple of float or None
        ``(lo, hi)`` of the null-space parameter lambda [N] (nullspace
        method; ``lo > hi`` when infeasible), None for the LP method.
    margin : float
        Smallest distance of a tension to its bounds [N]; negative if a bound
        is violated.
    violated : tuple or None
        ``(index, 'f_min' | 'f_max')`` of the worst violated bound, None if feasible
        (or if no tension at all can produce the wrench, see ``message``).
    method : str
        ``'nullspace'`` or ``'lp'``.
    residual : float
        ``max |-J^T f - w|`` [N, N m].
    nullspace : ndarray, shape (m,) or None
        Unit null vector n of J^T (nullspace method).
    message : str
        Human-readable summary.

    """

    tensions: np.ndarray
    feasible: bool
    interval: object
    margin: float
    violated: object
    method: str
    residual: float
    nullspace: object = None
    message: str = ''


def _bound_array(name, value, m):
    """Return a bound vector as a float array (m,) (scalars are broadcast), finite or not."""
    if type(value) is np.ndarray and value.shape == (m,) and value.dtype == np.float64:
        return value
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ModelInputError('%s must be a number or %d numbers [N], got %r'
                              % (name, m, value)) from error
    if array.ndim == 0:
        array = np.full(m, float(array))
    if array.shape != (m,):
        raise ModelInputError('%s must have shape (%d,), got %s' % (name, m, array.shape))
    return array


def _bounds(name, value, m):
    """Return a validated bound vector, float array (m,) (scalars are broadcast)."""
    return as_batch(name, _bound_array(name, value, m), (m,), allow_batch=False)


def _as_arrays(jac, wrench, f_min, f_max, f_ref):
    """Return the inputs as float arrays of consistent shapes (values not yet checked)."""
    try:
        jac = np.asarray(jac, dtype=float)       # the kernel call makes its own C copy
        wrench = np.asarray(wrench, dtype=float)
    except (TypeError, ValueError) as error:
        raise ModelInputError('J and wrench must be numeric arrays') from error
    if jac.ndim != 2 or jac.shape[0] < jac.shape[1] or jac.shape[1] < 1:
        raise ModelInputError('Jacobian J must have shape (m cables, n dof), m >= n, got %s'
                              % (jac.shape,))
    m, n = jac.shape
    if wrench.shape != (n,):
        raise ModelInputError('wrench must have shape (%d,) to match J %s, got %s'
                              % (n, jac.shape, wrench.shape))
    f_min = _bound_array('f_min', f_min, m)
    f_max = _bound_array('f_max', f_max, m)
    if f_ref is not None:
        f_ref = _bound_array('f_ref', f_ref, m)
    return jac, wrench, f_min, f_max, f_ref


def _check_values(jac, wrench, f_min, f_max, f_ref):
    """Raise ModelInputError for NaN or infinite entries or f_min > f_max (arrays given)."""
    m, n = jac.shape
    as_batch('Jacobian J', jac, (m, n))
    as_batch('wrench', wrench, (n,))
    _bounds('f_min', f_min, m)
    _bounds('f_max', f_max, m)
    if f_ref is not None:
        _bounds('f_ref', f_ref, m)
    bad = np.flatnonzero(f_min > f_max)
    if bad.size:
        raise ModelInputError('f_min[%d] = %g must not exceed f_max[%d] = %g'
                              % (bad[0], f_min[bad[0]], bad[0], f_max[bad[0]]))


def _margin(tensions, f_min, f_max):
    """Return (margin [N], (index, bound) of the smallest slack); lists or arrays."""
    best = math.inf
    worst = None
    for k, (f, a, b) in enumerate(zip(tensions, f_min, f_max)):
        if f - a < best:
            best, worst = f - a, (k, 'f_min')
        if b - f < best:
            best, worst = b - f, (k, 'f_max')
    return float(best), worst


def _solve_nullspace(jac, wrench, f_min, f_max, f_ref):
    """Return the null-space TensionSolution, or None if J^T is rank deficient."""
    tensions = np.empty(jac.shape[0])
    null = np.empty(jac.shape[0])
    status, lo, hi, feasible, margin, worst, bound, residual = nullspace_tensions(
        kernel_array(jac), kernel_array(wrench), kernel_array(f_min), kernel_array(f_max),
        kernel_array(f_min if f_ref is None else f_ref), f_ref is not None, tensions, null)
    if status == SINGULAR:
        return None
    if status != OK:
        # Not finite, or f_min > f_max: the validating path names the culprit.
        _check_values(jac, wrench, f_min, f_max, f_ref)
        raise ModelInputError('tension distribution input is not finite')
    if feasible:
        message = 'feasible, margin %.6g N' % margin
        violated = None
    else:
        violated = (worst, _BOUND_NAMES[bound])
        message = 'infeasible: cable %d violates %s by %.6g N' % (
            violated[0], violated[1], -margin)
    return TensionSolution(tensions, feasible, (lo, hi), margin, violated, 'nullspace',
                           residual, null, message)


def _solve_lp(jac, wrench, f_min, f_max):
    from scipy.optimize import linprog   # imported here: scipy is slow to import

    a_mat = -jac.T
    n, m = a_mat.shape
    eye = np.eye(m)
    ones = np.ones((m, 1))
    a_ub = np.block([[-eye, ones], [eye, ones]])
    b_ub = np.concatenate([-f_min, f_max])
    a_eq = np.hstack([a_mat, np.zeros((n, 1))])
    cost = np.zeros(m + 1)
    cost[-1] = -1.0
    t_cap = 0.5 * float(np.min(f_max - f_min))
    bounds = [(None, None)] * m + [(None, t_cap)]
    result = linprog(cost, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=wrench, bounds=bounds,
                     method='highs')
    if result.status != 0 or result.x is None:
        # No tension vector at all produces this wrench (J^T rank deficient
        # and w outside its range): report the least-squares tensions.
        tensions = np.linalg.lstsq(a_mat, wrench, rcond=None)[0]
        margin, _ = _margin(tensions, f_min, f_max)
        residual = float(np.abs(a_mat @ tensions - wrench).max())
        return TensionSolution(tensions, False, None, margin, None, 'lp', residual, None,
                               'infeasible: no cable tensions produce this wrench (%s)'
                               % result.message)
    tensions = result.x[:m]
    margin, worst = _margin(tensions, f_min, f_max)
    residual = float(np.abs(a_mat @ tensions - wrench).max())
    feasible = margin >= -1e-9 * (1.0 + float(np.abs(f_max).max()))
    if feasible:
        return TensionSolution(tensions, True, None, margin, None, 'lp', residual, None,
                               'feasible, margin %.6g N' % margin)
    return TensionSolution(tensions, False, None, margin, worst, 'lp', residual, None,
                           'infeasible: cable %d violates %s by %.6g N'
                           % (worst[0], worst[1], -margin))


def distribute_tensions(J, wrench, f_min, f_max, f_ref=None, method='auto'):
    """
    Return cable tensions f with ``-J^T f = wrench`` and ``f_min <= f <= f_max``.

    Parameters
    ----------
    J : array_like, shape (m, n)
        Jacobian (Eq. 32: m = 8 cables, n = 7), ``l_dot = J X_dot``.
    wrench : array_like, shape (n,)
        Required generalized force ``M X_ddot + c + G`` [N, N m].
    f_min, f_max : array_like, shape (m,) or scalar
        Tension bounds [N].
    f_ref : array_like, shape (m,), optional
        Reference tensions [N]: the nullspace method then picks the feasible
        tension closest to it. Default None: the tension with the largest
        smallest margin to the bounds (see module doc).
    method : {'auto', 'nullspace', 'lp'}
        ``'auto'``: nullspace for one degree of redundancy with full rank,
        otherwise LP.

    Returns
    -------
    TensionSolution

    Raises
    ------
    ModelInputError
        Wrong shapes, NaN, tensions that overflow, ``f_min > f_max``, unknown method, or
        ``'nullspace'`` requested for a system that does not have exactly one
        degree of redundancy at full rank.

    """
    if method not in ('auto', 'nullspace', 'lp'):
        raise ModelInputError("method must be 'auto', 'nullspace' or 'lp', got %r" % (method,))
    jac, wrench, f_min, f_max, f_ref = _as_arrays(J, wrench, f_min, f_max, f_ref)
    m, n = jac.shape
    if method != 'lp' and m == n + 1:
        # The kernel checks the values itself (NaN, f_min > f_max).
        solution = _solve_nullspace(jac, wrench, f_min, f_max, f_ref)
        if solution is not None:
            return _finite_solution(solution)
    else:
        _check_values(jac, wrench, f_min, f_max, f_ref)
    if method == 'nullspace':
        raise ModelInputError(
            'nullspace method needs J of shape (n+1, n) with rank n; got %s of rank %d'
            % (jac.shape, np.linalg.matrix_rank(jac)))
    return _finite_solution(_solve_lp(jac, wrench, f_min, f_max))


def _finite_solution(solution):
    """Raise ModelInputError if the tensions overflowed (a wrench near 1e308)."""
    finite_result('cable tensions', solution.tensions, ModelInputError)
    return solution


class TensionInterval:
    """
    Vectorised null-space result of :func:`feasible_tension_interval`.

    Attributes
    ----------
    lower, upper : ndarray, shape (...)
        Interval of lambda [N]; empty (lower > upper) when infeasible.
    particular : ndarray, shape (..., m)
        Minimum-norm particular solution f_p [N].
    nullspace : ndarray, shape (..., m)
        Unit null vector n (sum >= 0).
    full_rank : ndarray of bool, shape (...)
        False where J^T is rank deficient (then ``feasible`` is False; use the
        LP method of :func:`distribute_tensions` for those poses).
    feasible : ndarray of bool, shape (...)
    tensions : ndarray, shape (..., m)
        The tensions :func:`distribute_tensions` would choose where feasible [N].
    margin : ndarray, shape (...)
        Smallest slack of ``tensions`` to the bounds [N] (negative: infeasible).

    """

    __slots__ = ('lower', 'upper', 'particular', 'nullspace', 'full_rank', 'feasible',
                 'tensions', 'margin')

    def __init__(self, **values):
        """Store the arrays given by name."""
        for key in self.__slots__:
            setattr(self, key, values[key])


def _max_margin_lambda_batch(f_p, null, small, f_min, f_max, lower, upper):
    """Vectorised :func:`_max_margin_lambda`: best of all envelope crossings, shape (...)."""
    c = np.where(small, 0.0, np.abs(null))
    pos = null >= 0.0
    alpha = np.where(pos, f_p - f_min, f_max - f_p)             # increasing lines
    beta = np.where(pos, f_max - f_p, f_p - f_min)              # decreasing lines
    denom = c[..., :, None] + c[..., None, :]
    cross = (beta[..., None, :] - alpha[..., :, None]) / np.where(denom > 0.0, denom, 1.0)
    cand = cross.reshape(cross.shape[:-2] + (-1,))
    cand = np.concatenate([cand, lower[..., None], upper[..., None]], axis=-1)
    cand = np.clip(cand, lower[..., None], upper[..., None])
    cand = np.where(np.isfinite(cand), cand, 0.0)
    slack = np.minimum(alpha[..., None, :] + c[..., None, :] * cand[..., :, None],
                       beta[..., None, :] - c[..., None, :] * cand[..., :, None]).min(axis=-1)
    best = np.argmax(slack, axis=-1)
    return np.take_along_axis(cand, best[..., None], axis=-1)[..., 0]


def feasible_tension_interval(J, wrench, f_min, f_max, f_ref=None):
    """
    Return the feasible null-space interval for many poses or wrenches at once.

    Parameters
    ----------
    J : array_like, shape (..., m, m-1)
        Jacobians (one degree of redundancy, e.g. (..., 8, 7)).
    wrench : array_like, shape (..., m-1)
        Required generalized forces [N, N m]; broadcast against J.
    f_min, f_max : array_like, shape (m,) or scalar
        Tension bounds [N].
    f_ref : array_like, shape (m,), optional
        Reference tensions; default None: maximise the smallest margin, as
        :func:`distribute_tensions` does.

    Returns
    -------
    TensionInterval

    """
    jac = np.asarray(J, dtype=float)
    if jac.ndim < 2 or jac.shape[-2] != jac.shape[-1] + 1:
        raise ModelInputError('J must have shape (..., m, m-1), got %s' % (jac.shape,))
    m, n = jac.shape[-2:]
    jac = as_batch('Jacobian J', jac, (m, n))
    wrench = as_batch('wrench', wrench, (n,))
    f_min = _bounds('f_min', f_min, m)
    f_max = _bounds('f_max', f_max, m)
    if np.any(f_min > f_max):
        raise ModelInputError('f_min must not exceed f_max')
    if f_ref is not None:
        f_ref = _bounds('f_ref', f_ref, m)
    a_mat = -np.swapaxes(jac, -1, -2)                         # (..., n, m)
    shape = np.broadcast_shapes(a_mat.shape[:-2], wrench.shape[:-1])
    a_mat = np.broadcast_to(a_mat, shape + (n, m))
    wrench = np.broadcast_to(wrench, shape + (n,))
    u, s, vt = np.linalg.svd(a_mat)
    full_rank = s[..., -1] > RANK_TOLERANCE * s[..., 0]
    safe_s = np.where(full_rank[..., None], s, 1.0)
    coeff = np.einsum('...ji,...j->...i', u, wrench) / safe_s   # (..., n)
    f_p = np.einsum('...i,...im->...m', coeff, vt[..., :n, :])
    null = vt[..., n, :]
    null = np.where((null.sum(axis=-1) < 0.0)[..., None], -null, null)
    small = np.abs(null) < 1e-12
    safe_n = np.where(small, 1.0, null)
    a = (f_min - f_p) / safe_n
    b = (f_max - f_p) / safe_n
    low = np.where(small, -np.inf, np.minimum(a, b))
    high = np.where(small, np.inf, np.maximum(a, b))
    fixed_ok = np.all(~small | ((f_p >= f_min) & (f_p <= f_max)), axis=-1)
    lower = low.max(axis=-1)
    upper = high.min(axis=-1)
    feasible = full_rank & fixed_ok & (lower <= upper)
    if f_ref is None:
        lam = _max_margin_lambda_batch(f_p, null, small, f_min, f_max, lower, upper)
    else:
        lam = np.clip(np.einsum('...m,...m->...', null, f_ref - f_p), lower, upper)
    lam = np.where(feasible, lam, 0.5 * (lower + upper))
    lam = np.where(np.isfinite(lam), lam, 0.0)
    tensions = f_p + lam[..., None] * null
    margin = np.minimum(tensions - f_min, f_max - tensions).min(axis=-1)
    return TensionInterval(lower=lower, upper=upper, particular=f_p, nullspace=null,
                           full_rank=full_rank, feasible=feasible, tensions=tensions,
                           margin=margin)


def distribute_tensions_batch(J, wrench, f_min, f_max, f_ref=None):
    """
    Return the tensions of many poses: the batched interval, the LP where J^T is singular.

    Parameters
    ----------
    J : array_like, shape (N, m, m-1)
        Jacobians (e.g. (N, 8, 7)).
    wrench : array_like, shape (N, m-1)
        Required generalized forces [N, N m].
    f_min, f_max : array_like, shape (m,) or scalar
        Tension bounds [N].
    f_ref : array_like, shape (m,), optional
        Reference tensions, as for :func:`distribute_tensions`.

    Returns
    -------
    tensions : ndarray, shape (N, m)
        f solving -J^T f = wrench [N] (rank-deficient poses by the general
        method of :func:`distribute_tensions`, one by one).
    feasible : ndarray of bool, shape (N,)
    margin : ndarray, shape (N,)
        Distance to the nearest tension bound [N].

    """
    jac = np.asarray(J, dtype=float)
    batch = feasible_tension_interval(jac, wrench, f_min, f_max, f_ref=f_ref)
    m = jac.shape[-2]
    tensions = np.array(batch.tensions, dtype=float).reshape(-1, m)
    feasible = np.array(batch.feasible, dtype=bool).reshape(-1)
    margin = np.array(batch.margin, dtype=float).reshape(-1)
    jac = jac.reshape(-1, m, m - 1)
    wrench = np.broadcast_to(np.asarray(wrench, dtype=float), batch.particular.shape[:-1]
                             + (m - 1,)).reshape(-1, m - 1)
    for k in np.flatnonzero(~np.asarray(batch.full_rank).reshape(-1)):
        solution = distribute_tensions(jac[k], wrench[k], f_min, f_max, f_ref=f_ref)
        tensions[k] = solution.tensions
        feasible[k] = bool(solution.feasible)
        margin[k] = float(solution.margin)
    return tensions, feasible, margin
