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
Compiled kernel of the null-space tension distribution (one degree of redundancy).

The method of :mod:`cdpr_kinematics.tension_distribution` for one wrench,
as one numba kernel (see :mod:`cdpr_kinematics.jit`): tensions f of m = n + 1
cables with ``-J^T f = w`` (J of Eq. 32, w = M X_ddot + c + G) and
``f_min <= f <= f_max`` (Eq. 62) are ``f = f_p + lambda n``, with

- n the unit null vector of J^T, signed so that ``sum(n) >= 0``;
- f_p the minimum-norm particular solution (orthogonal to n);
- lambda in the interval ``[lo, hi]`` where every bound holds.

Both n and f_p come from one square solve: with row k of J set aside,
``J_rest^T [x | y] = [J_k | w]`` gives ``n ~ (-x, 1 at k)`` and a particular
solution ``(-y, 0 at k)`` (LU with partial pivoting, 2 right-hand sides); k is
re-chosen as the largest null-vector component when the first choice gives
components above 4 (a poorly conditioned block).
"""

import math

from cdpr_kinematics.jit import kernel
from cdpr_kinematics.small_linalg import solve_in_place
import numpy as np

__all__ = ['OK', 'NOT_FINITE', 'BOUNDS_CROSSED', 'SINGULAR', 'nullspace_tensions']

#: Status codes of :func:`nullspace_tensions`.
OK, NOT_FINITE, BOUNDS_CROSSED, SINGULAR = 0, 1, 2, 3
#: Null-vector components below this do not depend on lambda (|n_k| < 1e-12).
_ZERO_COMPONENT = 1e-12
#: A null vector of norm >= 1e8 before normalisation means J^T is rank deficient.
_RANK_LIMIT = 1e8


@kernel
def _solve_rest(jac, wrench, k, a, rhs):
    """
    Solve ``J_rest^T [x | y] = [J_k | w]`` in place; return False if singular.

    ``a`` (n, n) and ``rhs`` (n, 2) are work arrays; on return ``rhs[:, 0]``
    holds x and ``rhs[:, 1]`` holds y.
    """
    m, n = jac.shape
    for i in range(n):
        col = 0
        for j in range(m):
            if j != k:
                a[i, col] = jac[j, i]
                col += 1
        rhs[i, 0] = jac[k, i]
        rhs[i, 1] = wrench[i]
    return solve_in_place(a, rhs)


@kernel
def _basis(jac, wrench, particular, null):
    """Fill f_p (m,) and the unit null vector n (m,); return False if J^T is rank deficient."""
    m, n = jac.shape
    a = np.empty((n, n))
    rhs = np.empty((n, 2))
    k = m - 1
    for attempt in range(2):
        if not _solve_rest(jac, wrench, k, a, rhs):
            return False
        size = 0.0
        big = 0
        for i in range(n):
            if abs(rhs[i, 0]) > size:
                size = abs(rhs[i, 0])
                big = i
        if size <= 4.0 or attempt == 1:
            break
        k = big if big < k else big + 1
    # neg_n = (x with -1 inserted at k), neg_f = (y with 0 at k): n ~ -neg_n, f ~ -neg_f.
    i = 0
    for j in range(m):
        if j == k:
            null[j] = -1.0
            particular[j] = 0.0
        else:
            null[j] = rhs[i, 0]
            particular[j] = rhs[i, 1]
            i += 1
    norm2 = 0.0
    total = 0.0
    for j in range(m):
        norm2 += null[j] * null[j]
        total += null[j]
        if not math.isfinite(particular[j]):
            return False
    norm = math.sqrt(norm2)
    if not (math.isfinite(norm) and norm < _RANK_LIMIT):
        return False
    if total <= 0.0:
        norm = -norm
    proj = 0.0
    for j in range(m):
        null[j] /= norm
        proj += particular[j] * null[j]
    for j in range(m):
        particular[j] = proj * null[j] - particular[j]
    return True


@kernel
def _max_margin_lambda(particular, null, f_min, f_max, lo, hi):
    """
    Return the lambda in [lo, hi] that maximises the smallest slack to the bounds.

    Cable k gives a rising slack line ``alpha_k + c_k lambda`` and a falling
    one ``beta_k - c_k lambda`` (c_k = |n_k|); the optimum is where the lower
    envelopes of the two families cross, found by bracketed Newton steps on
    the active lines (exact for piecewise-linear envelopes).
    """
    m = null.shape[0]
    alpha = np.empty(m)
    beta = np.empty(m)
    slope = np.empty(m)
    count = 0
    for j in range(m):
        nk = null[j]
        if abs(nk) < _ZERO_COMPONENT:
            continue
        p = particular[j]
        if nk > 0.0:
            alpha[count], beta[count], slope[count] = p - f_min[j], f_max[j] - p, nk
        else:
            alpha[count], beta[count], slope[count] = f_max[j] - p, p - f_min[j], -nk
        count += 1
    if count == 0:
        return 0.0
    left, right = lo, hi
    lam = 0.5 * (lo + hi)
    for _ in range(2 * count + 4):
        e_inc = math.inf
        e_dec = math.inf
        i_inc = i_dec = 0
        for j in range(count):
            v = alpha[j] + slope[j] * lam
            if v < e_inc:
                e_inc, i_inc = v, j
        for j in range(count):
            v = beta[j] - slope[j] * lam
            if v < e_dec:
                e_dec, i_dec = v, j
        gap = e_inc - e_dec
        if abs(gap) <= 1e-12 * (1.0 + abs(e_inc)):
            break
        if gap < 0.0:
            left = lam
        else:
            right = lam
        new = (beta[i_dec] - alpha[i_inc]) / (slope[i_inc] + slope[i_dec])
        lam = new if left < new < right else 0.5 * (left + right)
    return lam


@kernel
def _all_finite(values):
    for v in values.flat:
        if not math.isfinite(v):
            return False
    return True


@kernel
def nullspace_tensions(jac, wrench, f_min, f_max, f_ref, use_ref, tensions, null):
    """
    Distribute the tensions of one wrench by the null-space method.

    Parameters
    ----------
    jac : ndarray, shape (m, m-1)
        Jacobian J of Eq. (32).
    wrench : ndarray, shape (m-1,)
        Required generalized force [N, N m].
    f_min, f_max : ndarray, shape (m,)
        Tension bounds [N].
    f_ref : ndarray, shape (m,)
        Reference tensions [N], used when ``use_ref`` is True: lambda then
        gives the feasible tensions closest to it, ``clip(n . (f_ref - f_p))``;
        otherwise the tensions with the largest smallest margin.
    use_ref : bool
        See ``f_ref``.
    tensions, null : ndarray, shape (m,)
        Output: the chosen tensions [N] and the unit null vector n.

    Returns
    -------
    status : int
        OK, NOT_FINITE (a NaN or infinity in the input), BOUNDS_CROSSED
        (``f_min[i] > f_max[i]``, i in ``worst``) or SINGULAR (J^T rank < m-1);
        the other values are meaningful for OK only.
    lo, hi : float
        Feasible interval of lambda [N] (``lo > hi``: infeasible).
    feasible : bool
        ``lo <= hi`` and every tension independent of lambda within its bounds.
    margin : float
        Smallest slack of the tensions to their bounds [N].
    worst, bound : int
        Cable and bound (0 f_min, 1 f_max) of the worst violation when
        infeasible (a lambda-independent violation first), else -1, -1.
    residual : float
        ``max |-J^T f - w|`` [N, N m].

    """
    m = jac.shape[0]
    if not (_all_finite(jac) and _all_finite(wrench) and _all_finite(f_min)
            and _all_finite(f_max) and (not use_ref or _all_finite(f_ref))):
        return NOT_FINITE, 0.0, 0.0, False, 0.0, -1, -1, 0.0
    for j in range(m):
        if f_min[j] > f_max[j]:
            return BOUNDS_CROSSED, 0.0, 0.0, False, 0.0, j, -1, 0.0
    particular = np.empty(m)
    if not _basis(jac, wrench, particular, null):
        return SINGULAR, 0.0, 0.0, False, 0.0, -1, -1, 0.0
    # The interval of lambda, Eq. (62) per cable.
    lo, hi = -math.inf, math.inf
    k_lo = k_hi = -1
    fixed, fixed_bound, worst_fixed = -1, -1, 0.0
    for j in range(m):
        p, nk, a, b = particular[j], null[j], f_min[j], f_max[j]
        if abs(nk) < _ZERO_COMPONENT:
            # This tension does not depend on lambda.
            if p < a and a - p > worst_fixed:
                fixed, fixed_bound, worst_fixed = j, 0, a - p
            elif p > b and p - b > worst_fixed:
                fixed, fixed_bound, worst_fixed = j, 1, p - b
            continue
        low, high = (a - p) / nk, (b - p) / nk
        if nk < 0.0:
            low, high = high, low
        if low > lo:
            lo, k_lo = low, j
        if high < hi:
            hi, k_hi = high, j
    feasible = lo <= hi and fixed < 0
    if lo > hi:
        # Split the conflict so that both binding cables miss their bound by
        # the same force (minimises the largest violation in N).
        wa, wb = abs(null[k_lo]), abs(null[k_hi])
        lam = (lo * wa + hi * wb) / (wa + wb)
    elif use_ref:
        lam = 0.0
        for j in range(m):
            lam += null[j] * (f_ref[j] - particular[j])
        lam = min(max(lam, lo), hi)
    else:
        lam = _max_margin_lambda(particular, null, f_min, f_max, lo, hi)
    margin = math.inf
    worst, bound = -1, -1
    for j in range(m):
        f = particular[j] + lam * null[j]
        tensions[j] = f
        if f - f_min[j] < margin:
            margin, worst, bound = f - f_min[j], j, 0
        if f_max[j] - f < margin:
            margin, worst, bound = f_max[j] - f, j, 1
    residual = 0.0
    for i in range(m - 1):
        total = wrench[i]
        for j in range(m):
            total += tensions[j] * jac[j, i]
        residual = max(residual, abs(total))
    if feasible:
        worst, bound = -1, -1
    elif fixed >= 0:
        worst, bound = fixed, fixed_bound
    return OK, lo, hi, feasible, margin, worst, bound, residual
