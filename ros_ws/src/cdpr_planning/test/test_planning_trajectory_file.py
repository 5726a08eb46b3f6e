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
"""Tests of trajectories read from CSV and YAML files."""

from cdpr_planning.limits import MotionLimits
from cdpr_planning.trajectory_file import (load_trajectory_file, read_trajectory_samples,
                                           TrajectoryFileError)
import numpy as np
import pytest
import yaml


def _samples(n=9, duration=4.0, seed=5):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, duration, n)
    q = np.column_stack([
        0.05 * np.sin(t), 0.05 * np.cos(t) - 0.05, 0.1 + 0.01 * t,
        rng.uniform(-0.05, 0.05, n), 1.5 + 0.05 * np.sin(t)])
    return t, q


def _write_csv(path, t, q, header='t [s],x [mm],y [mm],z [mm],psi [deg],theta [deg]'):
    data = np.column_stack([t, q[:, :3] * 1e3, np.degrees(q[:, 3:])])
    with open(path, 'w') as handle:
        handle.write('# experiment 1\n' + header + '\n')
        for row in data:
            handle.write(','.join(repr(float(v)) for v in row) + '\n')


def test_csv_with_units_round_trips_and_interpolates_through_samples(tmp_path):
    t, q = _samples()
    path = tmp_path / 'wave.csv'
    _write_csv(path, t + 10.0, q)         # times shifted: the file may start at any time
    t_read, q_read = read_trajectory_samples(path)
    np.testing.assert_allclose(t_read, t, atol=1e-12)
    np.testing.assert_allclose(q_read, q, rtol=1e-12, atol=1e-15)
    traj = load_trajectory_file(path)
    assert traj.name == 'wave' and traj.duration == pytest.approx(4.0)
    q_at, qd_at, _ = traj.evaluate(t)
    np.testing.assert_allclose(q_at, q, atol=1e-12)
    np.testing.assert_allclose(qd_at[[0, -1]], 0.0, atol=1e-12)   # clamped ends


def test_csv_columns_in_any_order_and_si_default(tmp_path):
    t, q = _samples()
    path = tmp_path / 'order.csv'
    with open(path, 'w') as handle:
        handle.write('theta,psi,z,y,x,t\n')
        for k in range(t.size):
            row = (q[k, 4], q[k, 3], q[k, 2], q[k, 1], q[k, 0], t[k])
            handle.write(','.join(repr(float(v)) for v in row) + '\n')
    t_read, q_read = read_trajectory_samples(path)
    np.testing.assert_allclose(q_read, q)
    np.testing.assert_allclose(t_read, t)


def test_yaml_rows_and_columns_agree(tmp_path):
    t, q = _samples()
    rows = tmp_path / 'rows.yaml'
    cols = tmp_path / 'cols.yml'
    rows.write_text(yaml.safe_dump({
        'units': {'length': 'mm', 'angle': 'deg'},
        'points': np.column_stack([t, q[:, :3] * 1e3, np.degrees(q[:, 3:])]).tolist()}))
    cols.write_text(yaml.safe_dump({'t': t.tolist(), 'x': q[:, 0].tolist(),
                                    'y': q[:, 1].tolist(), 'z': q[:, 2].tolist(),
                                    'psi': q[:, 3].tolist(), 'theta': q[:, 4].tolist()}))
    a = load_trajectory_file(rows).evaluate(np.linspace(0, 4, 50))[0]
    b = load_trajectory_file(cols).evaluate(np.linspace(0, 4, 50))[0]
    np.testing.assert_allclose(a, b, atol=1e-12)


@pytest.mark.parametrize('mutate, match', [
    (lambda t, q: (t[[0, 2, 1, 3, 4, 5, 6, 7, 8]], q), 'increase'),
    (lambda t, q: (t, np.where(np.arange(9)[:, None] == 4, np.nan, q)), 'not finite'),
    (lambda t, q: (t[:1], q[:1]), 'samples'),
])
def test_bad_samples_are_rejected(tmp_path, mutate, match):
    t, q = mutate(*_samples())
    path = tmp_path / 'bad.csv'
    _write_csv(path, t, q)
    with pytest.raises(TrajectoryFileError, match=match):
        load_trajectory_file(path)


def test_malformed_files_are_rejected(tmp_path):
    t, q = _samples()
    cases = {
        'units.csv': 't [s],x [in],y,z,psi,theta',
        'missing.csv': 't,x,y,z,psi',
        'header.csv': 't,x,y,z,psi,theta,extra!',
    }
    for name, header in cases.items():
        path = tmp_path / name
        _write_csv(path, t, q[:, :5] if 'missing' not in name else q[:, :5], header=header)
        with pytest.raises(TrajectoryFileError):
            load_trajectory_file(path)
    text = tmp_path / 'text.csv'
    text.write_text('t,x,y,z,psi,theta\n0,0,0,0,0,one\n')
    with pytest.raises(TrajectoryFileError, match='not numeric'):
        load_trajectory_file(text)
    with pytest.raises(TrajectoryFileError, match='unknown trajectory file type'):
        load_trajectory_file(tmp_path / 'traj.txt')
    broken = tmp_path / 'broken.yaml'
    broken.write_text('points: [[0, 1, 2]]\n')
    with pytest.raises(TrajectoryFileError, match='rows of 6'):
        load_trajectory_file(broken)


def test_too_fast_file_is_rejected_against_limits(tmp_path):
    t = np.array([0.0, 0.5, 1.0])
    q = np.array([[0.0, 0.0, 0.1, 0.0, 1.5], [0.3, 0.0, 0.1, 0.0, 1.5],
                  [0.6, 0.0, 0.1, 0.0, 1.5]])     # about 1 m/s: above 0.5 m/s
    path = tmp_path / 'fast.csv'
    _write_csv(path, t, q)
    with pytest.raises(TrajectoryFileError, match='linear velocity'):
        load_trajectory_file(path)
    slow = MotionLimits(linear_velocity=5.0, linear_acceleration=50.0)
    assert load_trajectory_file(path, slow).duration == pytest.approx(1.0)
