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
Accuracy study of the self-calibration over mismatch seeds.

Target: with the ``geometry-3mm`` preset over 20 seeds, the identifiable
parameters come back within 0.2 mm of the truth. Why: a hand-built
prototype's attachment points and home lengths are off by millimetres, and the
robot has 8 encoder lengths for 5 degrees of freedom, so 3 length components
per pose are redundant and the geometry is observable from its own
measurements (:mod:`cdpr_kinematics.calibration`). The aim behind it: with
the calibrated model, the true Cartesian error on the circle within 10 % of
the no-mismatch run.

Plans the excitation once (:func:`cdpr_planning.excitation.plan_excitation`),
runs it through the offline stack with the mismatch preset (default
``geometry-3mm``) for each mismatch seed, and calibrates from what the recording
holds of the robot's own measurements (every cycle's encoder lengths, rates and
commanded torques, the IMU yaw; the arrays of the run, without writing and
reading the MCAP, which ``cdpr calibrate`` does). Per seed:

- max |identified - true| over the identifiable part (identified minus the
  projection of the truth onto the identifiable subspace) and over all 56
  parameters [mm];
- the identifiable count and condition, the fitted noise [um];
- the length residual RMS (all cables) with the nominal and the calibrated
  parameters [um];
- the median position error of the sample poses estimated with the nominal
  and with the calibrated model against the true poses [mm] (a proxy of the
  Cartesian error);
- wall times of the run and of the calibration [s].

Medians at the end. Usage: ``python benchmarks/bench_calibration.py [--seeds 20]
[--preset geometry-3mm] [--poses 120] [--creep-speed 0.004] [--write-params DIR]``
(``--creep-speed``: the creep excitation of :mod:`cdpr_planning.excitation`).
"""

import argparse
import pathlib
import statistics
import sys
import time

from cdpr_planning.excitation import DEFAULT_POSES
import numpy as np


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--seeds', type=int, default=20)
    parser.add_argument('--first-seed', type=int, default=1)
    parser.add_argument('--preset', default='geometry-3mm')
    parser.add_argument('--poses', type=int, default=DEFAULT_POSES)
    parser.add_argument('--dwell', type=float, default=0.8)
    parser.add_argument('--max-std', type=float, default=5e-5)
    parser.add_argument('--creep-speed', type=float, default=None, metavar='M_PER_S',
                        help='creep excitation: the fastest cable creeps at this rate '
                             'through each pose, and the samples are the creeps '
                             '(default: rest dwells)')
    parser.add_argument('--model-friction', action='store_true',
                        help="creep samples: take the model's K_c as it is (default: the "
                             "statics fit each drive's Coulomb error)")
    parser.add_argument('--creep-time', type=float, default=0.6,
                        help='duration of each of the two creeps per pose [s]')
    parser.add_argument('--write-params', metavar='DIR', default=None,
                        help="write each seed's calibrated parameter file to "
                             'DIR/calibrated_seed<S>.yaml and its true geometry to '
                             'DIR/truth_seed<S>.yaml (for `cdpr sim circle --params`)')
    args = parser.parse_args(argv)
    from cdpr_simulation import offline_stack
    from cdpr_recording.calibrate_cli import calibrate, truth_vector
    from cdpr_kinematics import calibration
    from cdpr_kinematics.params import load_robot_params, write_robot_params
    from cdpr_planning.excitation import plan_excitation
    params = load_robot_params()
    tick = time.perf_counter()
    trajectory = plan_excitation(params, n_poses=args.poses, dwell=args.dwell,
                                 creep_speed=args.creep_speed, creep_time=args.creep_time)
    print('excitation: %d poses, %.1f s of motion, planned in %.1f s'
          % (args.poses, trajectory.duration, time.perf_counter() - tick))
    header = ('seed  ident  cond  noise[um]  max|id-true|_ident[mm]  max|id-true|_all[mm]  '
              'rms nom/cal [um]  pose err nom/cal [mm]  run[s]  calib[s]')
    print(header)
    rows = []
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        tick = time.perf_counter()
        run = offline_stack.run_offline(trajectory, params, mismatch=args.preset, seed=seed,
                                        mismatch_seed=seed)
        run_time = time.perf_counter() - tick
        measurements = {
            't': run.t, 'lengths': run.lengths, 'velocities': run.velocities,
            'torques': run.torques, 'imu_t': run.t[run.imu_index], 'imu_yaw': run.imu_yaw,
            'desired_t': run.t, 'desired_pose': run.reference_pose, 'truth': run.truth}
        out = calibrate(measurements, params, max_std=args.max_std,
                        creep=args.creep_speed is not None,
                        fit_friction=not args.model_friction)
        result, comparison = out['result'], out['comparison']
        if args.write_params:
            pathlib.Path(args.write_params).mkdir(parents=True, exist_ok=True)
            write_robot_params(out['calibrated_params'], pathlib.Path(args.write_params)
                               / ('calibrated_seed%d.yaml' % seed),
                               comment='bench_calibration.py, %s seed %d, %d poses%s'
                               % (args.preset, seed, args.poses,
                                  '' if args.creep_speed is None else ', creep %g m/s'
                                  % args.creep_speed))
            truth = calibration.split_parameters(truth_vector(run.truth))
            write_robot_params(
                calibration.nominal_params(params).replace(
                    base_anchor_offsets=truth[0], platform_anchor_offsets=truth[1],
                    length_offsets=truth[2]),
                pathlib.Path(args.write_params) / ('truth_seed%d.yaml' % seed),
                comment='bench_calibration.py, %s seed %d, the true geometry'
                % (args.preset, seed))
        samples = out['samples']
        # True poses at the samples (simulation only: for this figure, not the calibration).
        used_t = samples.t[result.used]
        true = np.array([run.true_pose[np.abs(run.t - t) <= 0.05].mean(axis=0)
                         for t in used_t])
        nominal_q, _ = calibration._solve_poses(
            result.all_samples[1][result.used], samples.lengths[result.used],
            np.zeros(56), params, samples.tensions[result.used], result.compliance,
            result.valid[result.used].astype(float))
        # Median over the samples (a max is dominated by the odd sample whose pose
        # solve lands on another branch).
        pose_nominal = np.median(np.linalg.norm(nominal_q[:, :3] - true[:, :3], axis=1))
        pose_cal = np.median(np.linalg.norm(result.poses[:, :3] - true[:, :3], axis=1))
        rms_nom = float(np.sqrt(np.nanmean(result.residual_before ** 2)))
        rms_cal = float(np.sqrt(np.nanmean(result.residual_after ** 2)))
        if comparison is None:
            sys.exit('the run of preset %s holds no truth' % args.preset)
        row = {'seed': seed, 'rank': result.rank, 'cond': result.condition,
               'noise': result.noise_std, 'ident': comparison['max_error_projected'],
               'all': comparison['max_error'], 'rms_nom': rms_nom, 'rms_cal': rms_cal,
               'pose_nom': pose_nominal, 'pose_cal': pose_cal, 'run': run_time,
               'calib': out['wall_time']}
        rows.append(row)
        print('%4d  %5d  %5.1f  %9.1f  %22.3f  %20.3f  %7.0f / %6.1f  %10.3f / %6.3f  %6.1f  %8.2f'
              % (seed, row['rank'], row['cond'], row['noise'] * 1e6, row['ident'] * 1e3,
                 row['all'] * 1e3, rms_nom * 1e6, rms_cal * 1e6, pose_nominal * 1e3,
                 pose_cal * 1e3, run_time, row['calib']), flush=True)
    print('median: identifiable %d, max|id-true| identifiable %.3f mm (worst %.3f mm), all '
          '%.3f mm; rms %.1f um; pose error nominal %.3f mm -> calibrated %.3f mm; calibration '
          '%.2f s' % (statistics.median(r['rank'] for r in rows),
                      statistics.median(r['ident'] for r in rows) * 1e3,
                      max(r['ident'] for r in rows) * 1e3,
                      statistics.median(r['all'] for r in rows) * 1e3,
                      statistics.median(r['rms_cal'] for r in rows) * 1e6,
                      statistics.median(r['pose_nom'] for r in rows) * 1e3,
                      statistics.median(r['pose_cal'] for r in rows) * 1e3,
                      statistics.median(r['calib'] for r in rows)))
    within = sum(r['ident'] < 2e-4 for r in rows)
    print('seeds with the identifiable parameters within 0.2 mm: %d of %d' % (within, len(rows)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
