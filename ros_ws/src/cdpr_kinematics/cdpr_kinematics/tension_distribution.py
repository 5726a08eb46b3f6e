# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Cable tension distribution: tensions within bounds that produce a required wrench.

The tensions f (m cables) solve ``-J^T f = w`` (design notes Sec. 4; J as in
Eq. 32, w = M X_ddot + c + G from :mod:`cdpr_kinematics.dynamics`) with
``f_min <= f <= f_max`` (Eq. 62).

Two methods are offered.

- ``'nullspace'`` (exact, fast) for one degree of redundancy (8 cables, rank 7):
  every solution is ``f = f_p + lambda n`` with the unit null vector n of
  J^T (signed so that ``sum(n) >= 0``: increasing lambda raises the internal
  pretension) and the minimum-norm particular solution f_p. The bounds give
  an interval ``[lo, hi]`` of lambda; the problem is feasible iff ``lo <= hi``.
  Choice inside the interval (for control):

  * default (``f_ref=None``): the lambda that maximises the smallest distance
    of any tension to its bounds (exact 1-D max-min, see
    :func:`_max_margin_lambda`). Every cable stays as far as possible from
    going slack and from overload, and the choice is continuous along a
    trajectory, as a controller needs;
  * with a reference ``f_ref`` (e.g. a pretension): the tension closest to it
    in the 2-norm, ``lambda = clip(n . (f_ref - f_p), lo, hi)`` (Pott's
    closed-form method for ``f_ref = (f_min + f_max)/2``, made exact for one
    redundancy by clipping to the feasible interval instead of failing).
- ``'lp'`` (general, any number of cables; scipy HiGHS): maximise the
  margin t subject to ``-J^T f = w`` and ``f_min + t <= f <= f_max - t``.
  Feasible iff the optimal t >= 0.

Infeasible results are returned, not raised: ``feasible`` is False and
``violated = (cable index, 'f_min' | 'f_max')`` names the worst bound.
"""

from dataclasses import dataclass
from itertools import repeat
import math
from operator import gt, mul, sub, truediv

from cdpr_kinematics._validation import as_batch, ModelInputError
import numpy as np
# Imported here, not on first use, so that no call in a control loop pays for it.
from scipy.linalg import lapack

__all__ = ['TensionInterval', 'TensionSolution', 'distribute_tensions',
           'feasible_tension_interval']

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


def _bounds(name, value, m):
    """Return (array (m,), list) of a validated bound vector (scalars are broadcast)."""
    if type(value) is np.ndarray and value.shape == (m,) and value.dtype == np.float64:
        values = value.tolist()
        if all(map(math.isfinite, values)):
            return value, values
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(m, float(array))
    array = as_batch(name, array, (m,), allow_batch=False)
    return array, array.tolist()


def _check_inputs(jac, wrench, f_min, f_max, f_ref):
    try:
        jac = np.asarray(jac, dtype=float)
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
    f_min, f_min_l = _bounds('f_min', f_min, m)
    f_max, f_max_l = _bounds('f_max', f_max, m)
    wrench_l = wrench.tolist()
    # A NaN or an infinity anywhere makes the plain sum non-finite.
    if not math.isfinite(sum(map(sum, jac.tolist())) + sum(wrench_l)):
        as_batch('Jacobian J', jac, (m, n))
        as_batch('wrench', wrench, (n,))
        raise ModelInputError('J or wrench is too large to be finite')
    if any(map(gt, f_min_l, f_max_l)):
        bad = list(map(gt, f_min_l, f_max_l)).index(True)
        raise ModelInputError('f_min[%d] = %g must not exceed f_max[%d] = %g'
                              % (bad, f_min_l[bad], bad, f_max_l[bad]))
    if f_ref is not None:
        f_ref = _bounds('f_ref', f_ref, m)[1]
    return jac, wrench, f_min, f_max, f_ref, (wrench_l, f_min_l, f_max_l)


def _nullspace_basis(jac, wrench):
    """
    Return (f_p, n) as lists for a full-rank J^T of shape (m-1, m), or None.

    A column k of ``A = -J^T`` is set aside (n_k = 1) and the square rest is
    solved for both the null vector and a particular solution (one LAPACK
    ``dgesv`` call through scipy: a fifth of the call overhead of
    ``numpy.linalg.solve`` for these 7x7 systems); k is re-chosen as the
    largest null-vector component if the first choice is poorly conditioned.
    Returns the unit null vector (sum >= 0) and the minimum-norm particular
    solution. The element-wise work is done by ``map`` over ``operator``
    functions (no interpreted loop per element).
    """
    m = jac.shape[0]
    k = m - 1
    rhs = np.empty((2, m - 1))
    for attempt in range(2):
        # A_rest x = (w, -A_k) with A = -J^T  <=>  J_rest^T (-x) = (w, J_k):
        # solved for -x (the right-hand sides need no negation; negation is
        # exact in floating point, so the result is bitwise that of x).
        rhs[0] = wrench
        rhs[1] = jac[k]
        j_rest = jac[:k] if k == m - 1 else np.delete(jac, k, axis=0)
        _, _, sol, info = lapack.dgesv(j_rest.T, rhs.T)
        if info != 0:
            return None
        neg_f, neg_n = sol.T.tolist()
        sizes = list(map(abs, neg_n))
        size = max(sizes)
        if size <= 4.0 or attempt == 1:
            break
        big = sizes.index(size)                      # position in the rest
        k = big if big < k else big + 1
    neg_n.insert(k, -1.0)
    neg_f.insert(k, 0.0)
    norm = math.sqrt(sum(map(mul, neg_n, neg_n)))
    if not (math.isfinite(norm) and norm < 1e8) or not all(map(math.isfinite, neg_f)):
        return None                                  # rank deficient J^T
    # n = -neg_n / norm, with the sign that makes sum(n) >= 0.
    if sum(neg_n) <= 0.0:
        norm = -norm
    null = list(map(truediv, neg_n, repeat(norm)))
    proj = sum(map(mul, neg_f, null))
    f_p = list(map(sub, map(mul, repeat(proj), null), neg_f))
    return f_p, null


def _interval(f_p, null, f_min, f_max):
    """Return lo, hi, index of lo, index of hi, fixed violation (index, bound) or None."""
    lo, hi = -math.inf, math.inf
    k_lo = k_hi = -1
    fixed = None
    worst_fixed = 0.0
    for k, (p, nk, a, b) in enumerate(zip(f_p, null, f_min, f_max)):
        if abs(nk) < 1e-12:
            # This tension does not depend on lambda.
            if p < a and a - p > worst_fixed:
                fixed, worst_fixed = (k, 'f_min'), a - p
            elif p > b and p - b > worst_fixed:
                fixed, worst_fixed = (k, 'f_max'), p - b
            continue
        low, high = (a - p) / nk, (b - p) / nk
        if nk < 0.0:
            low, high = high, low
        if low > lo:
            lo, k_lo = low, k
        if high < hi:
            hi, k_hi = high, k
    return lo, hi, k_lo, k_hi, fixed


def _max_margin_lambda(f_p, null, f_min, f_max, lo, hi):
    """
    Return the lambda in [lo, hi] that maximises the smallest slack to the bounds.

    Each cable contributes an increasing slack line ``alpha_k + |n_k| lambda``
    and a decreasing one ``beta_k - |n_k| lambda``; the optimum is where the
    lower envelopes of the two families cross (exact for piecewise-linear
    envelopes: bracketed Newton steps on the active lines).
    """
    lines = [(p - a, b - p, nk) if nk > 0.0 else (b - p, p - a, -nk)
             for p, nk, a, b in zip(f_p, null, f_min, f_max) if abs(nk) >= 1e-12]
    inc = [(al, c) for al, _, c in lines]
    dec = [(be, c) for _, be, c in lines]
    if not inc:
        return 0.0
    left, right = lo, hi
    lam = 0.5 * (lo + hi)
    for _ in range(2 * len(inc) + 4):
        e_inc = e_dec = math.inf
        for al, c in inc:
            v = al + c * lam
            if v < e_inc:
                e_inc, a_inc = v, (al, c)
        for be, c in dec:
            v = be - c * lam
            if v < e_dec:
                e_dec, a_dec = v, (be, c)
        gap = e_inc - e_dec
        if abs(gap) <= 1e-12 * (1.0 + abs(e_inc)):
            break
        if gap < 0.0:
            left = lam
        else:
            right = lam
        new = (a_dec[0] - a_inc[0]) / (a_inc[1] + a_dec[1])
        lam = new if left < new < right else 0.5 * (left + right)
    return lam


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


def _solve_nullspace(jac, wrench, f_ref, lists):
    basis = _nullspace_basis(jac, wrench)
    if basis is None:
        return None
    f_p, null = basis
    wrench_l, f_min_l, f_max_l = lists
    lo, hi, k_lo, k_hi, fixed = _interval(f_p, null, f_min_l, f_max_l)
    feasible = lo <= hi and fixed is None
    if lo > hi:
        # Split the conflict so that both binding cables miss their bound by
        # the same force (minimises the largest violation in N).
        wa, wb = abs(null[k_lo]), abs(null[k_hi])
        lam = (lo * wa + hi * wb) / (wa + wb)
    elif f_ref is None:
        lam = _max_margin_lambda(f_p, null, f_min_l, f_max_l, lo, hi)
    else:
        lam = sum([n * (r - p) for n, r, p in zip(null, f_ref, f_p)])
        lam = min(max(lam, lo), hi)
    tension_list = [p + lam * n for p, n in zip(f_p, null)]
    tensions = np.array(tension_list)
    # max |-J^T f - w| = max |f J + w|: one small matrix product.
    residual = max(map(abs, (tensions @ jac + wrench).tolist()))
    if feasible:
        # The smallest slack (the worst bound is only reported when infeasible).
        margin = min(min(map(sub, tension_list, f_min_l)), min(map(sub, f_max_l, tension_list)))
        message = 'feasible, margin %.6g N' % margin
        violated = None
    else:
        margin, worst = _margin(tension_list, f_min_l, f_max_l)
        violated = fixed if fixed is not None else worst
        message = 'infeasible: cable %d violates %s by %.6g N' % (
            violated[0], violated[1], -margin)
    return TensionSolution(tensions, feasible, (lo, hi), margin, violated, 'nullspace',
                           residual, np.array(null), message)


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
        Wrong shapes, NaN, ``f_min > f_max``, unknown method, or
        ``'nullspace'`` requested for a system that does not have exactly one
        degree of redundancy at full rank.

    """
    if method not in ('auto', 'nullspace', 'lp'):
        raise ModelInputError("method must be 'auto', 'nullspace' or 'lp', got %r" % (method,))
    jac, wrench, f_min, f_max, f_ref, lists = _check_inputs(J, wrench, f_min, f_max, f_ref)
    m, n = jac.shape
    if method != 'lp' and m == n + 1:
        solution = _solve_nullspace(jac, wrench, f_ref, lists)
        if solution is not None:
            return solution
    if method == 'nullspace':
        raise ModelInputError(
            'nullspace method needs J of shape (n+1, n) with rank n; got %s of rank %d'
            % (jac.shape, np.linalg.matrix_rank(jac)))
    return _solve_lp(jac, wrench, f_min, f_max)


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
    f_min = _bounds('f_min', f_min, m)[0]
    f_max = _bounds('f_max', f_max, m)[0]
    if np.any(f_min > f_max):
        raise ModelInputError('f_min must not exceed f_max')
    if f_ref is not None:
        f_ref = _bounds('f_ref', f_ref, m)[0]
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
