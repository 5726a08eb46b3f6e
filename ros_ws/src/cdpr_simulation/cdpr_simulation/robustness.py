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
Robustness of the stack against a mismatch preset, over many seeds.

``cdpr sim circle --mismatch geometry-3mm --seeds 50`` runs the offline stack
(:func:`cdpr_simulation.offline_stack.run_offline`) once per seed S..S+n-1 (the
seed draws the plant's mismatch and the IMU noise), keeps no recording and no
figure, and tabulates per run, over the motion (trajectory start to the end of
the run, the final hold included):

- slack: any PHYSICAL cable (pairs counted strand by strand, ground-truth
  tensions of the plant, sampled every control cycle) at or below
  ``slack_tension`` (default 0 N, i.e. f_min of the shipped robot.yaml);
- controller faults (and plant failures), by kind;
- max |l_d - l_enc| over cables and cycles [m], the encoder cable-length error
  against the controller's reference, and the part of it in the range of the
  model's length Jacobian at the reference pose, ``|P e|_inf`` with ``P = J
  J^+`` (J = dl/dq, 8 x 5, Eq. 32): the rest, ``(I - P) e``, is the geometric
  inconsistency of the 8 lengths that no pose can remove;
- max |p_true - p_ref| [m] (true Cartesian position error) and the max
  absolute angle errors of psi, theta and the end-effector angle phi (Eq. 6) [rad];
- min physical tension [N] and max |tau| / torque_max [1].

The table gives the fraction of runs without slack, without fault, and with
neither, and for every metric its min / median / p90 / max over the runs.
"""

import dataclasses
import math
import time

from cdpr_control.controller_config import load_controller_config
from cdpr_kinematics import geometry
from cdpr_kinematics.jacobian import pose_jacobian
from cdpr_simulation.offline_stack import run_offline
import numpy as np

__all__ = ['METRICS', 'format_table', 'robustness_study', 'run_metrics']

#: Per-run metrics of the table: (key, unit, description).
METRICS = (
    ('max_cable_length_error_m', 'm', 'max |l_d - l_enc|'),
    ('max_cable_length_error_range_m', 'm', 'max |P (l_d - l_enc)|, P = J J^+'),
    ('max_cable_length_error_null_m', 'm', 'max |(I - P) (l_d - l_enc)|'),
    ('max_position_error_m', 'm', 'max |p_true - p_ref|'),
    ('max_psi_error_rad', 'rad', 'max |psi_true - psi_ref|'),
    ('max_theta_error_rad', 'rad', 'max |theta_true - theta_ref|'),
    ('max_phi_error_rad', 'rad', 'max |phi_true - phi_ref| (Eq. 6)'),
    ('min_physical_tension_n', 'N', 'min physical cable tension (ground truth)'),
    ('max_torque_ratio', '1', 'max |tau| / torque_max'),
)


def _range_projection(jac, error):
    """Return P e (N, 8) with P = J J^+ for J (N, 8, 5) of full column rank."""
    jt = np.swapaxes(jac, -1, -2)
    coefficients = np.linalg.solve(jt @ jac, (jt @ error[..., None]))
    return (jac @ coefficients)[..., 0]


def run_metrics(run, torque_max, slack_tension=0.0):
    """
    Return the metrics of one offline run (module docstring).

    Parameters
    ----------
    run : OfflineRun
        The run (ground-truth tensions sampled every cycle advised).
    torque_max : float
        Torque limit of the controller [N m].
    slack_tension : float
        A physical tension at or below this is slack [N].

    Returns
    -------
    dict
        The :data:`METRICS` keys, ``slack`` (bool), ``fault`` (str or ''),
        ``cycles_slack`` (int), ``seed`` and ``mismatch_seed``.

    """
    params = run.model_params
    start = int(round(run.trajectory_start * run.info['control_rate']))
    if start >= len(run.t):
        start = 0                    # stopped before the motion: the whole run
    window = slice(start, len(run.t))
    error = run.reference_lengths[window] - run.lengths[window]
    reference = run.reference_pose[window]
    true = run.true_pose[window]
    projected = _range_projection(pose_jacobian(reference, params), error)
    angle_ref = geometry.end_effector_angle(reference[:, 3], reference[:, 4], params)
    angle_true = geometry.end_effector_angle(true[:, 3], true[:, 4], params)
    in_window = run.tension_index >= start
    tensions = run.tensions[in_window]
    fault = run.info['controller_fault']
    failure = run.info['failure']
    torques = np.abs(run.torques[window])
    metrics = {
        'seed': run.info['seed'], 'mismatch_seed': run.info['mismatch_seed'],
        'max_cable_length_error_m': float(np.max(np.abs(error))),
        'max_cable_length_error_range_m': float(np.max(np.abs(projected))),
        'max_cable_length_error_null_m': float(np.max(np.abs(error - projected))),
        'max_position_error_m': float(np.max(np.linalg.norm(true[:, :3] - reference[:, :3],
                                                            axis=1))),
        'max_psi_error_rad': float(np.max(np.abs(
            geometry.wrap_angle(true[:, 3] - reference[:, 3])))),
        'max_theta_error_rad': float(np.max(np.abs(true[:, 4] - reference[:, 4]))),
        'max_phi_error_rad': float(np.max(np.abs(geometry.wrap_angle(angle_true - angle_ref)))),
        'min_physical_tension_n': float(np.min(tensions)) if tensions.size else math.nan,
        'max_torque_ratio': float(np.max(torques) / torque_max),
        'cycles_slack': int(np.sum(np.any(tensions <= slack_tension, axis=1))),
        'fault': ('plant stopped') if failure else ('' if fault == 'NONE' else fault),
        'failure': failure,
    }
    metrics['slack'] = metrics['cycles_slack'] > 0
    return metrics


def _distribution(values):
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if not values.size:
        return {'min': None, 'median': None, 'p90': None, 'max': None}
    return {'min': float(values.min()), 'median': float(np.median(values)),
            'p90': float(np.percentile(values, 90)), 'max': float(values.max())}


def robustness_study(trajectory, params, mismatch, seeds, sim_config, nominal_params=None,
                     controller_config=None, feedforward=True, slack_tension=0.0,
                     progress=None):
    """
    Run the offline stack once per seed and tabulate the metrics (module docstring).

    Parameters
    ----------
    trajectory : CableTrajectory
        The motion (model parameters).
    params : RobotParams
        The controller's model.
    mismatch : str
        Mismatch preset.
    seeds : sequence of int
        Seeds of the runs (each seeds the mismatch and the IMU noise).
    sim_config : SimulationConfig
        Simulation configuration; the tensions are sampled every cycle here.
    nominal_params : RobotParams, optional
        Nominal parameters of the plant (default: ``params``).
    controller_config : ControllerConfig, optional
        Default: the shipped controller.yaml.
    feedforward : bool
        False: PID only.
    slack_tension : float
        Slack threshold [N].
    progress : callable, optional
        ``progress(i, n, metrics)`` after each run.

    Returns
    -------
    dict
        ``preset``, ``seeds``, ``runs``, ``fraction_without_slack``,
        ``fraction_without_fault``, ``fraction_ok`` (neither), ``faults`` (kind ->
        count), ``metrics`` (key -> min / median / p90 / max), ``per_run`` (list of
        :func:`run_metrics`), ``wall_time_s`` and ``simulated_time_s``.

    """
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError('robustness_study needs at least one seed')
    config = load_controller_config() if controller_config is None else controller_config
    rate = sim_config.offline.control_rate
    sim_config = dataclasses.replace(
        sim_config, offline=dataclasses.replace(sim_config.offline, tension_rate=rate))
    per_run = []
    simulated = 0.0
    tick = time.perf_counter()
    for i, seed in enumerate(seeds):
        run = run_offline(trajectory, params, mismatch=mismatch, feedforward=feedforward,
                          sim_config=sim_config, controller_config=config, seed=seed,
                          nominal_params=nominal_params, mismatch_seed=seed)
        metrics = run_metrics(run, config.torque_max, slack_tension)
        simulated += run.info['simulated_time']
        per_run.append(metrics)
        if progress is not None:
            progress(i, len(seeds), metrics)
    wall = time.perf_counter() - tick
    faults = {}
    for metrics in per_run:
        if metrics['fault']:
            faults[metrics['fault']] = faults.get(metrics['fault'], 0) + 1
    n = len(per_run)
    return {
        'preset': mismatch, 'seeds': seeds, 'runs': n, 'slack_tension_n': float(slack_tension),
        'fraction_without_slack': sum(not m['slack'] for m in per_run) / n,
        'fraction_without_fault': sum(not m['fault'] for m in per_run) / n,
        'fraction_ok': sum(not m['slack'] and not m['fault'] for m in per_run) / n,
        'faults': faults,
        'metrics': {key: _distribution([m[key] for m in per_run]) for key, _, _ in METRICS},
        'per_run': per_run, 'wall_time_s': wall, 'simulated_time_s': simulated,
    }


def format_table(result):
    """Return the robustness table as text (lengths in mm, angles in deg)."""
    n = result['runs']
    lines = ['robustness: preset %s, %d runs (seeds %d..%d), %.1f s wall for %.1f s simulated'
             % (result['preset'], n, result['seeds'][0], result['seeds'][-1],
                result['wall_time_s'], result['simulated_time_s']),
             '  runs without slack (physical tension <= %g N): %d / %d (%.0f %%)'
             % (result['slack_tension_n'], round(result['fraction_without_slack'] * n), n,
                100 * result['fraction_without_slack']),
             '  runs without controller fault:                 %d / %d (%.0f %%)'
             % (round(result['fraction_without_fault'] * n), n,
                100 * result['fraction_without_fault']),
             '  runs with neither:                             %d / %d (%.0f %%)'
             % (round(result['fraction_ok'] * n), n, 100 * result['fraction_ok'])]
    if result['faults']:
        faults = sorted(result['faults'].items())
        lines.append('  faults: ' + ', '.join('%s x%d' % (kind, count) for kind, count in faults))
    lines.append('  %-46s %10s %10s %10s %10s' % ('metric', 'min', 'median', 'p90', 'max'))
    for key, unit, description in METRICS:
        scale, shown = {'m': (1e3, 'mm'), 'rad': (180.0 / math.pi, 'deg'),
                        'N': (1.0, 'N'), '1': (1.0, '1')}[unit]
        row = result['metrics'][key]
        cells = ['%10s' % '-' if row[s] is None else '%10.3f' % (row[s] * scale)
                 for s in ('min', 'median', 'p90', 'max')]
        lines.append('  %-46s %s' % ('%s [%s]' % (description, shown), ' '.join(cells)))
    return '\n'.join(lines)
