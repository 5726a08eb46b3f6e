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
"""Tests of the report: metrics of synthetic recordings with known errors, figures."""

import math
import types

from cdpr_common import names
from cdpr_kinematics import drive_train, geometry, inverse_kinematics
from cdpr_kinematics.geometry import wrap_angle
from cdpr_kinematics.params import default_robot_params
from cdpr_recording import _message_dicts as md, report
from cdpr_recording.mcap_recording import McapRecorder
from cdpr_simulation.sim_imu import quaternion_from_yaw
import numpy as np
import pytest

RATE = 1000.0


def _synthetic(rng, params, duration=0.6, namespace=''):
    """Describe a known motion: poses, lengths, a constant length error (dict)."""
    n = int(duration * RATE) + 1
    t_traj = np.arange(n) / RATE
    s = t_traj / duration
    q = np.stack([0.1 * s, 0.05 * s, 0.1 + 0.0 * s, 0.1 * s, 1.5 + 0.2 * s], axis=-1)
    lengths = inverse_kinematics.cable_lengths(q, params)
    start = 2.0                                     # trajectory header.stamp [s]
    offset = rng.uniform(-1e-3, 1e-3, 8)            # known constant length errors [m]
    phi = geometry.end_effector_angle(q[:, 3], q[:, 4], params)
    return {'n': n, 't': start + t_traj, 'q': q, 'lengths': lengths, 'start': start,
            'offset': offset, 'phi': phi, 'namespace': namespace, 'duration': duration}


def _write(truth, path, params, rng, tensions=True):
    ns = truth['namespace']
    topics = {name: ns + '/' + name.lstrip('/') for name in md.TOPIC_TYPES}
    tensions_true = rng.uniform(2.0, 20.0, (truth['n'], 8))
    velocity = np.gradient(truth['lengths'], axis=0) * RATE
    acceleration = np.gradient(velocity, axis=0) * RATE
    torques = drive_train.motor_torques(velocity, acceleration, tensions_true, params)
    position_error = np.array([3e-4, -4e-4, 1.2e-3])
    with McapRecorder(path) as recorder:
        for name, type_name in md.TOPIC_TYPES.items():
            if name == names.TOPIC_CABLE_TENSIONS and not tensions:
                continue
            recorder.add_topic(topics[name], type_name)
        trajectory = types.SimpleNamespace(
            t=truth['t'] - truth['start'], lengths=truth['lengths'], velocities=velocity,
            accelerations=acceleration, tensions=tensions_true)
        start_ns = int(round(truth['start'] * 1e9))
        recorder.write(topics[names.TOPIC_CABLE_TRAJECTORY],
                       md.joint_trajectory_dict(start_ns, trajectory), start_ns)
        for k in range(truth['n']):
            stamp = int(round(truth['t'][k] * 1e9))
            recorder.write(topics[names.TOPIC_JOINT_STATES], md.joint_state_dict(
                stamp, truth['lengths'][k] + truth['offset'], velocity[k], torques[k]), stamp)
            recorder.write(topics[names.TOPIC_DESIRED_POSE],
                           md.pose_stamped_dict(stamp, truth['q'][k], truth['phi'][k]), stamp)
            if k % 4 == 0:
                measured = truth['q'][k].copy()
                measured[:3] += position_error
                recorder.write(topics[names.TOPIC_POSE],
                               md.pose_stamped_dict(stamp, measured, 0.0, 1e-7), stamp)
                yaw = float(wrap_angle(truth['phi'][k] + math.radians(0.5)
                                       + math.radians(1.0) * math.sin(10.0 * truth['t'][k])))
                recorder.write(topics[names.TOPIC_IMU],
                               md.imu_dict(stamp, quaternion_from_yaw(yaw), 0.0, 0.0), stamp)
                if tensions:
                    recorder.write(topics[names.TOPIC_CABLE_TENSIONS], md.cable_tensions_dict(
                        stamp, tensions_true[k], np.repeat(tensions_true[k], 2)[:12] / 2.0,
                        False), stamp)
        recorder.write(topics[names.TOPIC_DIAGNOSTICS], md.diagnostic_array_dict(
            int(truth['t'][-1] * 1e9), [(0, 'loop', '', 'x', {'overruns': 7})]),
            int(truth['t'][-1] * 1e9))
    return tensions_true, position_error


def test_summary_of_a_recording_with_known_errors(tmp_path):
    rng = np.random.default_rng(30)
    params = default_robot_params()
    truth = _synthetic(rng, params, namespace='/robot_a')     # namespaced topics
    tensions, position_error = _write(truth, tmp_path / 'bag.mcap', params, rng)
    rec = report.load_recording(tmp_path / 'bag.mcap')
    summary = report.summarize(rec, params)
    assert summary['duration_s'] == pytest.approx(truth['duration'])
    assert summary['max_cable_length_error_m'] == pytest.approx(np.max(np.abs(truth['offset'])),
                                                                abs=1e-12)
    distance = np.linalg.norm(position_error)
    assert summary['cartesian_error_mean_m'] == pytest.approx(distance, abs=1e-9)
    assert summary['cartesian_error_max_m'] == pytest.approx(distance, abs=1e-9)
    # IMU: 0.5 deg bias + 1 deg sine: the extremes within the sampled window.
    t = truth['t'][::4]
    expected = 0.5 + np.degrees(np.radians(1.0) * np.sin(10.0 * t))
    assert summary['rotation_error_min_deg'] == pytest.approx(np.min(expected), abs=1e-6)
    assert summary['rotation_error_max_deg'] == pytest.approx(np.max(expected), abs=1e-6)
    assert summary['rotation_error_mean_deg'] == pytest.approx(np.mean(expected), abs=1e-6)
    assert summary['tension_source'] == 'ground truth'
    assert summary['tension_min_n'] == pytest.approx(np.min(tensions[::4]))
    assert summary['overruns'] == 7


def test_tensions_are_estimated_from_torques_without_ground_truth(tmp_path):
    rng = np.random.default_rng(31)
    params = default_robot_params().replace(K_c=np.zeros(8))   # sign() is not invertible at 0
    truth = _synthetic(rng, params)
    tensions, _ = _write(truth, tmp_path / 'bag.mcap', params, rng, tensions=False)
    summary = report.summarize(report.load_recording(tmp_path / 'bag.mcap'), params)
    assert 'estimated' in summary['tension_source']
    # The torques were made from the tensions with Eq. (60); the estimate inverts it
    # (up to the finite-difference acceleration at the ends of the recording).
    assert summary['tension_min_n'] == pytest.approx(np.min(tensions), abs=0.05)
    assert summary['tension_max_n'] == pytest.approx(np.max(tensions), abs=0.05)


def test_figures_are_written(tmp_path):
    rng = np.random.default_rng(32)
    params = default_robot_params()
    truth = _synthetic(rng, params)
    _write(truth, tmp_path / 'bag.mcap', params, rng)
    files = report.plot_report(report.load_recording(tmp_path / 'bag.mcap'), tmp_path / 'fig',
                               params)
    assert [f.name for f in files] == list(report.FIGURE_NAMES)
    for path in files:
        data = path.read_bytes()
        assert data[:8] == b'\x89PNG\r\n\x1a\n' and len(data) > 20000


def test_yaw_from_quaternion():
    rng = np.random.default_rng(33)
    yaw = rng.uniform(-math.pi, math.pi, 50)
    q = quaternion_from_yaw(yaw)
    np.testing.assert_allclose(geometry.yaw_from_quaternion(*q.T), yaw, atol=1e-12)
    # A small roll does not change the yaw of a ZYX rotation: q = q_z(yaw) * q_x(roll).
    roll = 0.05
    w1, z1 = np.cos(yaw / 2), np.sin(yaw / 2)
    w2, x2 = np.cos(roll / 2), np.sin(roll / 2)
    x, y, z, w = w1 * x2, z1 * x2, z1 * w2, w1 * w2
    np.testing.assert_allclose(geometry.yaw_from_quaternion(x, y, z, w), yaw, atol=1e-12)


def test_recording_without_joint_states_is_rejected(tmp_path):
    path = tmp_path / 'empty.mcap'
    with McapRecorder(path) as recorder:
        recorder.add_topic('/cdpr/imu', 'sensor_msgs/msg/Imu')
        recorder.write('/cdpr/imu', md.imu_dict(1, [0.0, 0.0, 0.0, 1.0], 0.0, 0.0), 1)
    with pytest.raises(report.ReportError, match='joint_states'):
        report.load_recording(path)


def test_imu_message_without_an_orientation_is_an_error_naming_it(tmp_path):
    # A zero quaternion (an IMU that does not estimate orientation) has no yaw: the report
    # says which message instead of reading it as yaw 0.
    path = tmp_path / 'no_orientation.mcap'
    with McapRecorder(path) as recorder:
        recorder.add_topic('/cdpr/imu', 'sensor_msgs/msg/Imu')
        recorder.write('/cdpr/imu', md.imu_dict(1500000000, [0.0, 0.0, 0.0, 0.0], 0.0, 0.0),
                       1500000000)
    with pytest.raises(report.ReportError, match=r'/cdpr/imu message at t = 1\.500000 s.*norm'):
        report.load_recording(path)


@pytest.mark.parametrize('content', [
    b'',                                                   # empty: mcap EndOfFile
    bytes(np.random.default_rng(3).integers(0, 256, 512, dtype=np.uint8)),  # InvalidMagic
    b'/**:\n  ros__parameters:\n    robot: {}\n',          # a YAML file
    b'\x89MCAP0\r\n\x01\x02',                              # the magic, then truncated
])
def test_a_file_that_is_not_mcap_is_one_line_error_naming_it(tmp_path, capsys, content):
    from cdpr_bringup.cli import main
    from cdpr_recording.mcap_recording import McapRecordingError
    path = tmp_path / 'bad.mcap'
    path.write_bytes(content)
    with pytest.raises(McapRecordingError, match='bad.mcap'):
        report.load_recording(path)
    assert main(['report', str(path), '--no-plots']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'Traceback' not in err
    assert err.startswith('cdpr report: error: ') and str(path) in err
