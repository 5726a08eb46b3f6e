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
"""Tests of the MCAP recorder: decoding with mcap-ros2-support, exact CDR bytes, checks."""

from cdpr_common import names
from cdpr_planning.cable_trajectory import CableTrajectory
from cdpr_recording import _message_dicts as md, ros_interfaces
from cdpr_recording._cdr_encoder import CdrEncoder, CdrEncodingError
from cdpr_recording.mcap_recording import (check_message, McapRecorder, McapRecordingError,
                                           read_messages, topic_types)
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.writer import Writer as Ros2Writer
import numpy as np
import pytest
import yaml


def _sample_messages(rng):
    """One message dict of every recorded topic, with random values."""
    n = 4
    trajectory = CableTrajectory(
        t=np.arange(n) / 1000.0, q=rng.normal(size=(n, 5)), qd=rng.normal(size=(n, 5)),
        qdd=rng.normal(size=(n, 5)), lengths=rng.uniform(0.5, 1.2, (n, 8)),
        velocities=rng.normal(size=(n, 8)), accelerations=rng.normal(size=(n, 8)),
        tensions=rng.uniform(0.0, 50.0, (n, 8)), tension_feasible=np.ones(n, dtype=bool),
        tension_margin=np.ones(n))
    stats = md.RunningAngleError()
    for value in rng.normal(0.0, 0.01, 5):
        stats.add(float(value))
    stamp = 1_234_567_890_123
    return {
        names.TOPIC_JOINT_STATES: md.joint_state_dict(stamp, rng.uniform(0.5, 1.2, 8),
                                                      rng.normal(size=8), rng.normal(size=8)),
        names.TOPIC_CONTROL_SAMPLES: md.control_samples_dict(
            stamp, 2 ** 40 + 3, 1e-3, 1e-3 * np.arange(3), rng.normal(0.0, 1e-5, 3),
            *(rng.normal(size=(3, 8)) for _ in range(5)), [0, 0, 1], [2, 2, 3]),
        names.TOPIC_POSE: md.pose_stamped_dict(stamp, rng.normal(size=5), 0.3, 1e-6),
        names.TOPIC_DESIRED_POSE: md.pose_stamped_dict(stamp, rng.normal(size=5), -0.2),
        names.TOPIC_CABLE_TENSIONS: md.cable_tensions_dict(stamp, rng.uniform(0, 50, 8),
                                                           rng.uniform(0, 25, 12), False),
        names.TOPIC_IMU: md.imu_dict(stamp, [0.0, 0.0, 0.6, 0.8], 0.25, 1e-6),
        names.TOPIC_EE_ANGLE: md.end_effector_angle_dict(stamp, 0.5, 0.49, 0.01, stats),
        names.TOPIC_DIAGNOSTICS: md.diagnostic_array_dict(
            stamp, [(1, 'loop', 'slow', 'sim', {'overruns': 3, 'mean_us': 12.5})]),
        names.TOPIC_CABLE_TRAJECTORY: md.joint_trajectory_dict(stamp, trajectory),
        names.TOPIC_GOAL_STATUS: md.goal_status_dict(stamp, 'g1', 1, 3, 'outside'),
    }


def _as_plain(value):
    """Turn a decoded message object into plain dicts/lists (to compare with the input)."""
    if hasattr(value, '__slots__'):
        return {name: _as_plain(getattr(value, name)) for name in value.__slots__}
    if isinstance(value, (list, tuple)):
        return [_as_plain(v) for v in value]
    if isinstance(value, (bytes, bytearray)):     # uint8[] decodes as bytes
        return list(value)
    return value


def test_recording_decodes_into_the_declared_types(tmp_path):
    rng = np.random.default_rng(20)
    messages = _sample_messages(rng)
    path = tmp_path / 'run.mcap'
    with McapRecorder(path) as recorder:
        for topic, message in messages.items():
            recorder.add_topic('/' + topic.lstrip('/'), md.TOPIC_TYPES[topic])
            recorder.write('/' + topic.lstrip('/'), message, stamp_ns=42)
    assert topic_types(path) == {'/' + t.lstrip('/'): md.TOPIC_TYPES[t] for t in messages}
    # Independent decoder: mcap + mcap_ros2's DecoderFactory.
    with open(path, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        seen = {}
        for schema, channel, record, decoded in reader.iter_decoded_messages():
            assert channel.message_encoding == 'cdr'
            qos = yaml.safe_load(channel.metadata['offered_qos_profiles'])
            assert qos[0]['reliability'] == 1 and qos[0]['depth'] == 10
            assert schema.encoding == 'ros2msg'
            assert schema.data.decode() == ros_interfaces.message_definition(schema.name)
            assert record.log_time == 42
            seen[channel.topic] = (schema.name, _as_plain(decoded))
    for topic, message in messages.items():
        schema_name, decoded = seen['/' + topic.lstrip('/')]
        assert schema_name == md.TOPIC_TYPES[topic]
        assert decoded == message
    # The package's own reader gives the same.
    assert len(list(read_messages(path))) == len(messages)


def test_cdr_bytes_equal_mcap_ros2_encoder(tmp_path):
    rng = np.random.default_rng(21)
    messages = _sample_messages(rng)
    reference = tmp_path / 'reference.mcap'
    with open(reference, 'wb') as stream:
        writer = Ros2Writer(stream)
        for topic, message in messages.items():
            type_name = md.TOPIC_TYPES[topic]
            schema = writer.register_msgdef(type_name,
                                            ros_interfaces.message_definition(type_name))
            writer.write_message(topic, schema, message, log_time=0)
        writer.finish()
    with open(reference, 'rb') as stream:
        expected = {channel.topic: record.data
                    for _, channel, record in make_reader(stream).iter_messages()}
    for topic, message in messages.items():
        assert CdrEncoder(md.TOPIC_TYPES[topic]).encode(message) == expected[topic], topic


def test_message_checks_name_the_problem():
    good = md.joint_state_dict(0, np.ones(8), np.zeros(8), np.zeros(8))
    check_message('sensor_msgs/msg/JointState', good)
    missing = dict(good)
    del missing['effort']
    with pytest.raises(McapRecordingError, match='missing: effort'):
        check_message('sensor_msgs/msg/JointState', missing)
    with pytest.raises(McapRecordingError, match='unknown: torque'):
        check_message('sensor_msgs/msg/JointState', dict(good, torque=[]))
    tensions = md.cable_tensions_dict(0, np.zeros(8), np.zeros(12), False)
    with pytest.raises(McapRecordingError, match='float'):
        check_message('cdpr_msgs/msg/CableTensions', dict(tensions, actuated=[0] * 8))
    with pytest.raises(McapRecordingError, match='exactly 8'):
        check_message('cdpr_msgs/msg/CableTensions', dict(tensions, actuated=[0.0] * 7))
    with pytest.raises(McapRecordingError, match='float'):
        check_message('cdpr_msgs/msg/CableTensions',
                      dict(tensions, actuated=list(np.zeros(8))))       # numpy floats
    with pytest.raises(CdrEncodingError, match='8 items'):
        CdrEncoder('cdpr_msgs/msg/CableTensions').encode(dict(tensions, actuated=[0.0]))
    samples = md.control_samples_dict(0, 0, 1e-3, [0.0], [0.0], *(np.zeros((1, 8)),) * 5,
                                      [0], [0])
    check_message('cdpr_msgs/msg/ControlSamples', samples)
    with pytest.raises(McapRecordingError, match='uint8'):
        check_message('cdpr_msgs/msg/ControlSamples', dict(samples, mode=[256]))


def test_recorder_misuse_is_reported(tmp_path):
    recorder = McapRecorder(tmp_path / 'a.mcap')
    with pytest.raises(McapRecordingError, match='not registered'):
        recorder.write('/x', {}, 0)
    recorder.add_topic('/js', 'sensor_msgs/msg/JointState')
    with pytest.raises(McapRecordingError, match='already has type'):
        recorder.add_topic('/js', 'cdpr_msgs/msg/ControlSamples')
    with pytest.raises(McapRecordingError, match='stamp_ns'):
        recorder.write('/js', md.joint_state_dict(0, np.ones(8), np.ones(8), np.ones(8)), -1)
    recorder.close()
    with pytest.raises(McapRecordingError, match='closed'):
        recorder.write('/js', md.joint_state_dict(0, np.ones(8), np.ones(8), np.ones(8)), 0)
    with pytest.raises(McapRecordingError, match='check'):
        McapRecorder(tmp_path / 'b.mcap', check='some')
    broken = tmp_path / 'broken.mcap'
    broken.write_bytes(b'not an mcap file at all')
    with pytest.raises(McapRecordingError, match='not a readable MCAP'):
        topic_types(broken)
