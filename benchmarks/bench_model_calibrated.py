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
Benchmark of the single-pose model calls with nominal and with calibrated parameters.

The calibration parameters (``robot.calibration.*``, 3 mm random offsets
here) add the 0b_y and delta terms to the cable rows, and the closed-form
forward kinematics, of the nominal structure, is then always followed by
Gauss-Newton steps on the calibrated model. Both parameter sets are timed in
interleaved rounds (the same machine load); the table gives the medians and
the Gauss-Newton iterations of FK. Timings are figures to read, never
pass/fail criteria.
"""

import argparse
import sys

from cdpr_kinematics.forward_kinematics import forward_kinematics
from cdpr_kinematics.inverse_kinematics import cable_lengths
from cdpr_kinematics.jacobian import jacobian
from cdpr_kinematics.params import RobotParams
import numpy as np
from timing import interleaved_us


def main(argv=None):
    """Run the benchmark, print the table, return 0."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--quick', action='store_true', help='fewer repetitions')
    args = parser.parse_args(argv)
    number, rounds = (200, 5) if args.quick else (2000, 25)
    rng = np.random.default_rng(0)
    nominal = RobotParams()
    calibrated = nominal.replace(base_anchor_offsets=rng.uniform(-3e-3, 3e-3, (8, 3)),
                                 platform_anchor_offsets=rng.uniform(-3e-3, 3e-3, (8, 3)),
                                 length_offsets=rng.uniform(-3e-3, 3e-3, 8))
    q = np.array([0.12, -0.08, 0.05, 0.1, 1.5])
    noise = rng.normal(0.0, 1e-4, 8)
    funcs, iterations = {}, {}
    for label, params in (('nominal', nominal), ('calibrated', calibrated)):
        lengths = cable_lengths(q, params)
        noisy = lengths + noise
        iterations[label] = (forward_kinematics(lengths, params).iterations,
                             forward_kinematics(noisy, params).iterations)
        funcs['IK, ' + label] = lambda p=params: cable_lengths(q, p)
        funcs['Jacobian J, ' + label] = lambda p=params: jacobian(q, p)
        funcs['FK consistent, ' + label] = lambda p=params, v=lengths: forward_kinematics(v, p)
        funcs['FK noisy, ' + label] = lambda p=params, v=noisy: forward_kinematics(v, p)
    medians = interleaved_us(funcs, max(number // rounds, 20), rounds)
    print('%-32s %12s' % ('single call', 'median [us]'))
    for name, value in medians.items():
        print('%-32s %12.1f' % (name, value))
    for label, (exact, noisy) in iterations.items():
        print('FK Gauss-Newton iterations, %s: consistent %d, noisy %d' % (label, exact, noisy))
    return 0


if __name__ == '__main__':
    sys.exit(main())
