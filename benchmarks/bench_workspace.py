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
Benchmark of the dynamic feasible workspace: hulls, batch and single-pose checks.

Prints, measured in this one run: the four scenarios of Eq. (64) at 642
directions and 1 mm accuracy with collisions (time per scenario and total,
target < 10 s), the cost per pose of the batched criterion (target <= 20 us),
the single-pose check for the planner (target <= 100 us), a linear program
per box vertex (scipy HiGHS, the CASPR-style way) for the ratio, and the
rotation map (the feasible theta intervals over a 5 mm grid of the base at z = 0, 256 theta cells,
target < 10 s; ``--rotation-map`` runs only that table). A calibration
line shows how fast the machine is at the moment. Timings are figures to read,
never pass/fail criteria.
"""

import argparse
import sys
import time

from cdpr_kinematics import dynamics
from cdpr_kinematics.jacobian import jacobian
from cdpr_kinematics.params import RobotParams
from cdpr_kinematics.workspace import (
    CollisionModel, is_feasible, rotation_map, scenario_hulls, SCENARIOS, WorkspaceCriterion)
import numpy as np
from scipy.optimize import linprog
from timing import interleaved_us, median_us


def _poses(n, seed=0):
    rng = np.random.default_rng(seed)
    q = np.zeros((n, 5))
    q[:, :3] = rng.uniform([-0.55, -0.55, -0.38], [0.55, 0.55, 0.3], size=(n, 3))
    q[:, 4] = 0.5 * np.pi
    return q


def _lp_feasible(q, box, params):
    """One LP per box vertex: exists f in [f_min, f_max] with -J^T f = M a + G."""
    M, _, G = dynamics.dynamics_terms(q, np.zeros(5), params)
    J = jacobian(q, params)
    bounds = list(zip(params.f_min, params.f_max))
    for a in box.vertices():
        acc = np.zeros(7)
        acc[[0, 1, 2, 5, 6]] = a
        result = linprog(np.zeros(8), A_eq=-J.T, b_eq=M @ acc + G, bounds=bounds,
                         method='highs')
        if result.status != 0:
            return False
    return True


def _single_pose_table(params, boxes, rounds):
    """Print the single-pose check (the planner's goal check) against its target."""
    poses = {
        'free': np.array([0.12, -0.08, 0.05, 0.1, 1.5]),
        'tension-infeasible': np.array([0.5, 0.5, -0.35, 0.0, 1.5]),
        'colliding': np.array([0.0, 0.0, 0.0, 0.5 * np.pi, 0.5 * np.pi]),
    }
    box4 = boxes['scenario_4']
    for pose in poses.values():
        is_feasible(pose, box4, params)                                        # warm caches
    pose = poses['free']
    # Typical planner goals: feasible poses around the centre. Unlike 'free', most of
    # them flip a triple product since the reference pose (crossing path search).
    rng = np.random.default_rng(3)
    goals = np.column_stack([rng.uniform(-0.4, 0.4, 400), rng.uniform(-0.4, 0.4, 400),
                             rng.uniform(-0.3, 0.2, 400), rng.uniform(-0.5, 0.5, 400),
                             rng.uniform(1.0, 2.2, 400)])
    goals = [g for g in goals if is_feasible(g, box4, params).feasible][:20]

    def typical():
        for goal in goals:
            is_feasible(goal, box4, params)
    square = np.random.default_rng(1).normal(size=(7, 7))
    funcs = {
        'calibration: 100-step Python loop': lambda: sum([i * 1.5 for i in range(100)]),
        'calibration: 7x7 numpy solve': lambda: np.linalg.solve(square, square[:, :2]),
        'is_feasible, scenario_4 box + collisions': lambda: is_feasible(pose, box4, params),
        'is_feasible, scenario_4 box, no collisions':
            lambda: is_feasible(pose, box4, params, collisions=False),
        'is_feasible, static, no collisions':
            lambda: is_feasible(pose, None, params, collisions=False),
        'is_feasible + collisions, tension-infeasible':
            lambda: is_feasible(poses['tension-infeasible'], box4, params),
        'is_feasible + collisions, colliding pose':
            lambda: is_feasible(poses['colliding'], box4, params),
        'is_feasible + collisions, typical feasible goal': typical,
        '  of which model: jacobian(q)': lambda: jacobian(pose, params),
        '  of which model: dynamics_terms(q, 0)':
            lambda: dynamics.dynamics_terms(pose, np.zeros(5), params),
    }
    targeted = [name for name in funcs if name.startswith('is_feasible')]
    medians = interleaved_us(funcs, 40, rounds)
    medians['is_feasible + collisions, typical feasible goal'] /= len(goals)
    print('Single pose (planner goal check; target <= 100 us), medians of %d interleaved '
          'rounds:' % rounds)
    print('  typical desktop for the calibration lines: ~3 us and ~5 us; all figures scale')
    print('  %-46s %12s %12s %8s' % ('call', 'median [us]', 'target [us]', 'ratio'))
    for name, value in medians.items():
        if name in targeted:
            print('  %-46s %12.1f %12.0f %8.2f' % (name, value, 100.0, value / 100.0))
        else:
            print('  %-46s %12.1f %12s %8s' % (name, value, '-', '-'))


def _rotation_map_table(params, boxes, runs):
    """Print the rotation map at z = 0 over a 5 mm grid: median wall and CPU time."""
    rotation_map(params, 0.0, boxes['scenario_4'], spacing=0.1)           # warm caches
    print('Rotation map, 5 mm grid over the base at z = 0 (241 x 241 nodes), 256 theta '
          'cells, psi = 0 (target < 10 s); median of %d runs:' % runs)
    header = ('setting', 'wall s', 'cpu s', 'evaluations', 'full columns', 'us/eval',
              'area m^2')
    print('  %-34s %9s %8s %12s %12s %9s %9s' % header)
    for name in ('scenario_1', 'scenario_4'):
        for label, clearance in (('clearance 0', 0.0), ('cable diameter', None)):
            maps = [rotation_map(params, 0.0, boxes[name], spacing=0.005, clearance=clearance)
                    for _ in range(runs)]
            wall = float(np.median([m.elapsed for m in maps]))
            cpu = float(np.median([m.cpu_time for m in maps]))
            m = maps[0]
            print('  %-34s %9.2f %8.2f %12d %12d %9.1f %9.4f'
                  % ('%s, %s' % (name, label), wall, cpu, m.n_evaluations, m.full_columns,
                     1e6 * cpu / m.n_evaluations, m.feasible_area()))
    print('  brute force would be %d evaluations per map' % (241 * 241 * 257))


def main(argv=None):
    """Run the benchmark, print the table, return 0."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--quick', action='store_true', help='fewer repetitions')
    parser.add_argument('--fine', action='store_true', help='also 2562 directions')
    parser.add_argument('--single-pose', action='store_true',
                        help='only the single-pose table (seconds instead of minutes)')
    parser.add_argument('--rotation-map', action='store_true',
                        help='only the rotation-map table')
    args = parser.parse_args(argv)
    number, repeat = (100, 3) if args.quick else (500, 5)
    params = RobotParams()
    boxes = {name: s.box for name, s in SCENARIOS.items()}
    if args.single_pose:
        _single_pose_table(params, boxes, rounds=5 if args.quick else 25)
        return 0
    if args.rotation_map:
        _rotation_map_table(params, boxes, runs=1 if args.quick else 3)
        return 0

    calib_loop = median_us(lambda: sum([i * 1.5 for i in range(100)]), number, repeat)
    square = np.random.default_rng(1).normal(size=(7, 7))
    calib_solve = median_us(lambda: np.linalg.solve(square, square[:, :2]), number, repeat)
    print('calibration: 100-step Python loop %.2f us, 7x7 solve %.2f us'
          % (calib_loop, calib_solve))
    print()

    configurations = [(642, True), (642, False)] + ([(2562, True)] if args.fine else [])
    for n_directions, collisions in configurations:
        scenario_hulls(params, boxes, n_directions=42, accuracy=0.01)       # warm caches
        tic = time.perf_counter()
        result = scenario_hulls(params, boxes, n_directions=n_directions, accuracy=0.001,
                                collisions=collisions)
        total = time.perf_counter() - tic
        print('Four scenarios, %d directions, 1 mm accuracy, collisions %s: %.2f s total '
              '(target < 10 s; centre %.2f s, shared collision search %.2f s)'
              % (n_directions, 'on' if collisions else 'off', total,
                 result.timings['centre'], result.timings['collisions']))
        print('  %-11s %11s %9s %10s %12s %9s' % ('scenario', 'volume m^3', 'of base',
                                                  'vs 1', 'evaluations', 'time s'))
        first = result.hulls['scenario_1'].volume
        for name, hull in result.hulls.items():
            print('  %-11s %11.5f %8.2f%% %9.2f%% %12d %9.3f'
                  % (name, hull.volume, 100 * hull.fraction, 100 * (hull.volume / first - 1),
                     hull.n_evaluations, hull.elapsed))
        print()

    q = _poses(5000)
    print('Batched criterion, 5000 poses (target <= 20 us per pose):')
    print('  %-44s %12s' % ('evaluation', 'us per pose'))
    for name, box in boxes.items():
        criterion = WorkspaceCriterion(params, box, collisions=False)
        cost = median_us(lambda: criterion.evaluate(q), 1, repeat) / len(q)
        print('  %-44s %12.2f' % ('tensions, %s (%d vertices)' % (name, len(box.vertices())),
                                  cost))
    model = CollisionModel(params, reference_pose=(0.0, 0.0, -0.0425, 0.0, 0.5 * np.pi))
    cost = median_us(lambda: model.check(q), 1, repeat) / len(q)
    print('  %-44s %12.2f' % ('collisions (distances + crossing test)', cost))
    full = WorkspaceCriterion(params, boxes['scenario_4'])
    cost_full = median_us(lambda: full.evaluate(q), 1, repeat) / len(q)
    print('  %-44s %12.2f' % ('full criterion, scenario_4 + collisions', cost_full))
    print()

    lp_poses = _poses(20, seed=2)
    tic = time.perf_counter()
    lp = [_lp_feasible(pose, boxes['scenario_4'], params) for pose in lp_poses]
    lp_cost = (time.perf_counter() - tic) / len(lp_poses) * 1e6
    ours = WorkspaceCriterion(params, boxes['scenario_4'], collisions=False).evaluate(
        lp_poses).feasible
    print('LP per vertex (scipy HiGHS, 32 LPs per pose, scenario_4): %.0f us per pose, '
          '%.0fx the batched kernel; same verdict on %d/%d poses'
          % (lp_cost, lp_cost / max(cost_full, 1e-9), int(np.sum(np.array(lp) == ours)),
             len(lp)))
    print('CASPR anchor (its paper): 6000-31000 us per pose with an LP per pose')
    print()

    _single_pose_table(params, boxes, rounds=5 if args.quick else 25)
    print()
    _rotation_map_table(params, boxes, runs=1 if args.quick else 3)
    return 0


if __name__ == '__main__':
    sys.exit(main())
