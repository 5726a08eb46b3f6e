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
The interface definitions of the stack, read back by an independent decoder.

Every definition the stack uses parses; every message type's ros2msg schema
text is accepted by mcap-ros2-support's own parser; JointState, ControlSamples
and MoveToPose feedback written with ``mcap_ros2.writer.Writer`` (ROS 2 CDR)
come back field for field through ``mcap_ros2.reader.read_ros2_messages``.
"""

import io
import os

from cdpr_recording.ros_interfaces import (definition_text, InterfaceError, InterfaceLibrary,
                                           InterfaceNotFoundError, message_definition)
from cdpr_recording.ros_interfaces.msg_parser import parse_message_string
from mcap_ros2._dynamic import generate_dynamic
from mcap_ros2.reader import read_ros2_messages
from mcap_ros2.writer import Writer
import numpy as np
import pytest

#: Message types the node shells and the offline run publish or record.
STACK_TYPES = (
    'sensor_msgs/msg/JointState', 'sensor_msgs/msg/Imu', 'trajectory_msgs/msg/JointTrajectory',
    'diagnostic_msgs/msg/DiagnosticArray', 'visualization_msgs/msg/MarkerArray',
    'tf2_msgs/msg/TFMessage', 'std_msgs/msg/Header', 'geometry_msgs/msg/TransformStamped',
    'action_msgs/msg/GoalStatusArray', 'rcl_interfaces/msg/ParameterDescriptor',
    'cdpr_msgs/msg/SchoenfliesPose', 'cdpr_msgs/msg/SchoenfliesPoseStamped',
    'cdpr_msgs/msg/PoseGoal', 'cdpr_msgs/msg/GoalStatus', 'cdpr_msgs/msg/ControlSamples',
    'cdpr_msgs/msg/CableTensions', 'cdpr_msgs/msg/EndEffectorAngle',
    'cdpr_msgs/msg/ControllerStatus',
)


def _library():
    return InterfaceLibrary(ament_prefixes=())


def test_every_definition_parses_and_resolves_its_nested_types():
    library = _library()
    names = library.available()
    assert set(STACK_TYPES) <= set(names)
    for name in names:
        spec = library.spec(name)
        assert spec.full_name == name
        if name.split('/')[1] == 'msg':
            closure = library.message_closure(name)
            assert closure[0] == name and len(closure) == len(set(closure))


@pytest.mark.parametrize('type_name', STACK_TYPES)
def test_schema_text_is_accepted_by_mcap_ros2(type_name):
    text = message_definition(type_name)
    closure = _library().message_closure(type_name)
    # One section per type: the type's own text, then '=' * 80 / 'MSG: pkg/Type' blocks.
    assert text.count('\n' + '=' * 80 + '\nMSG: ') == len(closure) - 1
    for nested in closure[1:]:
        package, _, name = nested.split('/')
        assert '\nMSG: %s/%s\n' % (package, name) in text
    decoders = generate_dynamic(type_name, text)
    assert type_name in decoders
    for nested in closure[1:]:
        package, _, name = nested.split('/')
        assert '%s/%s' % (package, name) in decoders


def _plain(message):
    """Fields of a harness message as dicts/lists (the MCAP writer takes no numpy arrays)."""
    if hasattr(message, 'get_fields_and_field_types'):
        return {name: _plain(getattr(message, name))
                for name in message.get_fields_and_field_types()}
    if isinstance(message, np.ndarray):
        return message.tolist()
    if isinstance(message, list):
        return [_plain(item) for item in message]
    return message


def _write_and_read(messages):
    """Write ``[(topic, type_name, message)]`` to an in-memory MCAP; read it back."""
    stream = io.BytesIO()
    writer = Writer(stream)
    schemas = {}
    for index, (topic, type_name, message) in enumerate(messages):
        if type_name not in schemas:
            schemas[type_name] = writer.register_msgdef(type_name, message_definition(type_name))
        writer.write_message(topic, schemas[type_name], _plain(message), log_time=index,
                             sequence=index)
    writer.finish()
    stream.seek(0)
    return list(read_ros2_messages(stream))


def test_joint_state_and_control_samples_round_trip_through_mcap(rosless):
    from cdpr_control import control_conversions
    from cdpr_control.sample_ring import SampleRing
    from cdpr_common import names
    from sensor_msgs.msg import JointState
    rng = np.random.default_rng(7)
    lengths = rng.uniform(0.5, 2.5, 8)
    torques = rng.normal(0.0, 3.0, 8)
    stamp = rosless.test_node().get_clock().now().to_msg()
    joint_state = JointState(name=list(names.JOINT_NAMES), position=lengths.tolist(),
                             velocity=[0.0] * 8, effort=torques.tolist())
    joint_state.header.stamp = stamp
    joint_state.header.frame_id = names.FRAME_BASE
    ring = SampleRing(16)
    for k in range(10):
        ring.record(5.0 + 1e-3 * k, 2e-5, lengths + k, np.zeros(8), torques, torques - k,
                    lengths, 0, 2, True)
    batch = ring.take()
    samples = control_conversions.control_samples_msg(stamp, batch, 1e-3)
    samples.first_cycle = 2 ** 40 + 3
    read = _write_and_read([
        ('/' + names.TOPIC_JOINT_STATES, 'sensor_msgs/msg/JointState', joint_state),
        ('/' + names.TOPIC_CONTROL_SAMPLES, 'cdpr_msgs/msg/ControlSamples', samples),
    ])
    assert [r.channel.topic for r in read] == [
        '/' + names.TOPIC_JOINT_STATES, '/' + names.TOPIC_CONTROL_SAMPLES]
    assert [r.schema.name for r in read] == [
        'sensor_msgs/msg/JointState', 'cdpr_msgs/msg/ControlSamples']
    decoded_state, decoded_samples = (r.ros_msg for r in read)
    assert list(decoded_state.name) == list(names.JOINT_NAMES)
    np.testing.assert_array_equal(decoded_state.position, lengths)  # float64: bit exact
    np.testing.assert_array_equal(decoded_state.effort, torques)
    assert decoded_state.header.frame_id == names.FRAME_BASE
    assert (decoded_state.header.stamp.sec, decoded_state.header.stamp.nanosec) == (
        stamp.sec, stamp.nanosec)
    assert decoded_samples.first_cycle == 2 ** 40 + 3
    assert list(decoded_samples.state) == [2] * 10
    position = np.asarray(decoded_samples.position).reshape(10, 8)
    np.testing.assert_array_equal(position, lengths + np.arange(10)[:, None])
    np.testing.assert_array_equal(np.asarray(decoded_samples.command).reshape(10, 8)[3],
                                  torques - 3)


def test_nested_messages_and_sequences_round_trip(rosless):
    from cdpr_msgs.action import MoveToPose
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    feedback = MoveToPose.Feedback(progress=0.25, time_remaining=1.5)
    feedback.current_pose.x = 0.125
    feedback.current_pose.theta = -0.5
    status = DiagnosticStatus(name='cdpr/drives', message='ok', hardware_id='can0',
                              values=[KeyValue(key='bus_load', value='0.42')])
    diagnostic_array = DiagnosticArray(status=[status])
    plain = _plain(diagnostic_array)
    # rclpy's byte fields are 1-byte bytes; the MCAP writer wants the integer.
    plain['status'][0]['level'] = DiagnosticStatus.OK[0]
    read = _write_and_read([
        ('/pose', 'cdpr_msgs/msg/SchoenfliesPose', feedback.current_pose),
        ('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', plain),
    ])
    pose, diagnostics = (r.ros_msg for r in read)
    assert (pose.x, pose.theta) == (0.125, -0.5)
    assert diagnostics.status[0].name == 'cdpr/drives'
    assert diagnostics.status[0].values[0].value == '0.42'


def test_lookup_order_prefers_the_ament_index(tmp_path, monkeypatch):
    share = tmp_path / 'share' / 'cdpr_msgs' / 'msg'
    share.mkdir(parents=True)
    (share / 'ControlSamples.msg').write_text('uint64 first_cycle\n')
    monkeypatch.setenv('AMENT_PREFIX_PATH', os.pathsep.join([str(tmp_path), '/nonexistent']))
    installed = InterfaceLibrary()
    assert installed.find_file('cdpr_msgs/msg/ControlSamples') == share / 'ControlSamples.msg'
    assert [f.name for f in installed.message('cdpr_msgs/ControlSamples').fields] == [
        'first_cycle']
    # Types the prefix lacks fall back to the bundled copies / the source tree.
    header_path = installed.find_file('std_msgs/msg/Header')
    assert header_path.parts[-3:] == ('std_msgs', 'msg', 'Header.msg')
    source = _library()
    assert source.find_file('cdpr_msgs/ControlSamples').parent.parent.name == 'cdpr_msgs'
    assert 'float64[] command' in definition_text('cdpr_msgs/msg/ControlSamples')


def test_bad_names_and_bad_definitions_raise_clear_errors():
    library = _library()
    with pytest.raises(InterfaceNotFoundError, match='no definition'):
        library.find_file('sensor_msgs/msg/NoSuchType')
    with pytest.raises(InterfaceError, match='pkg/Type'):
        library.find_file('JointState')
    with pytest.raises(InterfaceError, match='msg, srv or action'):
        library.find_file('sensor_msgs/idl/JointState')
    for text, match in (('float64 X', 'lower_snake_case'), ('uint8 low=1', 'UPPER_CASE'),
                        ('uint8 A=256', 'outside'), ('float64[0] a', 'positive'),
                        ('float64 a\nint8 a', 'duplicate'), ('Foo a 1', 'no default'),
                        ('float64[2] a [1.0]', 'elements'), ('float64', 'expected')):
        with pytest.raises(InterfaceError, match=match):
            parse_message_string('pkg', 'Bad', text)
