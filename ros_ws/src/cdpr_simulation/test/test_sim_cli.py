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
"""Tests of ``cdpr sim`` and ``cdpr report`` through the ``cdpr`` entry point."""

import json
import pathlib
import re

from cdpr_kinematics.testing import cdpr_command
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


def test_sim_goal_then_report_agree(tmp_path, capsys, short_config):
    out = tmp_path / 'goal'
    status = main(['sim', 'goal', '30', '-20', '120', '3', '92', '--mm', '--deg',
                   '--duration', '0.5', '--out', str(out), '--json', '--no-plots',
                   '--sim-config', short_config])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    summary = json.loads(captured.out)
    assert summary['overruns'] == 0
    assert 0.0 < summary['max_cable_length_error_m'] < 1.26e-3
    assert summary['tension_source'] == 'ground truth'
    assert (out / 'run.mcap').is_file() and (out / 'summary.json').is_file()
    assert 'recording' in captured.err           # where things are: on stderr with --json
    status = main(['report', str(out / 'run.mcap'), '--json', '--out', str(tmp_path / 'r')])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    again = json.loads(captured.out)
    assert again['max_cable_length_error_m'] == pytest.approx(
        summary['max_cable_length_error_m'], rel=1e-9)
    assert len(again['figures']) == 4
    # A rosbag2 folder holding the MCAP works too.
    assert main(['report', str(out), '--no-plots']) == 0
    assert 'max cable-length error' in capsys.readouterr().out


def test_rejected_goal_exits_nonzero_without_motion(tmp_path, capsys, short_config):
    out = tmp_path / 'rejected'
    status = main(['sim', 'goal', '0', '0', '0.5', '0', '1.57', '--out', str(out),
                   '--sim-config', short_config])
    captured = capsys.readouterr()
    assert status == 1
    assert 'goal rejected (OUTSIDE_WORKSPACE)' in captured.err
    assert not (out / 'run.mcap').exists()


def test_bad_arguments_give_one_line_errors(tmp_path, capsys, short_config):
    assert main(['sim', 'circle', '--duration', '-1', '--out', str(tmp_path)]) == 2
    assert '--duration' in capsys.readouterr().err
    assert main(['sim', 'circle', '--mismatch', 'huge', '--out', str(tmp_path)]) == 2
    assert 'unknown mismatch preset' in capsys.readouterr().err
    assert main(['report', str(tmp_path / 'missing.mcap')]) == 2
    assert 'no such file' in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(['sim'])                                # a motion is required


CAN_YAML = (pathlib.Path(__file__).resolve().parents[2] / 'cdpr_hw_can' / 'cdpr_hw_can'
            / 'config' / 'can.yaml')


@pytest.mark.parametrize('option', ['--sim-config', '--params'])
def test_a_file_of_the_wrong_kind_exits_with_a_clear_error_and_no_simulation(
        tmp_path, capsys, option):
    out = tmp_path / 'goal'
    status = main(['sim', 'goal', '30', '-20', '120', '3', '92', '--mm', '--deg',
                   '--duration', '0.5', '--out', str(out), '--no-plots', option, str(CAN_YAML)])
    captured = capsys.readouterr()
    assert status == 2
    kind = 'simulation configuration' if option == '--sim-config' else 'robot parameter file'
    assert '%s is not a %s' % (CAN_YAML, kind) in captured.err
    assert 'it looks like a CAN configuration' in captured.err
    assert 'Traceback' not in captured.err
    assert not out.exists()                         # nothing simulated, nothing recorded


@pytest.mark.parametrize('text, match', [
    ('/**:\n  ros__parameters:\n    offline:\n      settle_time:\n',
     'offline.settle_time is null'),
    ('/**:\n  ros__parameters:\n    offline:\n      mismatch_seed: 1.5\n',
     'offline: mismatch_seed must be an integer'),
    ('/**:\n  ros__parameters:\n    offline: 5\n', "'offline' must be a section"),
    ('/**:\n  ros__parameters:\n    mismatch:\n      default:\n        mass_error: [0.1]\n',
     'mass_error must be a number'),
    ('/**:\n  ros__parameters:\n    plant:\n      imu_bias: 0.0\n    can: {}\n',
     "unknown top-level parameter.*'can'"),
])
def test_bad_simulation_files_exit_with_an_error_naming_the_file_and_key(
        tmp_path, capsys, text, match):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    out = tmp_path / 'circle'
    assert main(['sim', 'circle', '--out', str(out), '--sim-config', str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and re.search(match, err), err
    assert not out.exists()


def test_sim_excite_refuses_bad_arguments_before_any_motion(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(['sim', 'excite', '--poses', '5'])
    assert exit_info.value.code == 2
    assert 'outside [20, 500]' in capsys.readouterr().err
    out = tmp_path / 'excite'
    assert main(['sim', 'excite', '--dwell', '0.05', '--out', str(out)]) == 2
    err = capsys.readouterr().err
    assert 'dwell' in err and 'nothing moved' in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_sim_excite_plans_the_default_dwell_poses(tmp_path, capsys, monkeypatch):
    """Without --poses, the excitation has excitation.DEFAULT_POSES (120) dwell poses."""
    from cdpr_planning import excitation
    asked = {}

    def plan(params, n_poses, dwell, seed):
        asked.update(n_poses=n_poses, dwell=dwell, seed=seed)
        raise excitation.ExcitationError('stop before any motion')

    monkeypatch.setattr(excitation, 'plan_excitation', plan)
    out = tmp_path / 'excite'
    assert main(['sim', 'excite', '--out', str(out)]) == 2
    assert 'stop before any motion' in capsys.readouterr().err
    assert asked == {'n_poses': excitation.DEFAULT_POSES, 'dwell': 0.8, 'seed': 0}
    assert excitation.DEFAULT_POSES == 120
    assert main(['sim', 'excite', '--poses', '60', '--out', str(out)]) == 2
    assert asked['n_poses'] == 60
    assert not out.exists()
