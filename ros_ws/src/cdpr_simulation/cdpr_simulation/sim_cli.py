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
Subcommands ``cdpr sim`` and ``cdpr report`` (offline run of the stack, analysis).

- ``cdpr sim circle [--out DIR] [--no-feedforward] [--mismatch PRESET] [--json]
  [--duration T]``: the paper's circle (Eq. 65, period T) through the whole
  stack without ROS; writes ``DIR/run.mcap``, the figures and ``summary.json``.
- ``cdpr sim goal X Y Z PSI THETA [--duration T] [--mm] [--deg] ...``: a checked
  point-to-point move from the home pose; a rejected goal prints why and exits
  with status 1, nothing moves.
- ``cdpr report BAG [--out DIR] [--json] [--compare BAG2 ... [--labels A,B]]``:
  the same summary and figures from any ROS 2 MCAP recording (offline run or
  rosbag2 of the prototype); ``--compare`` draws the TRUE errors of offline
  recordings on one figure (e.g. before / after calibration).
- ``cdpr sim circle --seeds N [--mismatch PRESET] [--seed S] [--json]``: the
  robustness table over seeds S..S+N-1 (:mod:`cdpr_simulation.robustness`).
"""

import json
import math
import pathlib
import sys
import time

from cdpr_kinematics.cli_args import (add_parser, finite_float, integer_type, non_negative_float,
                                      one_line, positive_float)
from cdpr_planning.excitation import DEFAULT_POSES as EXCITATION_POSES
from cdpr_planning.goal_check import GoalRejected

DEFAULT_OUT = {'circle': 'runs/circle', 'goal': 'runs/goal', 'excite': 'runs/excite'}


def _common_sim_arguments(parser):
    parser.add_argument('--out', metavar='DIR', default=None,
                        help='output folder for run.mcap, the figures and summary.json '
                             '(default: %s)' % ', '.join('%s for %s' % (v, k)
                                                         for k, v in DEFAULT_OUT.items()))
    parser.add_argument('--no-feedforward', action='store_true',
                        help='PID only: no drive-train and tension feedforward (comparison)')
    parser.add_argument('--mismatch', default='default', metavar='PRESET',
                        help='plant/model mismatch preset of simulation.yaml: none | default | '
                             'geometry-1mm | geometry-3mm (default: default)')
    parser.add_argument('--mismatch-seed', type=integer_type(low=0, high=2 ** 32 - 1),
                        default=None, metavar='N',
                        help='seed of the mismatch draw (default: offline.mismatch_seed of '
                             'the simulation configuration)')
    parser.add_argument('--json', action='store_true',
                        help='print the summary as JSON on stdout (SI units)')
    parser.add_argument('--seed', type=integer_type(low=0, high=2 ** 32 - 1), default=0,
                        help='seed of the IMU noise')
    parser.add_argument('--realtime', action='store_true',
                        help='pace the loop at the control rate in wall-clock time '
                             '(RealtimeLoop; overruns counted); default: unpaced')
    parser.add_argument('--no-plots', action='store_true', help='skip the PNG figures')
    parser.add_argument('--params', metavar='FILE', default=None,
                        help="robot parameter file of the controller's model, e.g. a "
                             'calibrated one (default: shipped robot.yaml)')
    parser.add_argument('--plant-params', metavar='FILE', default=None,
                        help='nominal robot parameters the PLANT is made from with the '
                             'mismatch preset (default: shipped robot.yaml; not --params, '
                             'so that a calibrated model does not change the truth)')
    parser.add_argument('--sim-config', metavar='FILE', default=None,
                        help='simulation parameter file (default: shipped simulation.yaml)')


def register(subparsers):
    """Add ``sim`` (circle, goal, excite) to the ``cdpr`` parser."""
    sim = add_parser(
        subparsers, 'sim', help='offline run of the whole stack (no ROS): trajectory, controller, '
                    'simulated robot, FK; MCAP + figures',
        description='Run planning -> controller -> simulated robot -> FK at 1 kHz in '
                    'simulated time, record the ROS topics to DIR/run.mcap and plot.')
    motions = sim.add_subparsers(dest='motion', metavar='MOTION')
    motions.required = True
    circle = add_parser(motions, 'circle', help="the paper's test circle, Eq. (65)")
    # Finite at parsing; > 0 checked by run_circle_command (status 2, one line).
    circle.add_argument('--duration', type=finite_float, default=5.0, metavar='T',
                        help='period T of the circle [s] (default 5, as in the paper)')
    circle.add_argument('--seeds', type=integer_type(low=1, high=10000), default=None,
                        metavar='N',
                        help='robustness table: run seeds S..S+N-1 (S = --seed; each seeds '
                             'the mismatch and the IMU noise) without recordings or figures')
    _common_sim_arguments(circle)
    circle.set_defaults(func=run_circle_command)
    goal = add_parser(motions, 'goal', help='a checked point-to-point move from the home pose')
    for name, unit in (('x', 'm'), ('y', 'm'), ('z', 'm'), ('psi', 'rad'), ('theta', 'rad')):
        goal.add_argument(name, type=finite_float,
                          help='goal %s [%s] (see --mm, --deg)' % (name, unit))
    goal.add_argument('--duration', type=non_negative_float, default=0.0, metavar='T',
                      help='motion time [s] (default 0: from the configured limits)')
    goal.add_argument('--mm', action='store_true', help='x, y, z are in millimetres')
    goal.add_argument('--deg', action='store_true', help='psi, theta are in degrees')
    _common_sim_arguments(goal)
    goal.set_defaults(func=run_goal_command)
    excite = add_parser(
        motions, 'excite', help='the excitation motion of the self-calibration: dwell poses '
                                'for `cdpr calibrate` (planning.excitation)')
    excite.add_argument('--poses', type=integer_type(low=20, high=500),
                        default=EXCITATION_POSES, metavar='N',
                        help='number of dwell poses (default %d)' % EXCITATION_POSES)
    excite.add_argument('--dwell', type=finite_float, default=0.8, metavar='T',
                        help='hold at each pose [s] (default 0.8; the calibration averages '
                             'the last 0.1 s)')
    excite.add_argument('--excitation-seed', type=integer_type(low=0, high=2 ** 32 - 1),
                        default=0, metavar='S',
                        help='seed of the candidate poses (default 0: the shipped motion)')
    excite.add_argument('--creep-speed', type=positive_float, default=None, metavar='V',
                        help='instead of the dwells, two creeps through each pose in which '
                             'every drive slides, the fastest cable at V [m/s] (e.g. 0.004; '
                             'calibrate with `cdpr calibrate --creep`)')
    excite.add_argument('--creep-time', type=finite_float, default=1.0, metavar='T',
                        help='duration of each creep [s] (default 1.0)')
    _common_sim_arguments(excite)
    excite.set_defaults(func=run_excite_command)


def _load_params(args):
    from cdpr_kinematics.params import load_robot_params
    return load_robot_params(args.params)


def _simulate(args, plan, motion):
    """Plan with ``plan(params)``, run, record, plot, print; return the exit status."""
    from cdpr_recording import report
    from cdpr_simulation import offline_stack, run_recording
    from cdpr_simulation.simulation_config import load_simulation_config
    import numpy as np
    from cdpr_kinematics.params import load_robot_params
    try:
        params = _load_params(args)
        nominal = load_robot_params(args.plant_params)
        sim_config = load_simulation_config(args.sim_config)
        sim_config.preset(args.mismatch)             # unknown preset: error before planning
    except (ValueError, OSError) as error:
        # RobotParamsError, SimulationConfigError, ControllerConfigError ...: one line.
        print('cdpr sim %s: error: %s' % (motion, one_line(error)), file=sys.stderr)
        return 2
    out = pathlib.Path(args.out or DEFAULT_OUT[motion])
    try:
        trajectory = plan(params)
    except GoalRejected as rejection:
        print('cdpr sim %s: goal rejected (%s): %s; nothing moved'
              % (motion, rejection.reason.name, rejection.message), file=sys.stderr)
        return 1
    except ValueError as error:
        # ExcitationError, TrajectoryError ...: a motion that cannot be planned.
        print('cdpr sim %s: error: %s; nothing moved' % (motion, one_line(error)),
              file=sys.stderr)
        return 2
    run = offline_stack.run_offline(
        trajectory, params, mismatch=args.mismatch, feedforward=not args.no_feedforward,
        sim_config=sim_config, seed=args.seed, goal_id=motion if motion == 'goal' else '',
        paced=args.realtime, nominal_params=nominal, mismatch_seed=args.mismatch_seed)
    tick = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    mcap_path = out / 'run.mcap'
    offline_stack.write_recording(run, mcap_path)
    record_time = time.perf_counter() - tick
    recording = run_recording.recording_from_run(run)
    summary = report.summarize(recording, params)
    summary['source'] = str(mcap_path)
    tick = time.perf_counter()
    figures = [] if args.no_plots else report.plot_report(recording, out, params)
    plot_time = time.perf_counter() - tick
    info = run.info
    summary['compute_time_mean_us'] = float(run.compute_time.mean() * 1e6)
    summary['compute_time_median_us'] = float(np.median(run.compute_time) * 1e6)
    summary['compute_time_max_us'] = float(run.compute_time.max() * 1e6)
    summary.update(
        mcap=str(mcap_path), figures=[str(f) for f in figures], mismatch=args.mismatch,
        feedforward=not args.no_feedforward, simulated_time_s=info['simulated_time'],
        loop_wall_time_s=info['loop_wall_time'], real_time_factor=info['real_time_factor'],
        record_wall_time_s=record_time, plot_wall_time_s=plot_time,
        controller_state=info['controller_state'], controller_fault=info['controller_fault'],
        plant_failure=info['failure'] or None, fk_failures=info['fk_failures'],
        overruns_note=('paced at the control rate (RealtimeLoop): overruns are missed '
                       'deadlines' if info['paced'] else
                       'unpaced run in simulated time: no overruns by construction; '
                       'compute_time_* is the controller update time'),
        loop_stats=info['loop_stats'], mismatch_seed=info['mismatch_seed'], truth=run.truth)
    report.write_summary_json(summary, out / 'summary.json')
    if args.json:
        print(json.dumps(summary, indent=2, sort_keys=True))
    else:
        print(report.format_summary(summary))
        print('real-time factor:             %.1fx (%.2f s simulated in %.2f s, %s; '
              'recording %.2f s, figures %.2f s)'
              % (info['real_time_factor'], info['simulated_time'], info['loop_wall_time'],
                 'paced' if info['paced'] else 'unpaced', record_time, plot_time))
        if info['failure'] or info['controller_fault'] != 'NONE':
            print('WARNING: %s' % (info['failure'] or 'controller fault %s'
                                   % info['controller_fault']))
    where = ('figures: %s' % ', '.join(str(f) for f in figures)) if figures else 'no figures'
    print('recording: %s\n%s' % (mcap_path, where), file=sys.stderr if args.json else sys.stdout)
    return 0 if not info['failure'] and info['controller_fault'] == 'NONE' else 1


def run_circle_command(args):
    """Run ``cdpr sim circle``; return the exit status."""
    from cdpr_simulation import offline_stack
    if not math.isfinite(args.duration) or args.duration <= 0.0:
        raise ValueError('--duration must be a finite period > 0 s, got %r' % args.duration)
    if args.seeds is not None:
        return _robustness(args)
    return _simulate(args, lambda params: offline_stack.plan_circle(params, args.duration),
                     'circle')


def run_excite_command(args):
    """Run ``cdpr sim excite``: the excitation motion, recorded for ``cdpr calibrate``."""
    from cdpr_planning.excitation import plan_excitation
    creep = ({} if args.creep_speed is None
             else {'creep_speed': args.creep_speed, 'creep_time': args.creep_time})
    return _simulate(args, lambda params: plan_excitation(
        params, n_poses=args.poses, dwell=args.dwell, seed=args.excitation_seed, **creep),
        'excite')


def _robustness(args):
    """``cdpr sim circle --seeds N``: the robustness table; 0 if every run is taut, no fault."""
    from cdpr_simulation import offline_stack, robustness
    from cdpr_simulation.simulation_config import load_simulation_config
    from cdpr_kinematics.params import load_robot_params
    try:
        params = _load_params(args)
        nominal = load_robot_params(args.plant_params)
        sim_config = load_simulation_config(args.sim_config)
        sim_config.preset(args.mismatch)
    except (ValueError, OSError) as error:
        print('cdpr sim circle: error: %s' % one_line(error), file=sys.stderr)
        return 2
    try:
        trajectory = offline_stack.plan_circle(params, args.duration)
    except GoalRejected as rejection:
        print('cdpr sim circle: rejected (%s): %s' % (rejection.reason.name, rejection.message),
              file=sys.stderr)
        return 1

    def progress(i, n, metrics):
        print('  run %d/%d seed %d: %s' % (i + 1, n, metrics['seed'],
                                           metrics['fault'] or ('slack' if metrics['slack']
                                                                else 'ok')),
              file=sys.stderr)

    result = robustness.robustness_study(
        trajectory, params, args.mismatch, range(args.seed, args.seed + args.seeds),
        sim_config, nominal_params=nominal, feedforward=not args.no_feedforward,
        progress=progress if not args.json else None)
    if args.json:
        print(json.dumps(result, indent=2, sort_keys=True))
    else:
        print(robustness.format_table(result))
    return 0 if result['fraction_ok'] == 1.0 else 1


def run_goal_command(args):
    """Run ``cdpr sim goal X Y Z PSI THETA``; return the exit status."""
    from cdpr_simulation import offline_stack
    scale = 1e-3 if args.mm else 1.0
    angle = math.pi / 180.0 if args.deg else 1.0
    goal = (args.x * scale, args.y * scale, args.z * scale, args.psi * angle,
            args.theta * angle)
    return _simulate(args, lambda params: offline_stack.plan_goal(params, goal, args.duration),
                     'goal')
