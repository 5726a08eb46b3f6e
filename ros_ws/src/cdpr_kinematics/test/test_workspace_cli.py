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
"""The ``cdpr workspace`` subcommand: JSON results, pictures and meshes, clear errors."""

import json

from cdpr_bringup.cli import main
from cdpr_kinematics.workspace import read_ply, read_stl
from cdpr_kinematics.workspace.mesh_geometry import mesh_volume
import numpy as np
import pytest


def test_json_gives_volume_fraction_and_time_per_scenario(capsys):
    code = main(['workspace', '--scenario', '1', '4', '--directions', '42', '--accuracy',
                 '0.004', '--json'])
    assert code == 0
    report = json.loads(capsys.readouterr().out)
    rows = {row['name']: row for row in report['scenarios']}
    assert list(rows) == ['scenario_1', 'scenario_4']
    for row in rows.values():
        assert row['volume_m3'] > 0.0 and row['time_s'] > 0.0
        assert row['fraction_of_base'] == pytest.approx(row['volume_m3'] / 1.152)
    assert rows['scenario_4']['volume_m3'] < rows['scenario_1']['volume_m3']
    assert rows['scenario_4']['reduction_vs_first_percent'] > 0.0
    assert report['directions'] == 42 and report['collisions'] is True


def test_plot_writes_pictures_and_meshes(tmp_path, capsys):
    code = main(['workspace', '--scenario', '2', '--directions', '42', '--accuracy', '0.005',
                 '--plot', str(tmp_path), '--slices', '-0.2', '0.1', '--slice-spacing',
                 '0.05', '--no-collisions'])
    assert code == 0
    out = capsys.readouterr().out
    assert 'scenario_2' in out and 'wrote' in out
    for name in ('hulls.png', 'hull_scenario_2.png', 'slices_scenario_2.png'):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b'\x89PNG\r\n\x1a\n' and len(data) > 10000
    vertices, faces = read_ply(tmp_path / 'hull_scenario_2.ply')
    triangles, _ = read_stl(tmp_path / 'hull_scenario_2.stl')
    np.testing.assert_allclose(triangles, vertices[faces], atol=1e-6)
    volume = [line for line in out.splitlines() if line.startswith('scenario_2')][0].split()[1]
    assert mesh_volume(vertices, faces) == pytest.approx(float(volume), abs=1e-5)


def test_custom_box_and_bad_input_give_clear_errors(capsys):
    assert main(['workspace', '--box', '0', '0', '0', '0', '0', '0.5', '0.5', '0.5', '0', '0',
                 '--directions', '12', '--accuracy', '0.01', '--no-collisions', '--json']) == 0
    assert json.loads(capsys.readouterr().out)['scenarios'][0]['name'] == 'custom'
    cases = [
        (['--box', '1', '0', '0', '0', '0', '0', '0', '0', '0', '0'], 'exceeds its upper'),
        (['--scenario', '7'], 'unknown scenario'),
        (['--f-min', '60', '--f-max', '50'], 'f_min'),
        (['--centre', '0', '0', '0.6'], 'outside the base'),
        (['--directions', '100'], 'icosphere'),
        (['--f-max', '1', '2'], '1 or 8 values'),
    ]
    for extra, message in cases:
        assert main(['workspace', '--directions', '12'] + extra) == 2
        error = capsys.readouterr().err
        assert 'cdpr workspace: error:' in error and message in error


@pytest.mark.parametrize('extra, option', [
    (['--grid', '0'], '--grid'),                   # was silently ignored
    (['--grid', '-0.01'], '--grid'),
    (['--accuracy', 'nan'], '--accuracy'),
    (['--directions', '0'], '--directions'),
    (['--directions', '12.0'], '--directions'),
    (['--slice-spacing', '0'], '--slice-spacing'),
    (['--theta', 'inf'], '--theta'),
])
def test_bad_numbers_are_refused_naming_the_option(capsys, extra, option):
    with pytest.raises(SystemExit) as exc:
        main(['workspace', '--directions', '12'] + extra)
    assert exc.value.code == 2
    assert 'argument %s:' % option in capsys.readouterr().err


def test_negative_exponent_numbers_are_values(capsys):
    assert main(['workspace', '--box', '-1e-1', '0', '0', '0', '0', '0', '0', '0', '0', '0',
                 '--directions', '12', '--accuracy', '0.01', '--no-collisions', '--json']) == 0
    assert json.loads(capsys.readouterr().out)['scenarios'][0]['box']
