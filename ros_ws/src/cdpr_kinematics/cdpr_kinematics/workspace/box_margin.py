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
Compiled tension margin of one pose over the vertices of an acceleration box, Eq. (61)-(63).

The single-pose kernel of :mod:`cdpr_kinematics.workspace.criterion` (see its
module doc for the method). With cable m set aside, one LU solve of
``J_rest^T [x | Y_0 | Y_a] = [J_m | w_0 | W]`` gives the null vector
``n ~ (-x, 1)`` and, for every vertex a, the particular tensions
``F(a) = -(Y_0 + Y_a a)`` (and 0 for cable m). The margin of a vertex is the
exact one-dimensional max-min over lambda: the smallest, over pairs of a
rising bound line p and a falling one q, of their intersection height
``r_p s_q / (s_p + s_q) + f_q s_p / (s_p + s_q)`` (s = |n|).
"""

import math

from cdpr_kinematics.jit import kernel
from cdpr_kinematics.small_linalg import solve_in_place
import numpy as np

__all__ = ['box_margin']


@kernel
def box_margin(jac, wrench0, wrench_matrix, accelerations, f_min, f_max, condition_limit,
               zero_component):
    """
    Return the tension margin [N] of one pose over the acceleration vertices.

    Parameters
    ----------
    jac : ndarray, shape (m, m-1)
        Jacobian of Eq. (32).
    wrench0 : ndarray, shape (m-1,)
        c + G [N, N m].
    wrench_matrix : ndarray, shape (m-1, 5)
        Columns of M for the pose accelerations.
    accelerations : ndarray, shape (K, 5)
        Box vertices [m/s^2, rad/s^2].
    f_min, f_max : ndarray, shape (m,)
        Tension bounds [N].
    condition_limit : float
        Largest accepted ``|(x, 1)|``: beyond it the set-aside block is
        badly conditioned.
    zero_component : float
        Smallest accepted ``|n_k|``.

    Returns
    -------
    float
        Smallest over vertices of the best smallest slack [N]; NaN where the
        LU block is badly conditioned, singular or a null-vector component
        vanishes (the caller then takes the QR path).

    """
    m, n = jac.shape
    n_acc = wrench_matrix.shape[1]
    a = np.empty((n, n))
    rhs = np.empty((n, 2 + n_acc))
    for i in range(n):
        for j in range(n):
            a[i, j] = jac[j, i]
        rhs[i, 0] = jac[n, i]
        rhs[i, 1] = wrench0[i]
        for j in range(n_acc):
            rhs[i, 2 + j] = wrench_matrix[i, j]
    if not solve_in_place(a, rhs):
        return math.nan
    norm2 = 1.0
    for i in range(n):
        norm2 += rhs[i, 0] * rhs[i, 0]
    if not norm2 < condition_limit * condition_limit:
        return math.nan
    norm = math.sqrt(norm2)
    null = np.empty(m)
    for i in range(n):
        null[i] = -rhs[i, 0] / norm
    null[n] = 1.0 / norm
    size = np.abs(null)
    for i in range(m):
        if not size[i] > zero_component:
            return math.nan
    # Weights of the pair (p rising, q falling).
    weight_p = np.empty((m, m))
    weight_q = np.empty((m, m))
    for p in range(m):
        for q in range(m):
            denom = size[p] + size[q]
            weight_p[p, q] = size[q] / denom
            weight_q[p, q] = size[p] / denom
    rising = np.empty(m)
    falling = np.empty(m)
    best = math.inf
    for v in range(accelerations.shape[0]):
        for i in range(m):
            if i < n:
                neg_f = rhs[i, 1]
                for j in range(n_acc):
                    neg_f += rhs[i, 2 + j] * accelerations[v, j]
                low = -(neg_f + f_min[i])          # F - f_min
                high = f_max[i] + neg_f            # f_max - F
            else:
                low = -f_min[i]
                high = f_max[i]
            if null[i] > 0.0:
                rising[i], falling[i] = low, high
            else:
                rising[i], falling[i] = high, low
        for p in range(m):
            for q in range(m):
                height = rising[p] * weight_p[p, q] + falling[q] * weight_q[p, q]
                if height < best:
                    best = height
    return best
