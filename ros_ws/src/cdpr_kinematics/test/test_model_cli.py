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
"""Tests of the ``cdpr model``, ``cdpr ik`` and ``cdpr fk`` subcommands."""

import argparse
import json
import math

from cdpr_kinematics import model_cli
from cdpr_kinematics.forward_kinematics import NoRealSolutionError
from cdpr_kinematics.geometry import JOINT_NAMES
from cdpr_kinematics.inverse_kinematics import cable_lengths
from cdpr_kinematics.params import RobotParams
from cdpr_kinematics.testing import cdpr_command
import numpy as np
import pytest


main = cdpr_command('cdpr_kinematics.model_cli')


PARAMS = RobotParams()


def run(argv, capsys):
    parser = argparse.ArgumentParser(prog='cdpr')
    model_cli.register(parser.add_subparsers(dest='command'))
    args = parser.parse_args(argv)
    code = args.func(args)
    return code, capsys.readouterr().out


def test_model_json_is_physically_consistent(capsys):
    code, out = run(['model', '--pose', '0.1', '-0.1', '0.0', '0.1', '1.4',
                     '--vel', '0.1', '0.0', '0.0', '0.0', '0.2',
                     '--acc', '0.0', '0.5', '1.0', '0.0', '0.0', '--json'], capsys)
    assert code == 0
    report = json.loads(out)
    assert report['joint_names'] == list(JOINT_NAMES)
    q = np.array([0.1, -0.1, 0.0, 0.1, 1.4])
    np.testing.assert_allclose(report['cable_lengths_m'], cable_lengths(q, PARAMS))
    jac = np.array(report['jacobian'])
    f = np.array(report['tensions_N'])
    assert report['tensions_feasible'] and np.all(f >= 0.0)
    np.testing.assert_allclose(-jac.T @ f, report['platform_wrench'], atol=1e-9)
    # Eq. (60): tau = I_m/r_w l_ddot + K_c sign(l_dot) + K_v/r_w l_dot - r_w f.
    l_dot = np.array(report['cable_velocities_m_s'])
    l_ddot = np.array(report['cable_accelerations_m_s2'])
    tau = (PARAMS.I_m / PARAMS.r_w * l_ddot + PARAMS.K_c * np.sign(l_dot)
           + PARAMS.K_v / PARAMS.r_w * l_dot - PARAMS.r_w * f)
    np.testing.assert_allclose(report['motor_torques_Nm'], tau, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(np.array(report['mass_matrix'])) > 0.0)


def test_model_text_output(capsys):
    code, out = run(['model', '--pose', '0', '0', '0', '0', '1.5707963'], capsys)
    assert code == 0
    assert 'cable_43' in out and 'M (Eq. 56)' in out and 'feasible' in out


def test_ik_units_options_agree_with_si(capsys):
    _, si = run(['ik', '--pose', '0.1', '0.05', '-0.1', '0.2', '1.5', '--json'], capsys)
    _, scaled = run(['ik', '--pose', '100', '50', '-100', str(math.degrees(0.2)),
                     str(math.degrees(1.5)), '--mm', '--deg', '--json'], capsys)
    np.testing.assert_allclose(json.loads(si)['cable_lengths_m'],
                               json.loads(scaled)['cable_lengths_m'], atol=1e-12)
    _, text = run(['ik', '--pose', '100', '50', '-100', '10', '90', '--mm', '--deg'], capsys)
    assert 'length [mm]' in text


def test_fk_inverts_ik(capsys):
    q = np.array([0.2, -0.15, 0.05, -0.1, 1.2])
    lengths = [repr(float(v)) for v in cable_lengths(q, PARAMS)]
    code, out = run(['fk', '--lengths', *lengths, '--candidates', '--json'], capsys)
    assert code == 0
    result = json.loads(out)
    pose = [result['pose'][k] for k in ('x', 'y', 'z', 'psi', 'theta')]
    np.testing.assert_allclose(pose, q, atol=1e-12)
    assert len(result['candidates']) == 4 and result['rms_m'] < 1e-12
    code, out = run(['fk', '--lengths', *lengths, '--deg'], capsys)
    assert code == 0 and 'deg' in out


def test_fk_unreachable_lengths_raise_value_error(capsys):
    with pytest.raises(NoRealSolutionError, match='no real solution'):
        run(['fk', '--lengths'] + ['0.1'] * 8, capsys)


def test_bad_parameter_file_raises_value_error(tmp_path, capsys):
    path = tmp_path / 'robot.yaml'
    path.write_text('/**:\n  ros__parameters:\n    robot:\n      base:\n        L_A1: 1\n')
    with pytest.raises(ValueError, match='integer'):
        run(['ik', '--pose', '0', '0', '0', '0', '1.5', '--params', str(path)], capsys)


def test_negative_numbers_with_exponents_are_values(capsys):
    _, out = run(['ik', '--pose', '-1e-3', '-2.5E-2', '0', '-0.0', '1.5708', '--json'], capsys)
    expected = cable_lengths(np.array([-1e-3, -2.5e-2, 0.0, 0.0, 1.5708]), PARAMS)
    np.testing.assert_allclose(json.loads(out)['cable_lengths_m'], expected)


@pytest.mark.parametrize('command', ['ik', 'model'])
def test_finite_pose_with_infinite_result_is_refused(capsys, command):
    from cdpr_kinematics.validation import ModelInputError
    with pytest.raises(ModelInputError, match='not finite'):
        run([command, '--pose', '1e200', '0', '0', '0', '1.5708'], capsys)
    assert main([command, '--pose', '1e200', '0', '0', '0', '1.5708']) == 2
    captured = capsys.readouterr()
    assert 'inf' not in captured.out
    assert captured.err.count('\n') == 1 and 'not finite' in captured.err


def test_huge_rates_are_refused_not_printed(capsys):
    from cdpr_kinematics.validation import ModelInputError
    with pytest.raises(ModelInputError, match='not finite'):
        run(['model', '--pose', '0', '0', '0', '0', '1.5708',
             '--vel', '1e200', '0', '0', '0', '0'], capsys)


@pytest.mark.parametrize('argv, option', [
    (['ik', '--pose', 'abc', '0', '0', '0', '1.5'], '--pose'),
    (['ik', '--pose', 'nan', '0', '0', '0', '1.5'], '--pose'),
    (['ik', '--pose', '-inf', '0', '0', '0', '1.5'], '--pose'),
    (['model', '--pose', '0', '0', '0', '0', '1.5', '--acc', '0', '0', 'inf', '0', '0'],
     '--acc'),
    (['fk', '--lengths'] + ['0.9'] * 7 + ['-0.9'], '--lengths'),
])
def test_bad_numbers_name_their_option(capsys, argv, option):
    with pytest.raises(SystemExit) as exc:
        run(argv, capsys)
    assert exc.value.code == 2
    assert 'argument %s:' % option in capsys.readouterr().err
