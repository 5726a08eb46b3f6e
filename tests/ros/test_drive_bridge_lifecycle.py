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
The drive bridge's life cycle against simulated CiA 402 drives, under real ROS 2.

``ros2 launch cdpr_bringup cdpr.launch.py sim:=false can_interface:=virtual
nodes_config:=<copy of nodes.yaml with a temporary calibration_file>``: the
controller process hosts /controller and /drive_bridge (a lifecycle node) with
simulated drives on in-process virtual CAN buses. Without ``autostart:=`` the
launch requests no transition: the tests run in order, as an operator would:
unconfigured at start (no bus open, the controller idle), ``ros2 lifecycle set
/drive_bridge configure`` (inactive, drives booted), activation refused before
homing, home, activate (the controller engages and holds), a goal over the CAN
path, deactivate, cleanup, configure again; then SIGINT. What the launch does
with ``autostart:=true`` is test_launch_lifecycle.py's.
"""

import re
import time

import pytest
import ros_stack
from ros_stack import call_trigger

PROCESSES = ('planner_node', 'controller_node', 'imu_listener_node')


@pytest.fixture(scope='module')
def stack(launch_stack, calibration_file):
    nodes_yaml = ros_stack.can_nodes_yaml(launch_stack.work_dir, calibration_file)
    return launch_stack(['sim:=false', 'can_interface:=virtual', 'nodes_config:=%s' % nodes_yaml],
                        ros_stack.CAN_NODES, pose=False, state='ANY')


def _lifecycle_get(stack):
    return stack.observer.lifecycle_state('/drive_bridge')


def _lifecycle_set(stack, transition):
    """``ros2 lifecycle set /drive_bridge <transition>``; return (succeeded, result)."""
    result = stack.ros2('lifecycle', 'set', '/drive_bridge', transition, '--no-daemon',
                        '--spin-time', '1', timeout=90.0)
    return 'Transitioning successful' in result.stdout, result


def _wait_lifecycle(stack, state, timeout=30.0):
    seen = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        seen.append(_lifecycle_get(stack))
        if seen[-1] == state:
            return
        time.sleep(0.5)
    raise AssertionError('/drive_bridge not %s within %g s (seen: %s)' % (state, timeout, seen))


def test_bridge_runs_in_the_controller_process(stack):
    output = stack.output()
    started = re.findall(r'\[INFO\] \[([a-z_]+)-\d+\]: process started', output)
    assert sorted(started) == sorted(PROCESSES), started
    stack.wait_output(r'^\[controller_node-\d+\] .*\[drive_bridge\]')


def test_bridge_stays_unconfigured_without_autostart(stack):
    # The node runs no transition of its own, and the launch requests none.
    stack.wait_output(r'/drive_bridge starts unconfigured')
    result = stack.ros2('lifecycle', 'get', '/drive_bridge', '--no-daemon', '--spin-time', '1')
    assert result.stdout.startswith('unconfigured'), result.describe()
    assert 'drives booted' not in stack.output()
    assert 'requesting configure' not in stack.output()
    assert stack.observer.controller_state() == 'IDLE'
    assert stack.observer.last_diagnostic(ros_stack.BRIDGE_DIAGNOSTIC) is None   # no bus


def test_configure_by_ros2_lifecycle_set(stack):
    ok, result = _lifecycle_set(stack, 'configure')
    assert ok, result.describe()
    _wait_lifecycle(stack, 'inactive')
    stack.wait_output(r'drives booted on .* \(simulated drives\)')


def test_activation_is_refused_before_homing(stack, calibration_file):
    assert not calibration_file.exists()
    assert not stack.observer.change_state('activate'), 'activated without a homing calibration'
    assert _lifecycle_get(stack) == 'inactive'
    stack.wait_output('refusing to enable torque')


def test_home(stack, calibration_file):
    ok, message, result = call_trigger(stack, '/cdpr/home')
    assert ok, 'homing failed: %r\n%s' % (message, result.describe())
    assert str(calibration_file) in message, message
    assert calibration_file.is_file(), 'no calibration written to %s' % calibration_file


def test_activate_engages_the_controller(stack):
    observer = stack.observer
    since = time.monotonic()
    ok, result = _lifecycle_set(stack, 'activate')
    assert ok, result.describe()
    assert _lifecycle_get(stack) == 'active'
    try:
        observer.wait_state('HOLDING', 30.0, since=since)
    except AssertionError as error:
        events = [e for e in observer.drive_events(since) if 'STALE_FRAME' not in e]
        stale = len(observer.drive_events(since)) - len(events)
        raise AssertionError('%s\ndrive bridge: %s\nbridge events since activate: %s '
                             '(+%d STALE_FRAME events)' % (
                                 error, observer.last_diagnostic(ros_stack.BRIDGE_DIAGNOSTIC),
                                 events, stale)) from None
    pose = observer.wait_for(observer.latest_pose, 20.0, 'a message on /cdpr/pose')
    assert ros_stack.distance(pose, ros_stack.HOME) <= 2e-3, (
        'pose after homing and activation: %s, home pose %s' % (pose, ros_stack.HOME))


def test_goal_over_the_can_path_converges(stack):
    ros_stack.make_ready_for_goal(stack)
    goal = (0.03, 0.0, 0.01, 0.0, 1.5708)
    # 4 s, not 2 s: the simulated drives run in the loop thread, and on the loaded 2-core
    # CI machine they leave the loop at about 500 Hz (overrun ratio ~0.5, see the README's
    # CAN section), where the gains tuned for 1 kHz oscillate near the tension guard's
    # band on a brisk motion. This test checks the CAN path end to end, not the
    # controller's margin at half its rate.
    since = stack.observer.send_goal('can_goal', goal, 4.0)
    ros_stack.assert_goal_succeeded(stack, 'can_goal', goal, since)


def test_deactivate(stack):
    observer = stack.observer
    since = time.monotonic()
    ok, result = _lifecycle_set(stack, 'deactivate')
    assert ok, result.describe()
    assert _lifecycle_get(stack) == 'inactive'
    # Torque is off: the controller must not go on holding or tracking.
    observer.wait_for(lambda: observer.diagnostics_since(since) and
                      observer.controller_state() not in ('HOLDING', 'TRACKING', 'STOPPING'),
                      20.0, 'the controller to leave HOLDING after deactivate (last: %s)'
                      % observer.controller_values())


def test_cleanup(stack):
    ok, result = _lifecycle_set(stack, 'cleanup')
    assert ok, result.describe()
    assert _lifecycle_get(stack) == 'unconfigured'


def test_configure_again(stack):
    ok, result = _lifecycle_set(stack, 'configure')
    assert ok, result.describe()
    assert _lifecycle_get(stack) == 'inactive'


def test_sigint_stops_every_process_cleanly(stack):
    stopped = stack.stop(timeout=ros_stack.SIGINT_WAIT)
    problems = ros_stack.clean_shutdown_problems(stopped, PROCESSES)
    assert not problems, '%s\n(SIGINT to exit: %.2f s)' % ('\n'.join(problems), stopped.seconds)
