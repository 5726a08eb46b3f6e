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
"""Dense linear algebra for the compiled kernels: small square systems in place."""

from cdpr_kinematics.jit import kernel

__all__ = ['solve_in_place']


@kernel
def solve_in_place(a, b):
    """
    Solve ``a x = b`` by Gaussian elimination with partial pivoting, in place.

    The LAPACK ``dgesv`` algorithm, unblocked, for the 5x5 to 8x8 systems of
    the single-pose kernels (numpy.linalg is not used inside kernels: it
    would tie the compiled code to scipy's LAPACK bindings).

    Parameters
    ----------
    a : ndarray, shape (n, n)
        Matrix; overwritten by its LU factors.
    b : ndarray, shape (n, r)
        Right-hand sides; overwritten by the solutions x.

    Returns
    -------
    bool
        False if a pivot is exactly zero (singular matrix; ``b`` is then
        partly overwritten), True otherwise.

    """
    n = a.shape[0]
    r = b.shape[1]
    for c in range(n):
        pivot = c
        best = abs(a[c, c])
        for i in range(c + 1, n):
            if abs(a[i, c]) > best:
                best = abs(a[i, c])
                pivot = i
        if best == 0.0:
            return False
        if pivot != c:
            for j in range(c, n):
                a[c, j], a[pivot, j] = a[pivot, j], a[c, j]
            for j in range(r):
                b[c, j], b[pivot, j] = b[pivot, j], b[c, j]
        for i in range(c + 1, n):
            factor = a[i, c] / a[c, c]
            if factor != 0.0:
                for j in range(c + 1, n):
                    a[i, j] -= factor * a[c, j]
                for j in range(r):
                    b[i, j] -= factor * b[c, j]
    for c in range(n - 1, -1, -1):
        for j in range(r):
            total = b[c, j]
            for i in range(c + 1, n):
                total -= a[c, i] * b[i, j]
            b[c, j] = total / a[c, c]
    return True
