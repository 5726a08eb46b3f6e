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
CDR (little-endian, XCDR1 as ROS 2 uses it) encoding of message dicts with ``struct``.

A faster equivalent of ``mcap_ros2``'s generic encoder for the offline
recording (about 10x fewer Python operations per message): the whole message
becomes one ``struct.pack`` call. Rules (OMG CDR, as rmw / rosbag2 write it):

- a 4-byte encapsulation header ``00 01 00 00`` (CDR_LE);
- every primitive aligned to its size (at most 8) counted from the end of
  that header; no alignment for nested messages themselves;
- string: uint32 length including the terminating NUL, the UTF-8 bytes, NUL;
- sequence (``T[]``, ``T[<=N]``): uint32 count, then the elements;
  fixed array (``T[N]``): the elements only;
- bool, byte, char, (u)int8: one byte.

The bytes are identical to ``mcap_ros2``'s (a test compares them).
"""

import struct

from cdpr_recording import ros_interfaces

#: struct code and size of each primitive type.
_PRIMITIVES = {
    'bool': ('?', 1), 'byte': ('B', 1), 'char': ('b', 1), 'int8': ('b', 1), 'uint8': ('B', 1),
    'int16': ('h', 2), 'uint16': ('H', 2), 'int32': ('i', 4), 'uint32': ('I', 4),
    'int64': ('q', 8), 'uint64': ('Q', 8), 'float32': ('f', 4), 'float64': ('d', 8),
}
_HEADER = b'\x00\x01\x00\x00'


class CdrEncodingError(ValueError):
    """A message cannot be encoded with its definition."""


def _compile(type_name, cache):
    """Return the field plan of a type: (name, kind, code, size, array, count, nested)."""
    plan = cache.get(type_name)
    if plan is not None:
        return plan
    spec = ros_interfaces.interface_spec(type_name)
    plan = []
    cache[type_name] = plan            # recursion-safe placeholder
    for field in spec.fields:
        ftype = field.field_type
        if ftype.base in ('string', 'wstring'):
            if ftype.base == 'wstring':
                raise CdrEncodingError('%s.%s: wstring is not supported'
                                       % (type_name, field.name))
            kind, code, size, nested = 'string', None, 4, None
        elif ftype.is_primitive:
            code, size = _PRIMITIVES[ftype.base]
            kind, nested = 'primitive', None
        else:
            kind, code, size, nested = 'message', None, 0, ftype.base
            _compile(ftype.base, cache)
        plan.append((field.name, kind, code, size, ftype.array, ftype.size, nested))
    return plan


class CdrEncoder:
    """
    Encoder of one message type (and its nested types).

    Parameters
    ----------
    type_name : str
        Full name, e.g. ``'sensor_msgs/msg/JointState'``.

    """

    def __init__(self, type_name):
        self.type_name = type_name
        self._plans = {}
        _compile(type_name, self._plans)

    def encode(self, message):
        """Return the CDR bytes (with the encapsulation header) of a message dict."""
        fmt = ['<']
        values = []
        try:
            self._append(self.type_name, message, fmt, values, 0)
            return _HEADER + struct.pack(''.join(fmt), *values)
        except (KeyError, TypeError, struct.error) as error:
            raise CdrEncodingError('cannot encode %s: %s: %s'
                                   % (self.type_name, type(error).__name__, error)) from None

    def _append(self, type_name, message, fmt, values, offset):
        for name, kind, code, size, array, count, nested in self._plans[type_name]:
            value = message[name]
            if array == 'scalar':
                items, sequence = (value,), False
            else:
                items, sequence = value, array != 'fixed'
                if array == 'fixed' and len(items) != count:
                    raise CdrEncodingError('%s.%s needs %d items, got %d'
                                           % (type_name, name, count, len(items)))
                if array == 'bounded' and len(items) > count:
                    raise CdrEncodingError('%s.%s allows at most %d items, got %d'
                                           % (type_name, name, count, len(items)))
            if sequence:
                pad = -offset % 4
                if pad:
                    fmt.append('%dx' % pad)
                fmt.append('I')
                values.append(len(items))
                offset += pad + 4
            if kind == 'primitive':
                n = len(items)
                if n:
                    pad = -offset % size if size > 1 else 0
                    if pad:
                        fmt.append('%dx' % pad)
                    fmt.append('%d%s' % (n, code))
                    values.extend(items)
                    offset += pad + n * size
            elif kind == 'string':
                for item in items:
                    data = item.encode('utf-8')
                    pad = -offset % 4
                    if pad:
                        fmt.append('%dx' % pad)
                    fmt.append('I%ds' % (len(data) + 1))
                    values.append(len(data) + 1)
                    values.append(data)          # struct pads the NUL
                    offset += pad + 4 + len(data) + 1
            else:
                for item in items:
                    offset = self._append(nested, item, fmt, values, offset)
        return offset
