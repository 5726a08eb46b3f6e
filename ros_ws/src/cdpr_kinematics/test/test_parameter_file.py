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

from cdpr_kinematics.parameter_file import flatten_parameters, read_parameter_file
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
