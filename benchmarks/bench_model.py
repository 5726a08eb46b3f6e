# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Benchmark of the robot model library (cdpr_kinematics): single-pose calls and batches.

Prints the median time per call over several repeats, measured in this one
run, beside the target of issue 3, and the batched inverse-kinematics rate.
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


def _median_us(func, number, repeat):
    times = timeit.repeat(func, number=number, repeat=repeat)
    return statistics.median(times) / number * 1e6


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

    calib_loop = _median_us(lambda: sum([i * 1.5 for i in range(100)]), number, repeat)
    square = rng.normal(size=(7, 7))
    calib_solve = _median_us(lambda: np.linalg.solve(square, square[:, :2]), number, repeat)

    rows = [
        ('IK, 8 cable lengths', _median_us(lambda: cable_lengths(q, params), number, repeat),
         20.0),
        ('FK, consistent lengths', _median_us(lambda: forward_kinematics(lengths, params),
                                              number, repeat), 100.0),
        ('FK, noisy lengths (+ Gauss-Newton)',
         _median_us(lambda: forward_kinematics(noisy, params), number, repeat), 100.0),
        ('Jacobian J (8x7)', _median_us(lambda: jacobian(q, params), number, repeat), 30.0),
        ('M + G', _median_us(lambda: (mass_matrix(q, params), gravity_vector(q, params)),
                             number, repeat), 50.0),
        ('tension distribution (nullspace)',
         _median_us(lambda: distribute_tensions(jac, wrench, params.f_min, params.f_max),
                    number, repeat), 50.0),
        ('tension distribution (LP, HiGHS)',
         _median_us(lambda: distribute_tensions(jac, wrench, params.f_min, params.f_max,
                                                method='lp'), max(number // 20, 10), repeat),
         None),
    ]
    print('calibration: 100-step Python loop %.2f us, 7x7 numpy solve %.2f us '
          '(a typical desktop: ~3 us and ~5 us)' % (calib_loop, calib_solve))
    print('%-38s %12s %12s %8s' % ('single call', 'median [us]', 'target [us]', 'ratio'))
    for name, value, target in rows:
        if target is None:
            print('%-38s %12.1f %12s %8s' % (name, value, '-', '-'))
        else:
            print('%-38s %12.1f %12.0f %8.2f' % (name, value, target, value / target))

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
