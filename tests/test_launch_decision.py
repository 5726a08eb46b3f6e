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
The launch file's sim/hardware decision, and the launch file's declared surface.

``launch`` is not importable on this machine, so the launch file is parsed with
``ast`` (its arguments, the OpaqueFunction and the recorder) and the decision
function is tested against a temporary ``/sys/class/net``.
"""

import ast
import pathlib

from cdpr_bringup import hardware_detect, lifecycle_start
from cdpr_bringup.hardware_detect import decide_drive, HardwareDetectError
from cdpr_bringup.recording import bag_record_command, RECORDED_TOPICS
from cdpr_common import names
from cdpr_hw_can import can_config
import pytest
import yaml

BRINGUP = pathlib.Path(__file__).resolve().parents[1] / 'ros_ws' / 'src' / 'cdpr_bringup'
LAUNCH_FILE = BRINGUP / 'launch' / 'cdpr.launch.py'


def _can_yaml(tmp_path, channels=('can0', 'can1')):
    path = tmp_path / 'can.yaml'
    buses = {name: {'channel': name, 'bitrate': 1000000} for name in channels}
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'interface': 'socketcan', 'buses': buses}}}))
    return path


def _net(tmp_path, name, kind=280, flags=0x1 | 0x80, operstate='up'):
    folder = tmp_path / 'net' / name
    folder.mkdir(parents=True)
    (folder / 'type').write_text('%d\n' % kind)
    (folder / 'flags').write_text('0x%x\n' % flags)
    (folder / 'operstate').write_text(operstate + '\n')
    return tmp_path / 'net'


def test_auto_uses_hardware_when_every_interface_is_up(tmp_path):
    can = _can_yaml(tmp_path)
    _net(tmp_path, 'can0')
    net = _net(tmp_path, 'can1')
    decision = decide_drive('auto', can, sys_class_net=str(net))
    assert not decision.use_sim
    assert decision.hardware == 'can'
    assert decision.interfaces == ('can0', 'can1')


def test_auto_falls_back_to_sim_when_one_interface_is_missing(tmp_path):
    can = _can_yaml(tmp_path)
    net = _net(tmp_path, 'can0')
    decision = decide_drive('auto', can, sys_class_net=str(net))
    assert decision.use_sim
    assert decision.hardware == 'sim'
    assert 'can1 does not exist' in decision.reason


def test_auto_falls_back_when_down_or_not_can(tmp_path):
    can = _can_yaml(tmp_path)
    _net(tmp_path, 'can0', flags=0x0, operstate='down')
    net = _net(tmp_path, 'can1', kind=1)  # ARPHRD_ETHER: an ethernet named can1
    decision = decide_drive('AUTO', can, sys_class_net=str(net))
    assert decision.use_sim
    assert 'can0 is down' in decision.reason
    assert 'can1 is not a CAN interface' in decision.reason


def test_forced_modes(tmp_path):
    can = _can_yaml(tmp_path)
    net = tmp_path / 'empty'
    net.mkdir()
    assert decide_drive('true', can, sys_class_net=str(net)).use_sim
    # sim:=true does not even need a readable CAN file.
    assert decide_drive('true', tmp_path / 'missing.yaml').use_sim
    forced = decide_drive('false', can, sys_class_net=str(net))
    assert not forced.use_sim
    assert 'can0 does not exist' in forced.warning


def test_bad_arguments_and_files(tmp_path):
    with pytest.raises(HardwareDetectError, match='allowed: auto, true, false'):
        decide_drive('maybe', _can_yaml(tmp_path))
    with pytest.raises(HardwareDetectError, match='cannot read'):
        decide_drive('auto', tmp_path / 'missing.yaml')
    empty = tmp_path / 'empty.yaml'
    empty.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'bitrate': 1000000}}}))
    with pytest.raises(HardwareDetectError, match='names no CAN interface'):
        decide_drive('auto', empty)
    assert issubclass(HardwareDetectError, ValueError)


def test_shipped_can_config_names_interfaces():
    # The shipped can.yaml (the launch file's default can_config): the launch decides
    # on the interfaces that the drive bridge opens.
    interfaces = hardware_detect.configured_can_interfaces(can_config.DEFAULT_CONFIG)
    assert interfaces and all(name.startswith('can') for name in interfaces)
    assert interfaces == tuple(can_config.load_can_config().channels)


def _launch_tree():
    return ast.parse(LAUNCH_FILE.read_text(), filename=str(LAUNCH_FILE))


def _calls(tree, name):
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            func = node.func
            called = func.id if isinstance(func, ast.Name) else getattr(func, 'attr', '')
            if called == name:
                yield node


def test_launch_file_declares_documented_arguments():
    tree = _launch_tree()
    declared = {call.args[0].value for call in _calls(tree, 'DeclareLaunchArgument')}
    assert {'sim', 'record', 'config', 'rviz', 'can_config', 'autostart'} <= declared
    for call in _calls(tree, 'DeclareLaunchArgument'):
        keywords = {keyword.arg for keyword in call.keywords}
        assert {'default_value', 'description'} <= keywords, call.args[0].value
    functions = {node.name for node in ast.walk(tree) if isinstance(node, ast.FunctionDef)}
    assert 'generate_launch_description' in functions
    assert list(_calls(tree, 'OpaqueFunction'))
    assert list(_calls(tree, 'decide_drive'))
    assert list(_calls(tree, 'bag_record_command'))


def test_launch_file_starts_every_node_executable():
    source = LAUNCH_FILE.read_text()
    for executable in ('planner_node', 'controller_node', 'imu_listener_node', 'rviz2'):
        assert "'%s'" % executable in source
    # The controller process loads the hardware backend the decision names.
    assert "'hardware': decision.hardware" in source
    # The robot YAML is not copied into cdpr_bringup: it points at cdpr_kinematics.
    assert not (BRINGUP / 'config' / 'robot.yaml').exists()
    assert "_config('cdpr_kinematics', 'robot.yaml')" in source


def test_record_command_uses_mcap_and_every_experiment_topic(tmp_path):
    command = bag_record_command(tmp_path / 'bag')
    assert command[:4] == ['ros2', 'bag', 'record', '-s']
    assert command[4] == 'mcap'
    assert command[command.index('-o') + 1] == str(tmp_path / 'bag')
    for topic in (names.TOPIC_JOINT_STATES, names.TOPIC_CONTROL_SAMPLES, names.TOPIC_POSE,
                  names.TOPIC_CABLE_TRAJECTORY, names.TOPIC_IMU, names.TOPIC_EE_ANGLE):
        assert '/' + topic in RECORDED_TOPICS
    assert all(topic.startswith('/') for topic in RECORDED_TOPICS)
    assert len(set(RECORDED_TOPICS)) == len(RECORDED_TOPICS)


def test_setup_installs_launch_config_and_rviz():
    setup = (BRINGUP / 'setup.py').read_text()
    for folder in ('launch', 'config', 'rviz'):
        assert "glob('%s/" % folder in setup
        assert any((BRINGUP / folder).iterdir()), folder
    rviz = yaml.safe_load((BRINGUP / 'rviz' / 'cdpr.rviz').read_text())
    manager = rviz['Visualization Manager']
    assert manager['Global Options']['Fixed Frame'] == names.FRAME_BASE
    topics = [display.get('Topic', {}).get('Value') for display in manager['Displays']]
    assert '/' + names.TOPIC_MARKERS in topics


def test_non_socketcan_backend_is_not_hardware(tmp_path):
    path = tmp_path / 'can.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'interface': 'udp_multicast', 'channels': ['can0']}}}))
    net = _net(tmp_path, 'can0')
    assert decide_drive('auto', path, sys_class_net=str(net)).use_sim
    assert not decide_drive('false', path, sys_class_net=str(net)).use_sim


def test_autostart_values_and_their_transitions():
    # The launch and the ROS-less harness request these, in this order.
    assert lifecycle_start.start_transitions('false') == ()
    assert lifecycle_start.start_transitions('configure') == ('configure',)
    assert lifecycle_start.start_transitions('True') == ('configure', 'activate')
    assert lifecycle_start.start_transitions(lifecycle_start.Autostart.TRUE)[-1] == 'activate'
    with pytest.raises(ValueError, match=r'autostart:=yes: expected one of false, configure'):
        lifecycle_start.parse_autostart('yes')


def test_launch_file_drives_the_bridge_life_cycle_by_events():
    tree = _launch_tree()
    autostart = [call for call in _calls(tree, 'DeclareLaunchArgument')
                 if call.args[0].value == 'autostart']
    defaults = {k.arg: k.value.value for k in autostart[0].keywords if k.arg == 'default_value'}
    assert defaults == {'default_value': 'false'}        # unconfigured unless asked
    # The controller process of the drive bridge is a launch_ros LifecycleNode action, its
    # transitions ChangeState events, the next one after an OnStateTransition.
    classes = {node.name: [base.id for base in node.bases] for node in ast.walk(tree)
               if isinstance(node, ast.ClassDef)}
    assert classes.get('ComposedLifecycleNode') == ['LifecycleNode']
    assert list(_calls(tree, 'ComposedLifecycleNode'))
    for name in ('ChangeState', 'EmitEvent', 'OnStateTransition', 'RegisterEventHandler',
                 'start_transitions'):
        assert list(_calls(tree, name)), name
    # The node never configures itself.
    bridge = (BRINGUP.parent / 'cdpr_hw_can' / 'cdpr_hw_can' / 'drive_bridge_node.py')
    assert 'self.trigger_' not in bridge.read_text()
