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

from cdpr_bringup import __version__
from cdpr_bringup import cli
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
