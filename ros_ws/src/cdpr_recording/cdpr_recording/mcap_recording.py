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
MCAP recordings with ROS 2 message encoding, written and read without ROS.

Writing: :class:`McapRecorder` registers each topic with its type and the
ros2msg schema text from :func:`cdpr_recording.ros_interfaces.message_definition`
(the same text rosbag2 stores), checks message dicts against the parsed
definition (exactly the declared fields, Python types as rclpy requires them
with ``ROS_PYTHON_CHECK_FIELDS=1``, fixed array lengths, integer ranges), and
encodes them to CDR (:mod:`cdpr_recording._cdr_encoder`, byte-identical to
``mcap_ros2``'s encoder and about ten times faster). The file uses the ``ros2``
profile, ``ros2msg`` schemas and ``cdr`` message encoding, so ``ros2 bag
info/play`` (rosbag2_storage_mcap) and Foxglove read it. Log and publish times
are the message stamps (simulated time of the offline run, counted from 0).

Reading: :func:`read_messages` decodes any ROS 2 MCAP (the offline recording or
a rosbag2 MCAP of the prototype) with ``mcap_ros2``'s decoder.
"""

import os
import pathlib

from cdpr_recording import ros_interfaces
from cdpr_recording._cdr_encoder import CdrEncoder
from mcap.reader import make_reader
from mcap.well_known import MessageEncoding, Profile, SchemaEncoding
from mcap.writer import CompressionType, Writer
from mcap_ros2 import __version__ as mcap_ros2_version
from mcap_ros2.decoder import DecoderFactory

__all__ = ['McapRecorder', 'McapRecordingError', 'read_messages', 'topic_types']

_FLOAT_TYPES = ('float32', 'float64')
_INT_RANGES = {
    'int8': (-2 ** 7, 2 ** 7 - 1), 'uint8': (0, 2 ** 8 - 1), 'byte': (0, 255),
    'char': (-128, 127), 'int16': (-2 ** 15, 2 ** 15 - 1), 'uint16': (0, 2 ** 16 - 1),
    'int32': (-2 ** 31, 2 ** 31 - 1), 'uint32': (0, 2 ** 32 - 1),
    'int64': (-2 ** 63, 2 ** 63 - 1), 'uint64': (0, 2 ** 64 - 1),
}
_STRING_TYPES = ('string', 'wstring')

#: offered_qos_profiles of every channel (required by the MCAP ros2 profile; rosbag2
#: replays with it): one publisher, KEEP_LAST(1) depth 10, RELIABLE(1), VOLATILE(2),
#: AUTOMATIC(1) liveliness, default (0) durations; enums as integers, as rosbag2
#: writes and still reads them.
QOS_PROFILE_YAML = (
    '- history: 1\n'
    '  depth: 10\n'
    '  reliability: 1\n'
    '  durability: 2\n'
    '  deadline:\n    sec: 0\n    nsec: 0\n'
    '  lifespan:\n    sec: 0\n    nsec: 0\n'
    '  liveliness: 1\n'
    '  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n'
    '  avoid_ros_namespace_conventions: false\n')


class McapRecordingError(ValueError):
    """A message does not match its declared type, or the recording is misused."""


def _check_primitive(base, value, where):
    if base in _FLOAT_TYPES:
        if type(value) is not float:
            raise McapRecordingError('%s: %s needs a Python float, got %s %r'
                                     % (where, base, type(value).__name__, value))
    elif base in _INT_RANGES:
        low, high = _INT_RANGES[base]
        if type(value) is not int or not low <= value <= high:
            raise McapRecordingError('%s: %s needs a Python int in [%d, %d], got %s %r'
                                     % (where, base, low, high, type(value).__name__, value))
    elif base == 'bool':
        if type(value) is not bool:
            raise McapRecordingError('%s: bool needs True/False, got %r' % (where, value))
    elif base in _STRING_TYPES:
        if type(value) is not str:
            raise McapRecordingError('%s: %s needs a str, got %r' % (where, base, value))
    else:
        raise McapRecordingError('%s: unsupported primitive type %s' % (where, base))


def check_message(type_name, message, where=None):
    """
    Check a message dict against the definition of ``type_name``.

    Parameters
    ----------
    type_name : str
        Full type name, e.g. ``'sensor_msgs/msg/JointState'``.
    message : dict
        Field name -> value; nested messages as dicts, arrays as lists.
    where : str, optional
        Prefix for error messages.

    Raises
    ------
    McapRecordingError
        Missing or unknown fields, wrong Python types, wrong fixed-array length,
        integers out of range.

    """
    where = where or type_name
    spec = ros_interfaces.interface_spec(type_name)
    if not isinstance(message, dict):
        raise McapRecordingError('%s: a %s must be a dict, got %s'
                                 % (where, type_name, type(message).__name__))
    declared = [field.name for field in spec.fields]
    missing = [name for name in declared if name not in message]
    unknown = [name for name in message if name not in declared]
    if missing or unknown:
        raise McapRecordingError('%s: fields do not match %s (missing: %s; unknown: %s)'
                                 % (where, type_name, ', '.join(missing) or '-',
                                    ', '.join(unknown) or '-'))
    for field in spec.fields:
        value = message[field.name]
        ftype = field.field_type
        path = '%s.%s' % (where, field.name)
        if ftype.is_array:
            if not isinstance(value, (list, tuple)):
                raise McapRecordingError('%s: %s needs a list, got %s'
                                         % (path, ftype, type(value).__name__))
            if ftype.array == 'fixed' and len(value) != ftype.size:
                raise McapRecordingError('%s: %s needs exactly %d items, got %d'
                                         % (path, ftype, ftype.size, len(value)))
            if ftype.array == 'bounded' and len(value) > ftype.size:
                raise McapRecordingError('%s: %s allows at most %d items, got %d'
                                         % (path, ftype, ftype.size, len(value)))
            items = value
        else:
            items = (value,)
        for k, item in enumerate(items):
            item_path = '%s[%d]' % (path, k) if ftype.is_array else path
            if ftype.is_primitive:
                _check_primitive(ftype.base, item, item_path)
            else:
                check_message(ftype.base, item, item_path)


class McapRecorder:
    """
    Write ROS 2 messages to an MCAP file (ros2 profile, CDR, zstd chunks).

    The file is complete only after :meth:`close` (or the end of a ``with``).

    Parameters
    ----------
    path : str or pathlib.Path
        Output file; its folder is created if needed.
    check : {'all', 'first', 'none'}
        Check every message against its definition, only the first of each
        topic, or none.

    Examples
    --------
    >>> with McapRecorder('run.mcap') as recorder:          # doctest: +SKIP
    ...     recorder.add_topic('cdpr/joint_states', 'sensor_msgs/msg/JointState')
    ...     recorder.write('cdpr/joint_states', message, stamp_ns=0)

    """

    def __init__(self, path, check='all'):
        if check not in ('all', 'first', 'none'):
            raise McapRecordingError("check must be 'all', 'first' or 'none', got %r" % check)
        self.path = pathlib.Path(path)
        if self.path.parent and not self.path.parent.exists():
            os.makedirs(self.path.parent, exist_ok=True)
        self._stream = open(self.path, 'wb')
        self._writer = Writer(self._stream, compression=CompressionType.ZSTD)
        self._writer.start(profile=Profile.ROS2,
                           library='cdpr_recording.mcap_recording (mcap-ros2-support %s)'
                           % mcap_ros2_version)
        self._check = check
        self._topics = {}
        self._schemas = {}
        self._encoders = {}
        self._checked = set()
        self._counts = {}
        self._closed = False

    def add_topic(self, topic, type_name):
        """Register ``topic`` with its full message type name (once per topic)."""
        if topic in self._topics:
            if self._topics[topic][0] != type_name:
                raise McapRecordingError('topic %s already has type %s, not %s'
                                         % (topic, self._topics[topic][0], type_name))
            return
        schema_id = self._schemas.get(type_name)
        if schema_id is None:
            schema_id = self._writer.register_schema(
                type_name, SchemaEncoding.ROS2,
                ros_interfaces.message_definition(type_name).encode('utf-8'))
            self._schemas[type_name] = schema_id
            self._encoders[type_name] = CdrEncoder(type_name)
        channel_id = self._writer.register_channel(
            topic, MessageEncoding.CDR, schema_id,
            metadata={'offered_qos_profiles': QOS_PROFILE_YAML})
        self._topics[topic] = (type_name, channel_id)
        self._counts[topic] = 0

    def write(self, topic, message, stamp_ns):
        """
        Write one message dict on a registered topic.

        Parameters
        ----------
        topic : str
            Registered topic name.
        message : dict
            Fields exactly as the topic's type declares them.
        stamp_ns : int
            Log and publish time [ns], >= 0.

        """
        if self._closed:
            raise McapRecordingError('the recording %s is closed' % self.path)
        if topic not in self._topics:
            raise McapRecordingError('topic %s is not registered (add_topic first)' % topic)
        stamp_ns = int(stamp_ns)
        if stamp_ns < 0:
            raise McapRecordingError('stamp_ns must be >= 0, got %d' % stamp_ns)
        type_name, channel_id = self._topics[topic]
        if self._check == 'all' or (self._check == 'first' and topic not in self._checked):
            check_message(type_name, message, topic)
            self._checked.add(topic)
        data = self._encoders[type_name].encode(message)
        self._writer.add_message(channel_id, log_time=stamp_ns, data=data,
                                 publish_time=stamp_ns, sequence=self._counts[topic])
        self._counts[topic] += 1

    @property
    def counts(self):
        """Messages written per topic (dict topic -> count)."""
        return dict(self._counts)

    def add_metadata(self, name, values):
        """Store a metadata record (str -> str mapping)."""
        self._writer.add_metadata(name, {str(k): str(v) for k, v in values.items()})

    def close(self):
        """Finish the MCAP file (summary, index) and close it."""
        if not self._closed:
            self._writer.finish()
            self._stream.close()
            self._closed = True

    def __enter__(self):
        """Return the recorder (context manager)."""
        return self

    def __exit__(self, *exc_info):
        """Close the file."""
        self.close()


def topic_types(path):
    """
    Return ``{topic: type name}`` of an MCAP file, from its summary.

    Raises
    ------
    McapRecordingError
        If the file is not a readable MCAP.
    OSError
        If it cannot be opened.

    """
    with open(path, 'rb') as stream:
        try:
            summary = make_reader(stream).get_summary()
        except Exception as error:  # noqa: B902 - mcap raises several types; re-raised typed
            raise McapRecordingError('%s is not a readable MCAP file: %s'
                                     % (path, error)) from error
    if summary is None:
        raise McapRecordingError('%s has no MCAP summary (unfinished recording?)' % path)
    return {channel.topic: summary.schemas[channel.schema_id].name
            for channel in summary.channels.values() if channel.schema_id in summary.schemas}


def read_messages(path, topics=None):
    """
    Decode the ROS 2 messages of an MCAP file in log-time order.

    Parameters
    ----------
    path : str or pathlib.Path
        MCAP file (offline recording or rosbag2 MCAP).
    topics : iterable of str, optional
        Only these topics.

    Yields
    ------
    (topic, type_name, log_time_ns, message)
        ``message`` is the decoded object (fields as attributes).

    Raises
    ------
    McapRecordingError
        The file is not an MCAP file (empty, foreign, truncated) or a message
        cannot be decoded.
    OSError
        If it cannot be opened.

    """
    with open(path, 'rb') as stream:
        try:
            # Reads the magic (and the summary) at once: an empty, truncated or
            # foreign file fails here (EndOfFile, InvalidMagic, struct.error ...).
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        except Exception as error:  # noqa: B902 - mcap raises several types; re-raised typed
            raise McapRecordingError('%s is not a readable MCAP file: %s'
                                     % (path, str(error) or type(error).__name__)) from error
        try:
            for schema, channel, record, message in reader.iter_decoded_messages(
                    topics=None if topics is None else list(topics)):
                yield channel.topic, schema.name, record.log_time, message
        except Exception as error:  # noqa: B902 - decoder errors of any type, re-raised typed
            raise McapRecordingError('%s: cannot decode: %s'
                                     % (path, str(error) or type(error).__name__)) from error
