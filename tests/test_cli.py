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
"""The ``cdpr`` entry point: version, help, and every package's subcommands."""

import importlib
import subprocess
import sys

from cdpr_bringup import __version__, cli
import pytest


def test_version_matches_every_package_manifest():
    import xml.etree.ElementTree as ET
    import pathlib
    src = pathlib.Path(__file__).resolve().parents[1] / 'ros_ws' / 'src'
    versions = {p.parent.name: ET.parse(p).getroot().findtext('version')
                for p in src.glob('*/package.xml')}
    assert set(versions) >= {'cdpr_kinematics', 'cdpr_control', 'cdpr_hw_can',
                             'cdpr_msgs', 'cdpr_bringup'}
    assert set(versions.values()) == {__version__}


def test_version_flag_prints_version(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(['--version'])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == 'cdpr ' + __version__


def test_every_subcommand_module_registers_commands():
    import argparse
    for name in cli.SUBCOMMAND_MODULES:
        parser = argparse.ArgumentParser()
        sub = parser.add_subparsers(dest='command')
        importlib.import_module(name).register(sub)
        assert sub.choices, '%s registers no subcommand' % name
        for command, subparser in sub.choices.items():
            assert subparser.get_default('func') is not None or subparser._subparsers, \
                '%s %s has no handler' % (name, command)


def test_help_lists_the_documented_commands():
    text = cli.build_parser().format_help()
    for command in ('model', 'ik', 'fk', 'workspace', 'sim', 'report', 'can', 'goal'):
        assert command in text


def test_no_command_prints_help_and_fails(capsys):
    assert cli.main([]) == 2
    assert 'usage: cdpr' in capsys.readouterr().out


def test_console_script_runs_in_a_fresh_interpreter():
    out = subprocess.run([sys.executable, '-m', 'cdpr_bringup.cli', '--help'],
                         capture_output=True, text=True, check=True).stdout
    assert 'Schoenflies' in out


@pytest.mark.parametrize('argv', [
    ['ik', '--pose', '-1e-3', '0', '0', '0', '1.5708'],
    ['ik', '--pose', '0', '-2.5E+1', '0', '0', '1.5708', '--mm'],
    ['model', '--pose', '0', '0', '-1e-2', '-1e-1', '1.5708', '--vel', '-1e-3', '0', '0', '0',
     '0'],
])
def test_negative_numbers_with_exponents_are_values(argv, capsys):
    assert cli.main(argv) == 0
    assert 'cable_43' in capsys.readouterr().out


def test_one_shared_pattern_reads_negative_numbers_in_every_parser():
    from cdpr_kinematics.cli_args import NEGATIVE_NUMBER
    parser = cli.build_parser()
    stack = [parser]
    seen = 0
    while stack:
        current = stack.pop()
        assert current._negative_number_matcher is NEGATIVE_NUMBER, current.prog
        seen += 1
        for action in current._actions:
            stack.extend(getattr(action, 'choices', None) and isinstance(action.choices, dict)
                         and action.choices.values() or [])
    assert seen >= 10
    for text in ('-1e-3', '-2.5E+2', '-.5', '-3', '-inf', '-NaN'):
        assert NEGATIVE_NUMBER.match(text)
    for text in ('--pose', '-h', '-e', '-1e', '--1'):
        assert not NEGATIVE_NUMBER.match(text)


@pytest.mark.parametrize('argv, option', [
    (['can', 'busload', '--rate', 'abc'], '--rate'),
    (['can', 'busload', '--rate', '-1e-3'], '--rate'),
    (['can', 'busload', '--ceiling', '150'], '--ceiling'),
    (['can', 'sim-drives', '--duration', 'nan'], '--duration'),
    (['sim', 'goal', '0', '0', '0', '0', 'abc'], 'theta'),
    (['sim', 'circle', '--seed', '1.5'], '--seed'),
    (['sim', 'circle', '--seed', '-1'], '--seed'),
    (['workspace', '--grid', '0'], '--grid'),
])
def test_bad_numbers_name_their_argument(argv, option, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert 'error: argument %s:' % option in err and 'Traceback' not in err


def test_a_bad_config_file_of_sim_is_one_line(tmp_path, capsys):
    path = tmp_path / 'sim.yaml'
    path.write_text('simulation: [1, 2\n')          # not even YAML
    status = cli.main(['sim', 'goal', '0', '0', '0.1', '0', '1.5708', '--sim-config', str(path),
                       '--out', str(tmp_path / 'out'), '--no-plots'])
    err = capsys.readouterr().err
    assert status == 2 and err.count('\n') == 1 and 'cdpr sim goal: error:' in err
    assert not (tmp_path / 'out').exists()
