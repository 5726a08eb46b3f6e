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
Subcommand ``cdpr calibrate BAG --out FILE``: self-calibration of the geometry.

Reads what the robot measures from an MCAP recording of the excitation motion
(:mod:`cdpr_planning.excitation`, ``cdpr sim excite`` in the
simulation): the encoder lengths and commanded torques of every loop cycle
(``cdpr/control_samples``; ``cdpr/joint_states`` for older recordings) and the
IMU yaw (``cdpr/imu``). The desired pose (``cdpr/desired_pose``), where recorded,
only offers each sample a second starting pose besides the FK's (the better fit
is kept); it is not data. Nothing else: not the FK, not the simulator's tensions
or true pose. The quasi-static samples are the ends of the
dwells (:func:`cdpr_kinematics.calibration.dwell_samples`); the tensions come from
the torques (Eq. 59 at rest, the friction of Eq. 60 for a creeping drive); the
identification is :func:`cdpr_kinematics.calibration.identify`. A sample whose
least-squares residual RMS is above 4 noise standard deviations (not at rest, a
pose on another branch, a contact the model lacks) is left out and the
identification repeated, up to twice.

Prints the singular values of the reduced identification Jacobian, the number of
identifiable directions, the condition of the identifiable part, the residual RMS
per cable before and after, the identified parameters with their standard
deviations and the IMU yaw offset; if the recording holds the simulation truth
(metadata ``cdpr_simulation_truth``), identified minus true per parameter, against
the truth and against its projection onto the identifiable subspace. Writes a
complete robot parameter file: the nominal parameters plus
``robot.calibration.*`` (``cdpr_kinematics.params.write_robot_params``).
"""

import dataclasses
import json
import math
import sys
import time

from cdpr_common import names
from cdpr_kinematics import calibration
from cdpr_kinematics.cli_args import add_parser, one_line, positive_float, real_type
import numpy as np

#: Metadata record of the simulation truth (cdpr_simulation.simulation_truth).
TRUTH_METADATA = 'cdpr_simulation_truth'


#: A sample whose residual RMS exceeds this many noise standard deviations is left out.
OUTLIER_FACTOR = 4.0
#: Rounds of outlier removal.
OUTLIER_ROUNDS = 2


class CalibrationInputError(ValueError):
    """The recording cannot be calibrated from (no samples, too few dwells ...)."""


def register(subparsers):
    """Add ``calibrate`` to the ``cdpr`` parser."""
    parser = add_parser(
        subparsers, 'calibrate',
        help='identify the geometry (anchor and length offsets) from a recording of the '
             'excitation motion; write a calibrated robot parameter file',
        description='Self-calibration from the 3 redundant cable lengths per pose: '
                    'quasi-static dwell samples, poses eliminated, SVD of the reduced '
                    'identification Jacobian; the unidentifiable directions stay nominal.')
    parser.add_argument('bag', metavar='BAG', help='MCAP file, or a rosbag2 folder holding one')
    parser.add_argument('--out', metavar='FILE', required=True,
                        help='calibrated robot parameter file to write')
    parser.add_argument('--params', metavar='NOMINAL', default=None,
                        help='nominal robot parameter file (default: shipped robot.yaml); '
                             'its calibration section, if any, is replaced')
    parser.add_argument('--json', action='store_true', help='print the results as JSON (SI)')
    parser.add_argument('--plots', metavar='DIR', default=None,
                        help='folder for the calibration figures')
    parser.add_argument('--cable-stiffness', type=positive_float,
                        default=calibration.DEFAULT_CABLE_STIFFNESS, metavar='EA',
                        help='EA of one cable strand [N] for the stretch (default %g)'
                             % calibration.DEFAULT_CABLE_STIFFNESS)
    parser.add_argument('--dead-length', type=real_type(low=0.0, name='length'),
                        default=calibration.DEFAULT_DEAD_LENGTH, metavar='M',
                        help='cable from the drum to the exit point [m] (default %g)'
                             % calibration.DEFAULT_DEAD_LENGTH)
    parser.add_argument('--max-std', type=positive_float, default=calibration.DEFAULT_MAX_STD,
                        metavar='M', help='largest standard deviation of an identified '
                                          'direction [m] (default %g)'
                                          % calibration.DEFAULT_MAX_STD)
    parser.add_argument('--noise-std', type=positive_float, default=None, metavar='M',
                        help='length noise for the threshold [m] (default: the fit estimate)')
    parser.add_argument('--min-tension', type=real_type(low=0.0, name='tension'),
                        default=calibration.DEFAULT_MIN_TENSION, metavar='N',
                        help='cables below this tension are left out of a sample [N] '
                             '(default %g)' % calibration.DEFAULT_MIN_TENSION)
    parser.add_argument('--creep', action='store_true',
                        help='the recording is a creep excitation (`cdpr sim excite '
                             '--creep-speed`): sample the ends of the creeps (every drive '
                             "sliding) instead of the dwells, and fit each drive's error of "
                             "the model's Coulomb friction with the statics")
    estimate = parser.add_mutually_exclusive_group()
    estimate.add_argument('--all-seen', action='store_true',
                          help='write the least-squares fit over every direction the lengths '
                               'see (the weak ones with their larger scatter) instead')
    estimate.add_argument('--prior-std', type=positive_float,
                          default=calibration.DEFAULT_PRIOR_STD, metavar='M',
                          help='build tolerance of one anchor coordinate or home length [m] '
                               '(default %g): the written parameters are the maximum a '
                               'posteriori estimate, each direction weighted by how well the '
                               'lengths see it against this prior'
                               % calibration.DEFAULT_PRIOR_STD)
    estimate.add_argument('--projection', action='store_true',
                          help='write the projection of the fit on the identifiable '
                               'directions instead (the others at nominal)')
    parser.set_defaults(func=run_calibrate_command)


def load_measurements(path):
    """
    Read the robot's own measurements (and the simulation truth, if any) of a recording.

    Returns
    -------
    dict
        ``t`` (M,), ``lengths``, ``velocities``, ``torques`` (M, 8) [s, m, m/s, N m],
        ``imu_t``, ``imu_yaw`` (I,) [s, rad], ``desired_t`` (D,), ``desired_pose``
        (D, 5) [s; m, m, m, rad, rad] (empty if not recorded), ``source`` (topic),
        ``truth`` (dict of the metadata record, JSON-decoded, or None).

    Raises
    ------
    CalibrationInputError
        Not an MCAP file, or no length samples.

    """
    from mcap.reader import make_reader
    from cdpr_recording.mcap_recording import read_messages
    from cdpr_recording.recording_reader import topic_matches
    from cdpr_kinematics.geometry import yaw_from_quaternion
    try:
        with open(path, 'rb') as stream:
            reader = make_reader(stream)
            summary = reader.get_summary()
            topics = sorted({c.topic for c in summary.channels.values()}) if summary else []
            truth = None
            for record in reader.iter_metadata():
                if record.name == TRUTH_METADATA:
                    truth = {k: (v if k == 'preset' else json.loads(v))
                             for k, v in record.metadata.items()}
    except OSError:
        raise
    except Exception as error:  # noqa: B902 - mcap raises several types; re-raised typed
        raise CalibrationInputError('%s is not a readable MCAP file: %s'
                                    % (path, one_line(error) or type(error).__name__)) from None
    samples = [t for t in topics if topic_matches(t, names.TOPIC_CONTROL_SAMPLES)]
    joints = [t for t in topics if topic_matches(t, names.TOPIC_JOINT_STATES)]
    imu = [t for t in topics if topic_matches(t, names.TOPIC_IMU)]
    desired = [t for t in topics if topic_matches(t, names.TOPIC_DESIRED_POSE)]
    wanted = (samples or joints) + imu + desired
    rows, imu_rows, desired_rows = [], [], []
    for topic, _, log_time, msg in read_messages(path, wanted):
        stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec    # every one has it
        if topic in desired:
            p = msg.pose
            desired_rows.append((stamp, p.x, p.y, p.z, p.psi, p.theta))
            continue
        if topic in imu:
            o = msg.orientation
            imu_rows.append((stamp, float(yaw_from_quaternion(o.x, o.y, o.z, o.w))))
            continue
        if samples:
            order = [list(msg.joint_names).index(n) for n in names.JOINT_NAMES]
            n = len(msg.time)
            width = len(msg.joint_names)
            arrays = [np.asarray(getattr(msg, key), dtype=float).reshape(n, width)[:, order]
                      for key in ('position', 'velocity', 'effort')]
            rows.append((stamp + np.asarray(msg.time, dtype=float), *arrays))
        else:
            order = [list(msg.name).index(n) for n in names.JOINT_NAMES]
            velocity = [msg.velocity[k] for k in order] if msg.velocity else [math.nan] * 8
            effort = [msg.effort[k] for k in order] if msg.effort else [math.nan] * 8
            rows.append((np.array([stamp]), np.array([[msg.position[k] for k in order]]),
                         np.array([velocity]), np.array([effort])))
    if not rows:
        raise CalibrationInputError('%s has no %s or %s messages: nothing to calibrate from'
                                    % (path, names.TOPIC_CONTROL_SAMPLES,
                                       names.TOPIC_JOINT_STATES))
    t, lengths, velocities, torques = (np.concatenate(part) for part in zip(*rows))
    valid = np.all(np.isfinite(lengths), axis=1) & np.all(np.isfinite(torques), axis=1)
    imu_rows = np.array(imu_rows, dtype=float).reshape(-1, 2)
    desired_rows = np.array(desired_rows, dtype=float).reshape(-1, 6)
    desired_rows = desired_rows[np.all(np.isfinite(desired_rows), axis=1)]
    desired_rows = desired_rows[np.argsort(desired_rows[:, 0], kind='stable')]
    return {'t': t[valid], 'lengths': lengths[valid], 'velocities': velocities[valid],
            'torques': torques[valid], 'imu_t': imu_rows[:, 0], 'imu_yaw': imu_rows[:, 1],
            'desired_t': desired_rows[:, 0], 'desired_pose': desired_rows[:, 1:],
            'source': (samples or joints)[0], 'truth': truth}


def truth_vector(truth):
    """Return the true parameter vector (56,) of a simulation truth record, or None."""
    keys = ('model_base_anchor_offsets', 'model_platform_anchor_offsets', 'model_length_offsets')
    if truth is None or not all(k in truth for k in keys):
        return None
    return calibration.join_parameters(*(np.asarray(truth[k], dtype=float) for k in keys))


def _desired_at(measurements, t):
    """Return the desired pose (N, 5) at the times t (held at the ends), or None."""
    desired_t = measurements.get('desired_t')
    if desired_t is None or len(desired_t) < 2:
        return None
    pose = measurements['desired_pose']
    return np.stack([np.interp(t, desired_t, pose[:, k]) for k in range(5)], axis=1)


def calibrate(measurements, params, cable_stiffness=calibration.DEFAULT_CABLE_STIFFNESS,
              dead_length=calibration.DEFAULT_DEAD_LENGTH, max_std=calibration.DEFAULT_MAX_STD,
              noise_std=None, min_tension=calibration.DEFAULT_MIN_TENSION, all_seen=False,
              prior_std=calibration.DEFAULT_PRIOR_STD, creep=False, fit_friction=True):
    """
    Identify the calibration of a recording's measurements (see :func:`load_measurements`).

    ``all_seen``: the calibrated parameters are the least-squares fit over every
    seen direction (``result.theta_fit``) instead of its identifiable projection;
    ``prior_std`` [m]: the maximum a posteriori estimate with that build tolerance
    (:func:`cdpr_kinematics.calibration.identify`); None: the projection on the
    identifiable directions (the others nominal). ``creep``: the samples are the
    ends of the creeps of a creep excitation (every drive sliding, its friction
    from the model's K_c, K_v) instead of the ends of the dwells
    (:func:`cdpr_kinematics.calibration.dwell_samples`); with ``fit_friction`` the
    statics also fit each drive's error of the model's Coulomb friction
    (:func:`cdpr_kinematics.calibration.static_tensions` with the rate signs).

    Returns
    -------
    dict
        ``samples`` (DwellSamples), ``result`` (CalibrationResult), ``imu_offset``
        [rad], ``imu_offset_std`` [rad], ``comparison`` (truth_comparison or None),
        ``calibrated_params`` (RobotParams), ``wall_time`` [s].

    """
    tick = time.perf_counter()
    nominal = calibration.nominal_params(params)
    t = measurements['t']
    if len(t) < 2:
        raise CalibrationInputError('%d length samples: not a recording of a motion' % len(t))
    samples = calibration.dwell_samples(t, measurements['lengths'], measurements['velocities'],
                                        measurements['torques'], nominal.r_w, nominal.K_c,
                                        nominal.K_v, creep=creep)
    if len(samples) < 12:
        found = ('creeps found (all drives sliding at 0.2-10 mm/s, one direction, for >= '
                 '0.3 s)' if creep else 'dwells found (drives within 2 mm/s for >= 0.3 s)')
        raise CalibrationInputError(
            '%d quasi-static %s: at least 12 are needed; record the excitation motion (cdpr '
            'sim excite%s)' % (len(samples), found, ' --creep-speed' if creep else ''))
    valid = samples.tensions >= min_tension
    guesses = _desired_at(measurements, samples.t)
    for _ in range(1 + OUTLIER_ROUNDS):
        result = calibration.identify(samples.lengths, nominal, samples.tensions,
                                      cable_stiffness=cable_stiffness, dead_length=dead_length,
                                      max_std=max_std, noise_std=noise_std,
                                      min_tension=min_tension, valid=valid,
                                      prior_std=prior_std, pose_guesses=guesses,
                                      signs=samples.signs if creep and fit_friction else None)
        # Outliers: a sample whose least-squares residual is far above the noise
        # (not at rest, a pose on another FK branch, an unmodelled contact) is
        # left out and the identification repeated.
        rms = np.sqrt(np.nanmean(result.residual_fit ** 2, axis=1))
        bad = rms > OUTLIER_FACTOR * result.noise_std
        if not np.any(bad):
            break
        valid = valid.copy()
        valid[np.flatnonzero(result.used)[bad]] = False
    if all_seen:
        result = dataclasses.replace(result, theta=result.theta_fit)
        result = dataclasses.replace(result, residual_after=result.residual_fit)
    offset, spread = calibration.imu_yaw_offset(
        result.poses, samples.t[result.used], measurements['imu_t'], measurements['imu_yaw'],
        nominal)
    truth = truth_vector(measurements.get('truth'))
    comparison = None if truth is None else calibration.truth_comparison(result, truth)
    calibrated = calibration.calibrated_params(nominal, result)
    if all_seen:
        estimate = 'least squares over every seen direction (--all-seen)'
    elif prior_std is None:
        estimate = 'projection on the identifiable directions, the others nominal'
    else:
        estimate = 'maximum a posteriori, prior std %.2f mm per coordinate' % (prior_std * 1e3)
    return {'samples': samples, 'result': result, 'imu_offset': offset, 'estimate': estimate,
            'imu_offset_std': spread, 'comparison': comparison,
            'calibrated_params': calibrated, 'wall_time': time.perf_counter() - tick}


def summary_dict(out):
    """Return the JSON-able summary of :func:`calibrate`'s output (SI units)."""
    result = out['result']
    summary = {
        'samples': int(len(out['samples'])), 'samples_used': int(np.sum(result.used)),
        'lengths_left_out': int(np.sum(~result.valid[result.used])),
        'singular_values': result.singular_values.tolist(), 'threshold': result.threshold,
        'identifiable': result.rank, 'condition': result.condition,
        'noise_std': result.noise_std, 'iterations': result.iterations,
        'converged': result.converged,
        'residual_rms_before': result.rms_per_cable(result.residual_before).tolist(),
        'residual_rms_after': result.rms_per_cable(result.residual_after).tolist(),
        'base_anchor_offsets': result.base_offsets.tolist(),
        'platform_anchor_offsets': result.platform_offsets.tolist(),
        'length_offsets': result.length_offsets.tolist(),
        'parameter_std': result.parameter_std.tolist(),
        'imu_yaw_offset': out['imu_offset'], 'imu_yaw_offset_std': out['imu_offset_std'],
        'estimate': out['estimate'],
        'compliance': list(result.compliance), 'wall_time_s': out['wall_time'],
    }
    comparison = out['comparison']
    if comparison is not None:
        summary.update(
            error=comparison['error'].tolist(),
            error_projected=comparison['error_projected'].tolist(),
            max_error=comparison['max_error'],
            max_error_projected=comparison['max_error_projected'],
            truth_outside_identifiable=comparison['truth_outside'])
    return summary


def format_report(out):
    """Return the text report of :func:`calibrate`'s output."""
    result = out['result']
    lines = []
    lines.append('quasi-static samples:   %d dwells, %d used (>= 6 taut cables), %d lengths '
                 'left out (tension < min)' % (len(out['samples']), np.sum(result.used),
                                               np.sum(~result.valid[result.used])))
    lines.append('singular values of J_red [m/m]:')
    s = result.singular_values
    for k in range(0, len(s), 8):
        lines.append('  ' + ' '.join('%9.3g' % v for v in s[k:k + 8]))
    lines.append('threshold:              %.3g (noise %.1f um / max std %.1f um)'
                 % (result.threshold, result.noise_std * 1e6,
                    result.noise_std / result.threshold * 1e6))
    lines.append('identifiable:           %d of %d directions (14 are gauges)'
                 % (result.rank, calibration.N_PARAMETERS))
    lines.append('condition (identif.):   %.1f' % result.condition)
    lines.append('written estimate:       %s' % out['estimate'])
    lines.append('iterations:             %d (%s)'
                 % (result.iterations, 'converged' if result.converged else 'NOT converged'))
    before = result.rms_per_cable(result.residual_before) * 1e6
    after = result.rms_per_cable(result.residual_after) * 1e6
    lines.append('residual RMS per cable [um]  %s' % ' '.join('%9s' % n for n in
                                                              names.JOINT_NAMES))
    lines.append('  nominal                    %s' % ' '.join('%9.1f' % v for v in before))
    lines.append('  calibrated                 %s' % ' '.join('%9.1f' % v for v in after))
    lines.append('identified [mm] (+- 1 sigma)   Da x, y, z | Db x, y, z | delta')
    std = result.parameter_std.reshape(-1)
    for k, name in enumerate(names.JOINT_NAMES):
        da = result.base_offsets[k] * 1e3
        db = result.platform_offsets[k] * 1e3
        lines.append('  %-9s %s | %s | %7.3f +- %.3f' % (
            name, ' '.join('%7.3f' % v for v in da), ' '.join('%7.3f' % v for v in db),
            result.length_offsets[k] * 1e3, std[48 + k] * 1e3))
    lines.append('IMU yaw offset:         %.3f deg (+- %.3f deg over the samples): bias plus '
                 'the sub-platform rotation gauge' % (math.degrees(out['imu_offset']),
                                                      math.degrees(out['imu_offset_std'])))
    comparison = out['comparison']
    if comparison is not None:
        lines.append('simulation truth: identified - true [mm] per parameter:')
        error = comparison['error'] * 1e3
        projected = comparison['error_projected'] * 1e3
        for k, name in enumerate(names.JOINT_NAMES):
            lines.append('  %-9s %s | %s | %7.3f' % (
                name, ' '.join('%7.3f' % v for v in error[3 * k:3 * k + 3]),
                ' '.join('%7.3f' % v for v in error[24 + 3 * k:27 + 3 * k]), error[48 + k]))
        lines.append('max |identified - true|:                    %.3f mm'
                     % (comparison['max_error'] * 1e3))
        lines.append('max of its identifiable part:               %.3f mm (truth outside the '
                     'identifiable subspace: %.3f mm)' % (np.max(np.abs(projected)),
                                                          comparison['truth_outside'] * 1e3))
    lines.append('wall time:              %.2f s' % out['wall_time'])
    return '\n'.join(lines)


def run_calibrate_command(args):
    """Run ``cdpr calibrate``; return the exit status."""
    from cdpr_kinematics.params import load_robot_params, write_robot_params
    try:
        from cdpr_recording.recording_reader import find_mcap
        path = find_mcap(args.bag)
        params = load_robot_params(args.params)
        measurements = load_measurements(path)
        out = calibrate(measurements, params, cable_stiffness=args.cable_stiffness,
                        dead_length=args.dead_length, max_std=args.max_std,
                        noise_std=args.noise_std, min_tension=args.min_tension,
                        all_seen=args.all_seen,
                        prior_std=None if args.projection else args.prior_std,
                        creep=args.creep)
    except (ValueError, OSError) as error:
        print('cdpr calibrate: error: %s' % one_line(error), file=sys.stderr)
        return 2
    result = out['result']
    comment = ('calibrated by cdpr calibrate from %s: %d samples, %d of 56 directions '
               'identifiable, condition %.1f, residual RMS %.1f um (nominal %.1f um)'
               % (path, np.sum(result.used), result.rank, result.condition,
                  np.sqrt(np.nanmean(result.residual_after ** 2)) * 1e6,
                  np.sqrt(np.nanmean(result.residual_before ** 2)) * 1e6))
    write_robot_params(out['calibrated_params'], args.out, comment=comment)
    figures = []
    if args.plots:
        from cdpr_recording.calibration_plots import plot_calibration
        figures = plot_calibration(result, args.plots, out['comparison'])
    if args.json:
        summary = summary_dict(out)
        summary.update(output=str(args.out), figures=[str(f) for f in figures],
                       source=str(path))
        print(json.dumps(summary, indent=2, sort_keys=True))
    else:
        print(format_report(out))
        print('calibrated parameter file: %s' % args.out)
        if figures:
            print('figures: %s' % ', '.join(str(f) for f in figures))
    return 0 if result.converged else 1
