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
Benchmark of the simulated robot and of the offline run of the stack.

Rows (one run; medians over repetitions, wall clock and process CPU time):

- plant step (1 ms of robot time, 2 substeps of symplectic Euler, default
  mismatch preset), and its parts: the integrator, the rigid-body terms
  (M, c, G, refreshed every 10 ms), the encoder read-out;
- offline circle (Eq. 65, T = 5 s, plus settle and final hold): loop wall time
  and real-time factor, with and without feedforward, for the 'default' and
  'none' presets, with the share of the controller update, and the max
  cable-length error (paper's prototype: 1.26 mm);
- recording the run to MCAP and the four figures, timed apart (they happen
  after the loop);
- where a cycle of the offline circle goes: per-call MEDIAN wall time of each
  stage (plant step, controller update, FK, IMU, sensor reads) times its calls
  per cycle, and the rest of the median cycle (bookkeeping); medians, so that a
  loaded machine disturbs them less than the loop wall time;
- the robustness table (:mod:`cdpr_simulation.robustness`) of the geometry-1mm and
  geometry-3mm presets over ``--seeds`` seeds (default 50; 0 skips it), its
  wall time and the fractions of runs without slack and without fault.

Timings are figures to read, not pass/fail criteria. The machine may be shared:
the CPU-time real-time factor is the better figure there.

Usage: ``python benchmarks/bench_sim.py [--repeat N] [--seeds N]``.
"""

import argparse
import collections
import statistics
import sys
import tempfile
import time

from cdpr_control import controller as controller_module
from cdpr_kinematics import fk_tracking
from cdpr_kinematics.params import load_robot_params
from cdpr_recording import report
from cdpr_simulation import offline_stack, robustness, run_recording, simulated_robot
from cdpr_simulation.simulation_config import apply_mismatch, load_simulation_config
import numpy as np


def _time(function, repeat):
    """Median wall and CPU time of ``function()`` [s]."""
    walls, cpus = [], []
    result = None
    for _ in range(repeat):
        wall, cpu = time.perf_counter(), time.process_time()
        result = function()
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return statistics.median(walls), statistics.median(cpus), result


def _plant_rows(params, config, repeat):
    plant_params, plant_config = apply_mismatch(params, config.plant, config.preset('default'))
    robot = simulated_robot.SimulatedRobot(plant_params, plant_config,
                                           initial_pose=[0.3, 0.0, 0.1, 0.0, 1.5708])
    torque = robot.holding_torques
    n = 2000

    def steps():
        for _ in range(n):
            robot.step(torque, 1e-3)

    def rigid():
        for _ in range(200):
            robot._rigid_body_terms()

    def encoders():
        for _ in range(n):
            robot.cable_lengths

    rows = []
    wall, cpu, _ = _time(steps, repeat)
    rows.append(('plant step, 1 ms (%d substeps)' % round(1e-3 / robot.substep + 0.4999),
                 wall / n * 1e6, cpu / n * 1e6, ''))
    wall, cpu, _ = _time(rigid, repeat)
    rows.append(('  rigid-body terms M, c, G (every %g ms)'
                 % (plant_config.rigid_body_period * 1e3), wall / 200 * 1e6, cpu / 200 * 1e6,
                 ''))
    wall, cpu, _ = _time(encoders, repeat)
    rows.append(('  encoder read-out (cable_lengths)', wall / n * 1e6, cpu / n * 1e6, ''))
    return rows, robot


def _stage_breakdown(circle, params):
    """Median wall time per stage of one offline circle (wrapped methods; restored after)."""
    calls = collections.defaultdict(list)
    starts = []
    clock = time.perf_counter
    saved = []

    def wrap(owner, name, stage, prop=False, mark=False):
        original = owner.__dict__[name]
        function = original.fget if prop else original

        def timed(*args, **kwargs):
            tick = clock()
            if mark:
                starts.append(tick)
            result = function(*args, **kwargs)
            calls[stage].append(clock() - tick)
            return result

        saved.append((owner, name, original))
        setattr(owner, name, property(timed) if prop else timed)

    robot = simulated_robot.SimulatedRobot
    wrap(robot, 'step', 'plant step (integration + sensors)')
    wrap(robot, 'hold_step', 'plant step (integration + sensors)')
    for name in ('cable_lengths', 'cable_velocities', 'true_pose', 'actuated_tensions'):
        wrap(robot, name, 'plant property reads', prop=True)
    wrap(robot, 'imu_yaw', 'IMU', prop=True)
    wrap(controller_module.JointSpaceController, 'update', 'controller update', mark=True)
    wrap(fk_tracking.FkTracker, 'update_into', 'FK (tracked, every cycle)')
    try:
        run = offline_stack.run_offline(circle, params)
    finally:
        for owner, name, original in saved:
            setattr(owner, name, original)
    cycles = run.info['cycles']
    cycle = np.diff(starts)
    median_cycle = float(np.median(cycle))
    rows = []
    for stage, values in calls.items():
        rows.append((stage, float(np.median(values)), len(values) / cycles))
    rows.sort(key=lambda row: -row[1] * row[2])
    return median_cycle, rows


def main(argv=None):
    """Print the benchmark table; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--repeat', type=int, default=3, help='repetitions per row')
    parser.add_argument('--seeds', type=int, default=50,
                        help='seeds of the robustness table per preset (0: skip it)')
    args = parser.parse_args(argv)
    params = load_robot_params()
    config = load_simulation_config()
    rows, robot = _plant_rows(params, config, args.repeat)
    print('plant: omega_max = %.0f rad/s, substep bound %.3f ms'
          % (robot.highest_natural_frequency, robot.substep * 1e3))
    print('%-52s %12s %12s' % ('plant', 'wall [us]', 'CPU [us]'))
    for name, wall, cpu, _ in rows:
        print('%-52s %12.1f %12.1f' % (name, wall, cpu))
    tick = time.perf_counter()
    circle = offline_stack.plan_circle(params)
    print('\nplanning the circle (IK, dynamics, tension distribution, checks): %.2f s'
          % (time.perf_counter() - tick))
    columns = ('offline circle, T = 5 s', 'loop [s]', 'RTF wall', 'RTF CPU', 'ctrl [us]',
               'max e_l [mm]')
    header = '%-30s %9s %9s %9s %11s %13s' % columns
    print(header)
    kept = None
    errors = {}
    for preset in ('default', 'none'):
        for feedforward in (True, False):
            wall, cpu, run = _time(lambda: offline_stack.run_offline(
                circle, params, mismatch=preset, feedforward=feedforward), args.repeat)
            summary = report.summarize(run_recording.recording_from_run(run), params)
            simulated = run.info['simulated_time']
            print('%-30s %9.2f %9.1f %9.1f %11.1f %13.3f' % (
                '%s, %s' % (preset, 'PID + feedforward' if feedforward else 'PID only'),
                wall, simulated / wall, simulated / cpu,
                statistics.median(run.compute_time) * 1e6,
                summary['max_cable_length_error_m'] * 1e3))
            errors[preset, feedforward] = summary['max_cable_length_error_m']
            if preset == 'default' and feedforward:
                kept = run
    with tempfile.TemporaryDirectory() as folder:
        tick = time.perf_counter()
        counts = offline_stack.write_recording(kept, folder + '/run.mcap')
        record = time.perf_counter() - tick
        tick = time.perf_counter()
        report.plot_report(run_recording.recording_from_run(kept), folder, params)
        plot = time.perf_counter() - tick
        tick = time.perf_counter()
        report.load_recording(folder + '/run.mcap')
        load = time.perf_counter() - tick
    print('\nafter the loop: MCAP write %.2f s (%d messages), 4 figures %.2f s, '
          'MCAP read back (cdpr report) %.2f s' % (record, sum(counts.values()), plot, load))
    for preset in ('default', 'none'):
        print('max cable-length error, PID only / PID + feedforward (%s): %.1f'
              % (preset, errors[preset, False] / errors[preset, True]))
    median_cycle, stages = _stage_breakdown(circle, params)
    print('\nwhere a cycle of the offline circle goes (default preset; median per call x '
          'calls per cycle; wrappers add ~0.2 us per call):')
    print('%-44s %12s %10s %14s' % ('stage', 'median [us]', 'per cycle', 'us per cycle'))
    total = 0.0
    for stage, median, per_cycle in stages:
        total += median * per_cycle
        print('%-44s %12.1f %10.2f %14.1f'
              % (stage, median * 1e6, per_cycle, median * per_cycle * 1e6))
    print('%-44s %12s %10s %14.1f' % ('rest of the cycle (bookkeeping)', '', '',
                                      (median_cycle - total) * 1e6))
    print('%-44s %12s %10s %14.1f   -> real-time factor of the median cycle %.1fx'
          % ('median cycle', '', '', median_cycle * 1e6, 1e-3 / median_cycle))
    if args.seeds > 0:
        print()
        for preset in ('geometry-1mm', 'geometry-3mm'):
            result = robustness.robustness_study(circle, params, preset, range(args.seeds),
                                                 config)
            print(robustness.format_table(result))
    return 0


if __name__ == '__main__':
    sys.exit(main())
