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
The launch drives the drive bridge's life cycle: ``autostart:=true``, under real ROS 2.

``ros2 launch cdpr_bringup cdpr.launch.py sim:=false can_interface:=virtual
autostart:=true nodes_config:=<copy with a temporary calibration_file>``, twice:

1. no homing yet: the launch requests configure (the bridge boots the drives:
   inactive) and, on that transition's success, activate, which the bridge
   refuses (no homing): it stays inactive, the controller idle, no torque.
   ``/cdpr/home`` writes the calibration; SIGINT.
2. the same command with that homing file: configure, then activate, both
   from the launch: active, the controller engages and holds at the home pose.
   SIGINT stops every process cleanly.
"""


import pytest
import ros_stack
from ros_stack import call_trigger

PROCESSES = ('planner_node', 'controller_node', 'imu_listener_node')


@pytest.fixture(scope='module')
def start(launch_stack, calibration_file):
    nodes_yaml = ros_stack.can_nodes_yaml(launch_stack.work_dir, calibration_file)

    def start_stack(name):
        return launch_stack(['sim:=false', 'can_interface:=virtual', 'autostart:=true',
                             'nodes_config:=%s' % nodes_yaml],
                            ros_stack.CAN_NODES, pose=False, state='ANY', name=name)
    return start_stack


def _wait_lifecycle(stack, state, timeout=60.0):
    observer = stack.observer
    seen = []

    def reached():
        try:
            seen.append(observer.lifecycle_state('/drive_bridge'))
        except AssertionError as error:  # no service or no response: say which
            seen.append(str(error))
        return seen[-1] == state
    try:
        observer.wait_for(reached, timeout, '/drive_bridge %s' % state)
    except AssertionError:
        raise AssertionError('/drive_bridge not %s within %g s (seen: %s)'
                             % (state, timeout, sorted(set(seen)))) from None


def test_without_homing_the_launch_configures_and_activation_is_refused(
        start, calibration_file):
    assert not calibration_file.exists()
    stack = start('autostart_no_homing')
    stack.wait_output(r'requesting configure of /drive_bridge', timeout=30.0)
    _wait_lifecycle(stack, 'inactive')
    stack.wait_output(r'drives booted on .* \(simulated drives\)')
    # Configure succeeded: the launch asked for activate, the bridge refused it.
    stack.wait_output(r'requesting activate of /drive_bridge', timeout=30.0)
    stack.wait_output(r'refusing to enable torque', timeout=30.0)
    assert stack.observer.lifecycle_state('/drive_bridge') == 'inactive'
    assert stack.observer.controller_state() == 'IDLE'
    ok, message, result = call_trigger(stack, '/cdpr/home')
    assert ok, 'homing failed: %r\n%s' % (message, result.describe())
    assert calibration_file.is_file()
    stack.stop(timeout=ros_stack.SIGINT_WAIT)


def test_with_homing_the_launch_configures_and_activates(start, calibration_file):
    assert calibration_file.is_file(), 'the previous test homes'
    stack = start('autostart_homed')
    _wait_lifecycle(stack, 'active')
    output = stack.output()
    assert output.index('requesting configure of /drive_bridge') < \
        output.index('requesting activate of /drive_bridge')
    assert 'refusing to enable torque' not in output
    observer = stack.observer
    observer.wait_state('HOLDING', 30.0)
    pose = observer.wait_for(observer.latest_pose, 20.0, 'a message on /cdpr/pose')
    assert ros_stack.distance(pose, ros_stack.HOME) <= 2e-3, (
        'pose after the launch activated the homed drives: %s, home pose %s'
        % (pose, ros_stack.HOME))
    stopped = stack.stop(timeout=ros_stack.SIGINT_WAIT)
    problems = ros_stack.clean_shutdown_problems(stopped, PROCESSES)
    assert not problems, '%s\n(SIGINT to exit: %.2f s)' % ('\n'.join(problems), stopped.seconds)
