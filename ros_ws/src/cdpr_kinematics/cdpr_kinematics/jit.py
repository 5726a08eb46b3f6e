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
Compiled kernels of the single-pose hot paths: one place for the numba settings.

A single pose (a tension distribution, a forward-kinematics refinement, the
planner's goal check) is a few hundred floating-point operations on arrays
of 5 to 64 elements. numpy spends 1 to 3 us of call overhead on every such
operation on the robot PC, so the interpreted versions of these paths cost
100 to 600 us although the arithmetic takes well under one. The kernels are
therefore compiled by numba (LLVM), with these settings:

- ``cache=True``: the machine code is written beside the source (or to the
  user's numba cache when that is read-only) and loaded in milliseconds by
  the next process; only the first run after an install compiles;
- ``error_model='numpy'``: a division by zero gives inf or NaN as in numpy
  instead of raising, and the kernels test for it themselves;
- no ``fastmath``: IEEE arithmetic, the operations in the order written, so
  that a kernel agrees with the batched numpy path it mirrors to rounding.

numba compiles a kernel once per combination of argument types, and a
read-only or strided array is a type of its own. The callers therefore pass
variable inputs through :func:`kernel_array` (and constants as the same
cached read-only arrays), so that every kernel has exactly one signature:
compiled (or loaded from the cache) on its first call, never again later,
e.g. inside the control loop after an event. A test pins this.

Every kernel stays a plain Python function as well (``kernel.py_func``), which
the tests run against the compiled one.

:func:`loop_kernel` is the same without ``nogil``, for the kernels of the 1 kHz
loop thread (the controller's cycle, the simulated plant). Releasing the GIL
for the microseconds a kernel runs lets another thread of the process take it
in the middle of the cycle, and the loop then waits up to a switch interval to
get it back: measured with one busy Python thread beside the loop, the p99.9 of
a controller update was 9.2 ms with ``nogil`` and 43 us without. The planner's
kernels keep ``nogil`` (nothing is timed there, and other threads may run).
"""

import numba
import numpy as np

__all__ = ['kernel', 'kernel_array', 'loop_kernel']


def kernel(function):
    """Return ``function`` compiled in nopython mode with the settings above."""
    return numba.njit(cache=True, nogil=True, error_model='numpy')(function)


def loop_kernel(function):
    """Return ``function`` compiled as :func:`kernel`, but holding the GIL (loop thread)."""
    return numba.njit(cache=True, nogil=False, error_model='numpy')(function)


def kernel_array(value):
    """Return ``value`` as a new writable C-ordered float64 array, the kernels' input type."""
    return np.array(value, dtype=np.float64, order='C')
