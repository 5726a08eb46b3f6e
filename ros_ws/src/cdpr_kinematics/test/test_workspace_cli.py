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

from cdpr_kinematics.testing import cdpr_command
from cdpr_kinematics.workspace import read_ply, read_stl
from cdpr_kinematics.workspace.mesh_geometry import mesh_volume
import numpy as np
import pytest


main = cdpr_command('cdpr_kinematics.workspace_cli')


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


def test_presets_use_the_paper_clearance_and_cable_diameter_the_robots(capsys):
    base = ['workspace', '--scenario', '1', '--directions', '42', '--accuracy', '0.004',
            '--json']
    assert main(base) == 0
    paper = json.loads(capsys.readouterr().out)
    assert main(base + ['--cable-diameter']) == 0
    cables = json.loads(capsys.readouterr().out)
    assert paper['clearance_m'] == 0.0 and cables['clearance_m'] == 0.002
    # 2 mm cables touch near the centre where centre lines do not: a smaller volume.
    assert cables['scenarios'][0]['volume_m3'] < 0.95 * paper['scenarios'][0]['volume_m3']


def test_rotation_map_writes_heat_map_and_json(tmp_path, capsys):
    code = main(['workspace', '--rotation-map', '--z', '0.05', '--scenario', '4',
                 '--spacing', '0.1', '--theta-cells', '32', '--plot', str(tmp_path), '--json'])
    assert code == 0
    report = json.loads(capsys.readouterr().out)
    (row,) = report['scenarios']
    assert row['name'] == 'scenario_4' and report['z_m'] == 0.05
    spans = np.array(row['phi_range_deg'], dtype=float)
    assert spans.shape == (len(row['x_m']), len(row['y_m']))
    assert np.nanmax(spans) > 360.0 and np.isnan(spans).any()
    assert 0.0 < row['full_turn_area_m2'] < row['feasible_area_m2']
    for point in row['points']:
        for (t0, t1), (p0, p1) in zip(point['theta_rad'], point['phi_rad']):
            assert p1 - p0 == pytest.approx(3.75 * (t1 - t0))
    data = (tmp_path / 'rotation_map_scenario_4.png').read_bytes()
    assert data[:8] == b'\x89PNG\r\n\x1a\n' and len(data) > 10000
    saved = json.loads((tmp_path / 'rotation_map_scenario_4.json').read_text())
    assert saved['phi_range_deg'] == row['phi_range_deg']


def test_full_turn_volume_sums_the_areas_of_the_heights(capsys):
    code = main(['workspace', '--rotation-map', '--full-turn-volume', '--z-step', '0.2',
                 '--scenario', '1', '--spacing', '0.1', '--theta-cells', '32', '--json'])
    assert code == 0
    full = json.loads(capsys.readouterr().out)['scenarios'][0]['full_turn']
    assert len(full['z_m']) == 4
    assert full['volume_m3'] == pytest.approx(sum(full['area_m2']) * 0.2)
    assert 0.0 < full['volume_m3'] < 1.152
