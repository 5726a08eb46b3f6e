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
``cdpr calibrate``: recordings in, a calibrated robot parameter file out.

The fast tests write a small MCAP of dwells whose lengths come from the
calibration model with a known truth (the CLI's reading, dwell detection,
identification, file, JSON, figures and errors). The end-to-end test on a
simulated excitation through the whole offline stack takes minutes (the run and
the MCAP writing): it runs with ``CDPR_CALIBRATION_E2E=1``.
"""

import json
import math
import os

from cdpr_bringup.cli import main
from cdpr_common import names
from cdpr_kinematics import calibration as cal, geometry
from cdpr_kinematics.params import default_robot_params, load_robot_params
from cdpr_planning import excitation
from cdpr_recording import _message_dicts as md
from cdpr_recording.calibrate_cli import TRUTH_METADATA
from cdpr_recording.mcap_recording import McapRecorder
import numpy as np
import pytest

RATE = 1000.0


def _write_dwells(path, params, poses, truth, rng, tensions):
    """Write dwells (0.4 s) joined by 0.2 s moves as ControlSamples + IMU + truth."""
    lengths = cal.model_lengths(poses, truth, params, tensions, (1 / 5e4, 1 / 5e4))
    rows_l, rows_v, rows_f = [], [], []
    previous = lengths[0]
    for k in range(len(poses)):
        move = np.linspace(0.0, 1.0, 200, endpoint=False)[:, None]
        rows_l.append(previous + move * (lengths[k] - previous))
        rows_v.append(np.full((200, 8), 0.05))
        rows_f.append(np.tile(tensions[k], (200, 1)))
        rows_l.append(np.tile(lengths[k], (400, 1)) + rng.normal(0.0, 5e-6, (400, 8)))
        rows_v.append(np.zeros((400, 8)))
        rows_f.append(np.tile(tensions[k], (400, 1)))
        previous = lengths[k]
    position = np.concatenate(rows_l)
    velocity = np.concatenate(rows_v)
    torque = -np.concatenate(rows_f) * params.r_w
    t = np.arange(len(position)) / RATE
    yaw = geometry.end_effector_angle(poses[:, 3], poses[:, 4], params) + 0.01
    with McapRecorder(path, check='first') as recorder:
        recorder.add_topic('/' + names.TOPIC_CONTROL_SAMPLES, 'cdpr_msgs/msg/ControlSamples')
        recorder.add_topic('/' + names.TOPIC_IMU, 'sensor_msgs/msg/Imu')
        if truth is not None:
            recorder.add_metadata(TRUTH_METADATA, {
                'preset': 'synthetic',
                'model_base_anchor_offsets': json.dumps(truth[:24].reshape(8, 3).tolist()),
                'model_platform_anchor_offsets': json.dumps(truth[24:48].reshape(8, 3).tolist()),
                'model_length_offsets': json.dumps(truth[48:].tolist())})
        for k in range(0, len(t), 10):
            stamp = int(round(t[k] * 1e9)) + 1
            rows = slice(k, k + 10)
            recorder.write('/' + names.TOPIC_CONTROL_SAMPLES, md.control_samples_dict(
                stamp, k, 1.0 / RATE, t[rows] - t[k], np.zeros(10), position[rows],
                velocity[rows], torque[rows], torque[rows], position[rows], np.zeros(10),
                np.zeros(10)), stamp)
        for k, angle in enumerate(yaw):
            half = 0.5 * float(angle)
            for offset in np.arange(0.25, 0.6, 0.01):           # during the dwell
                stamp = int(round((0.6 * k + offset) * 1e9))
                recorder.write('/' + names.TOPIC_IMU, md.imu_dict(
                    stamp, [0.0, 0.0, math.sin(half), math.cos(half)], 0.0, 1e-6), stamp)


@pytest.fixture(scope='module')
def synthetic_bag(tmp_path_factory):
    params = default_robot_params()
    rng = np.random.default_rng(5)
    poses = excitation.excitation_poses(params, 40, n_candidates=1500)
    gauges = cal.gauge_basis(params)
    truth = rng.uniform(-0.001, 0.001, cal.N_PARAMETERS)
    truth -= gauges @ (gauges.T @ truth)
    tensions = rng.uniform(8.0, 30.0, (len(poses), 8))
    path = tmp_path_factory.mktemp('calibrate') / 'dwells.mcap'
    _write_dwells(path, params, poses, truth, rng, tensions)
    return path, truth, poses


def test_calibrate_writes_a_robot_parameter_file(synthetic_bag, tmp_path, capsys):
    path, truth, poses = synthetic_bag
    out = tmp_path / 'robot_calibrated.yaml'
    status = main(['calibrate', str(path), '--out', str(out), '--json',
                   '--plots', str(tmp_path / 'plots')])
    summary = json.loads(capsys.readouterr().out)
    assert status == 0
    assert summary['samples'] == len(poses)
    assert summary['converged']
    assert 20 <= summary['identifiable'] <= 42
    # The identifiable part of the truth within a few um (5 um length noise).
    assert summary['max_error_projected'] < 2e-5
    assert np.all(np.array(summary['residual_rms_after'])
                  < np.array(summary['residual_rms_before']))
    # The IMU offset is the 0.01 rad bias (the truth has no sub-platform rotation gauge).
    assert abs(summary['imu_yaw_offset'] - 0.01) < 2e-3
    calibrated = load_robot_params(out)
    np.testing.assert_allclose(calibrated.length_offsets, summary['length_offsets'])
    np.testing.assert_allclose(np.asarray(calibrated.base_anchor_offsets),
                               summary['base_anchor_offsets'])
    assert calibrated.L_A1 == default_robot_params().L_A1
    assert (tmp_path / 'plots' / 'calibration_residuals.png').stat().st_size > 0
    assert (tmp_path / 'plots' / 'calibration_truth.png').stat().st_size > 0


def test_calibrate_text_report(synthetic_bag, tmp_path, capsys):
    path, _, _ = synthetic_bag
    assert main(['calibrate', str(path), '--out', str(tmp_path / 'r.yaml')]) == 0
    text = capsys.readouterr().out
    for needle in ('singular values', 'identifiable:', 'condition', 'residual RMS per cable',
                   'identified - true', 'max of its identifiable part:',
                   'written estimate:       maximum a posteriori, prior std 2.00 mm'):
        assert needle in text
    assert main(['calibrate', str(path), '--out', str(tmp_path / 'p.yaml'), '--projection']) == 0
    assert 'written estimate:       projection' in capsys.readouterr().out
    # One estimate at a time.
    with pytest.raises(SystemExit):
        main(['calibrate', str(path), '--out', str(tmp_path / 'x.yaml'), '--projection',
              '--all-seen'])
    assert 'not allowed with' in capsys.readouterr().err


def test_bad_bags_exit_2(tmp_path, capsys):
    empty = tmp_path / 'empty.mcap'
    empty.write_bytes(b'')
    assert main(['calibrate', str(empty), '--out', str(tmp_path / 'x.yaml')]) == 2
    error = capsys.readouterr().err
    assert error.startswith('cdpr calibrate: error:') and error.count('\n') == 1
    assert main(['calibrate', str(tmp_path / 'missing.mcap'), '--out',
                 str(tmp_path / 'x.yaml')]) == 2
    assert 'no such file' in capsys.readouterr().err
    no_samples = tmp_path / 'imu_only.mcap'
    with McapRecorder(no_samples, check='first') as recorder:
        recorder.add_topic('/' + names.TOPIC_IMU, 'sensor_msgs/msg/Imu')
    assert main(['calibrate', str(no_samples), '--out', str(tmp_path / 'x.yaml')]) == 2
    assert 'nothing to calibrate from' in capsys.readouterr().err
    assert not (tmp_path / 'x.yaml').exists()


def test_too_few_dwells_exit_2(tmp_path, capsys):
    params = default_robot_params()
    rng = np.random.default_rng(6)
    poses = excitation.excitation_poses(params, 12, n_candidates=600)[:5]
    path = tmp_path / 'short.mcap'
    _write_dwells(path, params, poses, np.zeros(56), rng, np.full((5, 8), 10.0))
    assert main(['calibrate', str(path), '--out', str(tmp_path / 'x.yaml')]) == 2
    assert 'quasi-static dwells' in capsys.readouterr().err


@pytest.mark.skipif(not os.environ.get('CDPR_CALIBRATION_E2E'),
                    reason='minutes: set CDPR_CALIBRATION_E2E=1')
def test_end_to_end_simulated_excitation(tmp_path, capsys):
    from cdpr_simulation import offline_stack
    params = load_robot_params()
    trajectory = excitation.plan_excitation(params, n_poses=40, dwell=0.6)
    run = offline_stack.run_offline(trajectory, params, mismatch='geometry-3mm', seed=3,
                                    mismatch_seed=3)
    bag = tmp_path / 'excite.mcap'
    offline_stack.write_recording(run, bag)
    out = tmp_path / 'robot_calibrated.yaml'
    assert main(['calibrate', str(bag), '--out', str(out), '--json']) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary['max_error_projected'] < 2e-4
    assert load_robot_params(out).length_offsets.shape == (8,)
