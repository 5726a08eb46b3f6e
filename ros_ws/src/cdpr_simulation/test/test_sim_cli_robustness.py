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
"""``cdpr sim circle --seeds``, the recorded truth and ``cdpr report --compare``."""

import json

from cdpr_kinematics.geometry import wrap_angle
from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.testing import cdpr_command
from cdpr_recording.recording_reader import load_recording
from cdpr_recording.report_metrics import true_errors
from cdpr_simulation import robustness
from cdpr_simulation.offline_stack import plan_circle, run_offline
from cdpr_simulation.simulation_config import load_simulation_config
from cdpr_simulation.simulation_truth import truth_from_metadata, TRUTH_METADATA
from mcap.reader import make_reader
import numpy as np
import pytest


main = cdpr_command('cdpr_simulation.sim_cli', 'cdpr_recording.report_cli')


SHORT = """/**:
  ros__parameters:
    offline:
      settle_time: 0.1
      final_hold_time: 0.1
"""


@pytest.fixture
def short_config(tmp_path):
    path = tmp_path / 'simulation.yaml'
    path.write_text(SHORT)
    return str(path)


def test_robustness_table_over_seeds_reports_slack_honestly(capsys, short_config):
    status = main(['sim', 'circle', '--duration', '2.0', '--mismatch', 'geometry-3mm',
                   '--seeds', '2', '--seed', '4', '--json', '--sim-config', short_config])
    captured = capsys.readouterr()
    result = json.loads(captured.out)
    assert result['runs'] == 2 and result['seeds'] == [4, 5]
    assert {m['mismatch_seed'] for m in result['per_run']} == {4, 5}
    ok = result['fraction_ok']
    assert status == (0 if ok == 1.0 else 1)
    for key, _, _ in robustness.METRICS:
        row = result['metrics'][key]
        assert row['min'] <= row['median'] <= row['p90'] <= row['max'], key
    for run in result['per_run']:
        assert run['slack'] == (run['min_physical_tension_n'] <= 0.0)
        # The range and null-space parts are a split of the error (|e| <= |Pe| + |(I-P)e|).
        assert run['max_cable_length_error_m'] <= run['max_cable_length_error_range_m'] \
            + run['max_cable_length_error_null_m'] + 1e-12
    # 3 mm of geometric error: the inconsistent part of the lengths is not small.
    assert result['metrics']['max_cable_length_error_null_m']['max'] > 2e-4


def test_range_projection_is_the_orthogonal_projection_onto_the_range_of_j():
    rng = np.random.default_rng(0)
    jac = rng.normal(size=(3, 8, 5))
    error = rng.normal(size=(3, 8))
    projected = robustness._range_projection(jac, error)
    for k in range(3):
        p = jac[k] @ np.linalg.pinv(jac[k])
        np.testing.assert_allclose(projected[k], p @ error[k], atol=1e-12)


def test_truth_is_in_the_recording_and_a_calibrated_model_does_not_change_it(
        tmp_path, short_config):
    params = load_robot_params()
    sim_config = load_simulation_config(short_config)
    trajectory = plan_circle(params, 2.0)
    run = run_offline(trajectory, params, mismatch='geometry-1mm', sim_config=sim_config,
                      mismatch_seed=3)
    # Another controller model (a stand-in for a calibrated file): the plant and its
    # truth come from nominal_params, so they do not change.
    other = params.replace(L_B1=params.L_B1 + 1e-3)
    moved = run_offline(trajectory, other, mismatch='geometry-1mm', sim_config=sim_config,
                        mismatch_seed=3, nominal_params=params)
    assert moved.truth == run.truth
    status = main(['sim', 'circle', '--duration', '2.0', '--mismatch', 'geometry-1mm',
                   '--mismatch-seed', '3', '--no-plots', '--json', '--out', str(tmp_path / 'a'),
                   '--sim-config', short_config])
    assert status in (0, 1)
    with open(tmp_path / 'a' / 'run.mcap', 'rb') as stream:
        records = {m.name: m.metadata for m in make_reader(stream).iter_metadata()}
    truth = truth_from_metadata(records[TRUTH_METADATA])
    assert truth['preset'] == 'geometry-1mm' and truth['seed'] == 3
    np.testing.assert_allclose(truth['model_length_offsets'], run.truth['model_length_offsets'],
                               rtol=0, atol=1e-15)
    summary = json.loads((tmp_path / 'a' / 'summary.json').read_text())
    assert summary['truth']['model_base_anchor_offsets'] == run.truth[
        'model_base_anchor_offsets']
    # The recorded true pose is the plant's (against the desired pose: the true error).
    rec = load_recording(tmp_path / 'a' / 'run.mcap')
    t, position, phi = true_errors(rec)
    assert len(t) > 50 and np.max(np.linalg.norm(position, axis=1)) > 1e-4
    # The IMU error (measured - desired) is the true angle error plus bias and noise.
    t0 = rec.trajectory_start
    common, i_true, i_imu = np.intersect1d(np.round(t + t0, 6), np.round(rec.ee_t, 6),
                                           return_indices=True)
    assert len(common) > 20
    offset = wrap_angle(rec.ee_error[i_imu] - phi[i_true])
    noise = load_simulation_config(short_config).plant.imu_noise_std
    bias = load_simulation_config(short_config).plant.imu_bias
    assert np.all(np.abs(offset - bias) < 6 * noise + 1e-9)


def test_report_compare_draws_the_true_errors_of_two_runs(tmp_path, capsys, short_config):
    for name, preset in (('a', 'none'), ('b', 'geometry-1mm')):
        main(['sim', 'circle', '--duration', '2.0', '--mismatch', preset, '--no-plots',
              '--out', str(tmp_path / name), '--sim-config', short_config])
    capsys.readouterr()
    status = main(['report', str(tmp_path / 'a' / 'run.mcap'), '--compare',
                   str(tmp_path / 'b'), '--labels', 'none,geometry-1mm', '--no-plots',
                   '--json', '--out', str(tmp_path / 'r')])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    summary = json.loads(captured.out)
    rows = {row['label']: row for row in summary['comparison']}
    assert rows['geometry-1mm']['position_error_max_m'] > rows['none'][
        'position_error_max_m']
    assert (tmp_path / 'r' / 'fig_compare_true_error.png').stat().st_size > 10000
    assert main(['report', str(tmp_path / 'a'), '--compare', str(tmp_path / 'b'), '--labels',
                 'x', '--no-plots']) == 2
    assert '--labels' in capsys.readouterr().err
