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
"""
The NETWORK RULE guard of the system tests: nothing of ROS without the loopback config.

No ROS process is started here: the checks refuse before anything would be.
"""

import os

import pytest
import ros_stack


def _env(**changes):
    env = dict(os.environ)
    for key, value in changes.items():
        if value is None:
            env.pop(key, None)
        else:
            env[key] = value
    return env


def test_the_current_environment_is_the_loopback_one():
    assert ros_stack.loopback_problem() is None


@pytest.mark.parametrize('changes, expected', [
    ({'CYCLONEDDS_URI': None}, 'CYCLONEDDS_URI is not set'),
    ({'CYCLONEDDS_URI': ''}, 'CYCLONEDDS_URI is not set'),
    ({'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'}, 'not rmw_cyclonedds_cpp'),
    ({'CYCLONEDDS_URI': 'file:///etc/hostname'}, 'is not the loopback config'),
    ({'CYCLONEDDS_URI': '<CycloneDDS><Domain/></CycloneDDS>'}, 'is not a single file'),
], ids=['unset', 'empty', 'other_rmw', 'other_file', 'inline_xml'])
def test_anything_else_is_refused(changes, expected):
    problem = ros_stack.loopback_problem(_env(**changes))
    assert problem is not None and expected in problem, problem
    assert 'env.sh' in problem, problem


def test_a_copy_that_allows_multicast_is_refused(tmp_path):
    source = ros_stack.SHARED_ROS2 / ros_stack.LOOPBACK_CONFIG
    copy = tmp_path / ros_stack.LOOPBACK_CONFIG
    copy.write_text(source.read_text().replace('<AllowMulticast>false', '<AllowMulticast>true'))
    problem = ros_stack.loopback_problem(_env(CYCLONEDDS_URI='file://%s' % copy))
    assert problem is not None, 'a copy of the config elsewhere was accepted'


def test_rclpy_init_in_the_test_process_is_refused_without_it(monkeypatch):
    from rclpy.context import Context
    monkeypatch.delenv('CYCLONEDDS_URI')
    context = Context()
    with pytest.raises(ros_stack.RosEnvironmentError, match='refusing rclpy.init'):
        import rclpy
        rclpy.init(context=context)
    assert not context.ok()


def test_no_ros_process_is_started_without_it(monkeypatch, tmp_path):
    monkeypatch.delenv('CYCLONEDDS_URI')
    with pytest.raises(ros_stack.RosEnvironmentError, match='refusing to start'):
        ros_stack.Stack(['sim:=true'], tmp_path, 'refused')
