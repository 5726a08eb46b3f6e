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
Benchmark of the 1 kHz controller step and of the feedforward computation.

Rows (median and p99 of one run, against the 100 us budget = 10 % of the period):

- controller step: JointSpaceController.update while tracking the circle of
  Eq. (65) (PID + drive-train feedforward Eq. 60 + tension feedforward of the
  trajectory + limits + tension guard);
- feedforward per sample, batch: sample_cable_trajectory of the 5 s circle (IK,
  J, J_dot, M, c, G and the tension distribution, vectorised) divided by the
  number of samples;
- feedforward per sample, one at a time: the same model calls for a single pose
  (what an online feedforward inside the step would cost);
- controller step + online feedforward: the sum of the two above.

Usage: ``python benchmarks/bench_control.py [--steps N]``.
"""

import argparse
import sys
import time

from cdpr_control.controller import JointSpaceController
from cdpr_control.controller_config import ControllerConfig
from cdpr_kinematics import dynamics, inverse_kinematics, jacobian, tension_distribution
from cdpr_kinematics.params import load_robot_params
from cdpr_planning.cable_trajectory import sample_cable_trajectory
from cdpr_planning.circle import circle_trajectory
import numpy as np
from timing import median_p99_us

BUDGET_US = 100.0


def bench_controller_step(params, trajectory, steps):
    """Time JointSpaceController.update along the circle (per-call ns)."""
    ctrl = JointSpaceController(params, ControllerConfig())
    ctrl.engage(trajectory.q[0], trajectory.lengths[0])
    ctrl.load(trajectory)
    rng = np.random.default_rng(0)
    noise = rng.normal(0.0, 1e-5, (steps, 8))
    lengths = trajectory.lengths
    velocities = trajectory.velocities
    n = len(trajectory)
    times = np.empty(steps, dtype=np.int64)
    clock = time.perf_counter_ns
    period = ctrl.period
    for k in range(steps):
        i = k % n
        if i == 0 and k:
            ctrl = JointSpaceController(params, ControllerConfig())
            ctrl.engage(trajectory.q[0], lengths[0])
            ctrl.load(trajectory)
        measured = lengths[i] + noise[k]
        start = clock()
        ctrl.update(i * period, measured, velocities[i])
        times[k] = clock() - start
    return times


def bench_single_sample_feedforward(params, trajectory, samples):
    """Time IK + rates + J + wrench + tension distribution for one pose (ns)."""
    times = np.empty(samples, dtype=np.int64)
    clock = time.perf_counter_ns
    n = len(trajectory)
    for k in range(samples):
        i = (k * 37) % n
        q, qd, qdd = trajectory.q[i], trajectory.qd[i], trajectory.qdd[i]
        start = clock()
        inverse_kinematics.cable_lengths(q, params)
        inverse_kinematics.cable_velocities(q, qd, params)
        inverse_kinematics.cable_accelerations(q, qd, qdd, params)
        jac = jacobian.jacobian(q, params)
        wrench = dynamics.platform_wrench(q, qd, qdd, params)
        tension_distribution.distribute_tensions(jac, wrench, params.f_min, params.f_max)
        times[k] = clock() - start
    return times


def main(argv=None):
    """Run the benchmark, print the table, return 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--steps', type=int, default=20000, help='controller steps timed')
    args = parser.parse_args(argv)
    params = load_robot_params()
    path = circle_trajectory()
    sample_cable_trajectory(path, params)                    # warm-up (caches)
    batch = []
    for _ in range(3):
        start = time.perf_counter_ns()
        trajectory = sample_cable_trajectory(path, params)
        batch.append((time.perf_counter_ns() - start) / len(trajectory))
    step = bench_controller_step(params, trajectory, args.steps)
    single = bench_single_sample_feedforward(params, trajectory, 2000)
    step_med, step_p99 = median_p99_us(step)
    single_med, single_p99 = median_p99_us(single)
    batch_med = float(np.median(batch)) * 1e-3
    rows = [
        ('controller step (PID + feedforward + guards)', step_med, step_p99),
        ('feedforward per sample, batch of %d' % len(trajectory), batch_med, batch_med),
        ('feedforward per sample, one at a time', single_med, single_p99),
        ('controller step + online feedforward', step_med + single_med,
         step_p99 + single_p99),
    ]
    print('%-48s %10s %10s %10s' % ('quantity', 'median us', 'p99 us', 'med/100us'))
    for label, med, p99 in rows:
        print('%-48s %10.1f %10.1f %10.2f' % (label, med, p99, med / BUDGET_US))
    print('budget: %.0f us per 1 kHz step (10 %% of the period); %d steps timed'
          % (BUDGET_US, args.steps))
    return 0


if __name__ == '__main__':
    sys.exit(main())
