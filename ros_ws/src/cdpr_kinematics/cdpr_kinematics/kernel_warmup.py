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
Load (or compile) every single-pose kernel before a node starts its work.

The kernels of :mod:`cdpr_kinematics.jit` are compiled on their first call:
a few seconds once after an install, tens of milliseconds per kernel from the
on-disk cache afterwards. A node calls :func:`warm_up_kernels` in its
constructor so that neither the first goal nor the first event of the control
loop pays for it.
"""

import time

from cdpr_kinematics.dynamics import dynamics_terms, gravity_vector
from cdpr_kinematics.forward_kinematics import forward_kinematics
from cdpr_kinematics.inverse_kinematics import cable_lengths
from cdpr_kinematics.jacobian import jacobian
from cdpr_kinematics.tension_distribution import distribute_tensions
from cdpr_kinematics.workspace import is_feasible, SCENARIOS
import numpy as np

__all__ = ['warm_up_kernels']

#: A pose near the workspace centre (psi = 0, theta = pi/2, as in Section 5).
_POSE = (0.01, -0.01, 0.0, 0.0, 0.5 * np.pi)


def warm_up_kernels(params):
    """
    Call each kernel once on a pose near the centre; return the time taken [s].

    Parameters
    ----------
    params : RobotParams
        Robot parameters the node works with (results are discarded).

    """
    start = time.perf_counter()
    q = np.array(_POSE)
    jac = jacobian(q, params)
    dynamics_terms(q, np.zeros(5), params)
    distribute_tensions(jac, gravity_vector(q, params), params.f_min, params.f_max)
    forward_kinematics(cable_lengths(q, params) + 1e-5, params)
    is_feasible(q, SCENARIOS['scenario_4'].box, params)
    return time.perf_counter() - start
