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
The compiled kernels are compiled once: one signature each, whatever callers pass.

numba compiles a kernel anew for every new combination of argument types (a
read-only or strided array is a type of its own). A compilation takes
seconds; if one happened on the first e-stop inside the 1 kHz loop, the loop
would stall. The public functions therefore normalise their inputs
(``jit.kernel_array``); this test calls them with lists, read-only, strided
and Fortran-ordered arrays in a fresh interpreter and counts the signatures.
"""

import json
import pathlib
import subprocess
import sys

SCRIPT = r"""
import json
import numpy as np
from cdpr_kinematics import dynamics, jacobian, tension_distribution
from cdpr_kinematics import fk_refinement, forward_kinematics, inverse_kinematics
from cdpr_kinematics import tension_nullspace
from cdpr_kinematics.kernel_warmup import warm_up_kernels
from cdpr_kinematics.params import RobotParams
from cdpr_kinematics.workspace import box_margin, collision_kernel, is_feasible, SCENARIOS

kernels = {
    'jacobian.lengths_and_jacobian_one': jacobian.lengths_and_jacobian_one,
    'dynamics._terms_one': dynamics._terms_one,
    'tension_nullspace.nullspace_tensions': tension_nullspace.nullspace_tensions,
    'fk_refinement.gauss_newton': fk_refinement.gauss_newton,
    'box_margin.box_margin': box_margin.box_margin,
    'collision_kernel.collision_one': collision_kernel.collision_one,
}
params = RobotParams()
before = {name: len(k.signatures) for name, k in kernels.items()}
seconds = warm_up_kernels(params)
warm = {name: len(k.signatures) for name, k in kernels.items()}
base = np.array([0.05, -0.04, 0.02, 0.1, 1.5])
frozen = base.copy()
frozen.setflags(write=False)
strided = np.repeat(base, 2)[::2]
variants = [base, frozen, strided, base.tolist()]
for q in variants:
    J = jacobian.jacobian(q, params)
    dynamics.dynamics_terms(q, q, params)
    dynamics.dynamics_terms(q, np.zeros(5), params)
    dynamics.mass_matrix(q, params)
    dynamics.gravity_vector(q, params)
    dynamics.coriolis_vector(q, q, params)
    w = dynamics.gravity_vector(q, params)
    for jac in (J, np.asfortranarray(J), J.tolist()):
        tension_distribution.distribute_tensions(jac, w, params.f_min, params.f_max)
        tension_distribution.distribute_tensions(jac, w.tolist(), 0.0, 60.0, f_ref=20.0)
    read_only = J.copy()
    read_only.setflags(write=False)
    tension_distribution.distribute_tensions(read_only, w, params.f_min, params.f_max)
    lengths = inverse_kinematics.cable_lengths(q, params)
    forward_kinematics.forward_kinematics(lengths, params)
    forward_kinematics.forward_kinematics((lengths + 1e-4).tolist(), params)
    for box in (None, SCENARIOS['scenario_4'].box):
        is_feasible(q, box, params)
        is_feasible(q, box, params, qd=q)
after = {name: len(k.signatures) for name, k in kernels.items()}
print(json.dumps({'before': before, 'warm': warm, 'after': after, 'seconds': seconds}))
"""


def test_every_kernel_has_one_signature_after_varied_calls():
    package = pathlib.Path(__file__).resolve().parents[1]
    done = subprocess.run([sys.executable, '-c', SCRIPT], capture_output=True, text=True,
                          cwd=str(package), timeout=600)
    assert done.returncode == 0, done.stderr
    counts = json.loads(done.stdout.strip().splitlines()[-1])
    # Nothing compiled at import; warm_up_kernels compiles (or loads) each kernel
    # once, and no later call, whatever its arrays, adds a signature.
    assert counts['before'] == dict.fromkeys(counts['before'], 0), counts
    assert counts['warm'] == dict.fromkeys(counts['warm'], 1), counts
    assert counts['after'] == counts['warm'], counts
    assert counts['seconds'] > 0.0
