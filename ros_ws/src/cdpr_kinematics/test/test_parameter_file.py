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
"""ROS 2 parameter files: layout rules and dotted names as rclpy forms them."""

import re

from cdpr_kinematics.parameter_file import (check_known_keys, FileKind, flatten_parameters,
                                            guess_file_kind, read_parameter_file)
import pytest


class _Error(ValueError):
    pass


def _write(tmp_path, text):
    path = tmp_path / 'p.yaml'
    path.write_text(text)
    return path


def test_wildcard_entry_is_preferred_and_a_single_named_entry_accepted(tmp_path):
    both = _write(tmp_path, 'planner:\n  ros__parameters: {a: 1.0}\n'
                            '/**:\n  ros__parameters: {a: 2.0}\n')
    assert read_parameter_file(both) == {'a': 2.0}
    named = _write(tmp_path, 'planner:\n  ros__parameters: {a: 1.0}\n')
    assert read_parameter_file(named) == {'a': 1.0}


@pytest.mark.parametrize('text, match', [
    ('/**: [unclosed', 'invalid YAML'),
    ('- 1.0\n', 'ROS 2 parameter file'),
    ('a:\n  ros__parameters: {}\nb:\n  ros__parameters: {}\n', 'one node entry'),
    ('/**:\n  parameters: {a: 1.0}\n', 'ros__parameters'),
    ('/**:\n  ros__parameters: [1.0]\n', 'ros__parameters'),
])
def test_malformed_files_raise_the_callers_error(tmp_path, text, match):
    with pytest.raises(_Error, match=match):
        read_parameter_file(_write(tmp_path, text), _Error)


def test_flatten_gives_dotted_names_and_keeps_lists():
    tree = {'robot': {'base': {'L_A1': 1.2}, 'f_max': [50.0, 50.0]}, 'rate': 1000.0}
    assert flatten_parameters(tree) == {
        'robot.base.L_A1': 1.2, 'robot.f_max': [50.0, 50.0], 'rate': 1000.0}
    assert flatten_parameters({'kp': 1.0}, 'controller') == {'controller.kp': 1.0}


# ------------------------------------------------ the shared file-level checks (issue 12)

ROBOT_KIND = FileKind('robot parameter file', sections=('robot',), required=('robot',))


@pytest.mark.parametrize('text, key', [
    ('/**:\n  ros__parameters:\n    robot:\n      base:\n        L_A1:\n', 'robot.base.L_A1'),
    ('/**:\n  ros__parameters:\n    robot: null\n', 'robot'),
    ('/**:\n  ros__parameters:\n    g: [0.0, null, 1.0]\n', 'g[1]'),
])
def test_a_null_is_refused_with_its_dotted_key(tmp_path, text, key):
    path = _write(tmp_path, text)
    with pytest.raises(_Error, match=r'%s: %s is null' % (path, re.escape(key))):
        read_parameter_file(path, _Error)


@pytest.mark.parametrize('text, match', [
    ('/**:\n  ros__parameters:\n    g: [[0.0], [1.0, 2.0]]\n', r'g\[0\] is a list'),
    ('/**:\n  ros__parameters:\n    g: [1, 2.0]\n', 'mixes double, integer values.*decimal point'),
    ('/**:\n  ros__parameters:\n    n: 100000000000000000000000\n', '64 bit'),
    ('/**:\n  ros__parameters:\n    d: 2026-13-01\n', 'invalid YAML value'),
    ('/**:\n  ros__parameters:\n    d: 2026-12-01\n', 'd = .* is a date'),
    ('/**:\n  ros__parameters:\n    b: !!binary aGVsbG8=\n', 'b = .* is a bytes'),
    ('/**:\n  ros__parameters:\n    robot:\n      1: 2.0\n', 'name 1 under robot'),
])
def test_what_no_ros_parameter_can_hold_is_refused(tmp_path, text, match):
    with pytest.raises(_Error, match=match):
        read_parameter_file(_write(tmp_path, text), _Error)


@pytest.mark.parametrize('data, match', [
    ('/**:\n  ros__parameters: {a: 1.0}\n'.encode('utf-16'), 'UTF-16'),
    ('/**:\n  ros__parameters: {a: 1.0}\n'.encode('utf-16-le'), 'UTF-16'),
    (b'\x89PNG\r\n\x1a\n\xff\x00', 'not a UTF-8 text file'),
    (b'/**:\n  ros__parameters: {a: "\x00"}\n', 'NUL'),
])
def test_binary_and_utf16_files_are_named(tmp_path, data, match):
    path = tmp_path / 'p.yaml'
    path.write_bytes(data)
    with pytest.raises(_Error, match=match) as info:
        read_parameter_file(path, _Error)
    assert str(path) in str(info.value)


def test_a_utf8_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_bytes(b'\xef\xbb\xbf/**:\n  ros__parameters: {a: 1.0}\n')
    assert read_parameter_file(path) == {'a': 1.0}


def test_the_kind_of_file_is_checked_and_the_message_says_what_it_looks_like(tmp_path):
    can = _write(tmp_path, '/**:\n  ros__parameters:\n    bitrate: 1000000\n'
                           '    drives: {joints: [a]}\n')
    with pytest.raises(_Error, match=r"is not a robot parameter file: no 'robot' section; "
                                     r'it looks like a CAN configuration'):
        read_parameter_file(can, _Error, ROBOT_KIND)
    for text in ('    robot: 5\n', '    robot: [1.0]\n'):
        path = _write(tmp_path, '/**:\n  ros__parameters:\n' + text)
        with pytest.raises(_Error, match="'robot' must be a section"):
            read_parameter_file(path, _Error, ROBOT_KIND)
    extra = _write(tmp_path, '/**:\n  ros__parameters:\n    robot: {a: 1.0}\n    rate: 1.0\n')
    with pytest.raises(_Error, match=r"unknown top-level parameter\(s\) 'rate'.* of a robot"):
        read_parameter_file(extra, _Error, ROBOT_KIND)
    good = _write(tmp_path, '/**:\n  ros__parameters:\n    robot: {a: 1.0}\n')
    assert read_parameter_file(good, _Error, ROBOT_KIND) == {'robot': {'a': 1.0}}
    nodes = _write(tmp_path, 'a:\n  ros__parameters: {x: 1.0}\nb:\n  ros__parameters: {}\n')
    with pytest.raises(_Error, match='several node entries'):
        read_parameter_file(nodes, _Error, ROBOT_KIND)


def test_a_kind_may_require_any_one_of_its_sections(tmp_path):
    kind = FileKind('simulation configuration', sections=('plant', 'offline'),
                    require_any=True)
    with pytest.raises(_Error, match="none of the sections 'plant', 'offline'"):
        read_parameter_file(_write(tmp_path, '/**:\n  ros__parameters:\n    robot: {}\n'),
                            _Error, kind)
    assert read_parameter_file(_write(tmp_path, '/**:\n  ros__parameters:\n    offline: {}\n'),
                               _Error, kind) == {'offline': {}}


def test_unknown_keys_are_refused_with_their_dotted_name():
    known = ('rate', 'pid.kp', 'mismatch.*.mass_error')
    check_known_keys({'rate': 1.0, 'pid': {'kp': 1.0}, 'mismatch': {'a': {'mass_error': 0.1}}},
                     known, 'f.yaml', _Error)
    cases = [
        ({'pid': {'kq': 1.0}}, 'f.yaml: unknown parameter pid.kq'),
        ({'rate': {'x': 1.0}}, 'f.yaml: rate must be a value, not a mapping'),
        ({'pid': 5.0}, 'f.yaml: pid must be a section'),
        ({'mismatch': {'a': {'mas_error': 0.1}}}, 'unknown parameter mismatch.a.mas_error'),
    ]
    for tree, match in cases:
        with pytest.raises(_Error, match=re.escape(match)):
            check_known_keys(tree, known, 'f.yaml', _Error)
    with pytest.raises(_Error, match=r'^unknown robot parameter robot\.x$'):
        check_known_keys({'x': 1.0}, known, None, _Error, 'robot', noun='robot parameter')


def test_guess_file_kind_names_the_shipped_kinds():
    assert 'CAN configuration' in guess_file_kind({'bitrate': 1, 'drives': {}})
    assert 'robot parameter file' in guess_file_kind({'robot': {}})
    assert 'empty' in guess_file_kind({})
    assert 'zz' in guess_file_kind({'zz': 1.0})
