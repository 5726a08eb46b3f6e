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
Benchmark of the robot model library (cdpr_kinematics): single-pose calls and batches.

Prints the median time per call over several repeats, measured in this one
run, beside its target (per call: IK 20 us, FK 100 us, J 30 us, M + G 50 us,
tension distribution 50 us), and the batched inverse-kinematics rate.
A calibration line (a fixed pure-Python loop and one small LAPACK solve)
shows how fast this machine is at the moment: the figures scale with it.
Timings are figures to read, never pass/fail criteria.
"""

import argparse
import statistics
import sys
import timeit

from cdpr_kinematics.dynamics import gravity_vector, mass_matrix
from cdpr_kinematics.forward_kinematics import forward_kinematics, forward_kinematics_batch
from cdpr_kinematics.inverse_kinematics import cable_lengths
from cdpr_kinematics.jacobian import jacobian
from cdpr_kinematics.params import RobotParams
from cdpr_kinematics.tension_distribution import distribute_tensions, feasible_tension_interval
import numpy as np
from timing import interleaved_us, median_us


def main(argv=None):
    """Run the benchmark, print the table, return 0."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--quick', action='store_true', help='fewer repetitions')
    args = parser.parse_args(argv)
    number, repeat = (200, 3) if args.quick else (2000, 7)
    params = RobotParams()
    rng = np.random.default_rng(0)
    q = np.array([0.12, -0.08, 0.05, 0.1, 1.5])
    lengths = cable_lengths(q, params)
    noisy = lengths + rng.normal(0.0, 1e-4, 8)
    jac = jacobian(q, params)
    wrench = gravity_vector(q, params)
    cable_lengths(q, params)            # warm the per-params caches
    forward_kinematics(lengths, params)

    square = rng.normal(size=(7, 7))
    funcs = {
        'calibration: 100-step Python loop': lambda: sum([i * 1.5 for i in range(100)]),
        'calibration: 7x7 numpy solve': lambda: np.linalg.solve(square, square[:, :2]),
        'IK, 8 cable lengths': lambda: cable_lengths(q, params),
        'FK, consistent lengths': lambda: forward_kinematics(lengths, params),
        'FK, noisy lengths (+ Gauss-Newton)': lambda: forward_kinematics(noisy, params),
        'Jacobian J (8x7)': lambda: jacobian(q, params),
        'M + G': lambda: (mass_matrix(q, params), gravity_vector(q, params)),
        'tension distribution (nullspace)':
            lambda: distribute_tensions(jac, wrench, params.f_min, params.f_max),
    }
    targets = {'IK, 8 cable lengths': 20.0, 'FK, consistent lengths': 100.0,
               'FK, noisy lengths (+ Gauss-Newton)': 100.0, 'Jacobian J (8x7)': 30.0,
               'M + G': 50.0, 'tension distribution (nullspace)': 50.0}
    rounds = 5 if args.quick else 25
    medians = interleaved_us(funcs, max(number // rounds, 20), rounds)
    lp = median_us(lambda: distribute_tensions(jac, wrench, params.f_min, params.f_max,
                                               method='lp'), max(number // 20, 10), repeat)
    print('typical desktop for the calibration lines: ~3 us and ~5 us; all figures scale')
    print('%-38s %12s %12s %8s' % ('single call', 'median [us]', 'target [us]', 'ratio'))
    for name, value in medians.items():
        target = targets.get(name)
        if target is None:
            print('%-38s %12.1f %12s %8s' % (name, value, '-', '-'))
        else:
            print('%-38s %12.1f %12.0f %8.2f' % (name, value, target, value / target))
    print('%-38s %12.1f %12s %8s' % ('tension distribution (LP, HiGHS)', lp, '-', '-'))

    batch = 100000
    poses = np.column_stack([rng.uniform(-0.4, 0.4, batch), rng.uniform(-0.4, 0.4, batch),
                             rng.uniform(-0.3, 0.2, batch), rng.uniform(-0.5, 0.5, batch),
                             rng.uniform(0.8, 2.3, batch)])
    batch_reps = 3 if args.quick else 7
    t_ik = statistics.median(timeit.repeat(lambda: cable_lengths(poses, params), number=1,
                                           repeat=batch_reps))
    t_j = statistics.median(timeit.repeat(lambda: jacobian(poses[:10000], params), number=1,
                                          repeat=batch_reps))
    jb = jacobian(poses[:10000], params)
    wb = gravity_vector(poses[:10000], params)
    t_tension = statistics.median(timeit.repeat(
        lambda: feasible_tension_interval(jb, wb, params.f_min, params.f_max), number=1,
        repeat=batch_reps))
    print('%-38s %12s %12s %8s' % ('batched', 'rate [1/s]', 'target [1/s]', 'ratio'))
    rate = batch / t_ik
    print('%-38s %12.3g %12.3g %8.2f' % ('IK, %d poses per call' % batch, rate, 1e6,
                                         rate / 1e6))
    measured = cable_lengths(poses[:10000], params) + rng.normal(0.0, 1e-4, (10000, 8))
    t_fk = statistics.median(timeit.repeat(lambda: forward_kinematics_batch(measured, params),
                                           number=1, repeat=batch_reps))
    print('%-38s %12.3g %12s %8s' % ('J, 10000 poses per call', 10000 / t_j, '-', '-'))
    print('%-38s %12.3g %12s %8s' % ('FK (noisy), 10000 per call', 10000 / t_fk, '-', '-'))
    print('%-38s %12.3g %12s %8s' % ('tension interval, 10000 per call', 10000 / t_tension,
                                     '-', '-'))
    return 0


if __name__ == '__main__':
    sys.exit(main())
