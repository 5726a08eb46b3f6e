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
LP-BUS, the serial protocol of the LPMS-IG1 IMU: frame parser and data decoder.

Frame (all little-endian)::

    0x3A | sensor id u16 | command u16 | length u16 | payload | checksum u16 | 0x0D 0x0A

The checksum is the plain 16-bit sum of the id, command and length bytes and
of the payload bytes.  Streamed measurements use command 9 (GET_SENSOR_DATA):
the payload starts with a u32 timestamp counting at 500 Hz, then the fields
enabled in the transmit-data bitmask, in the order of :data:`FIELDS`, each
either float32 or int16 scaled (low-precision mode, value = raw / scale).

:class:`LpBusParser` accepts bytes in arbitrary pieces (a serial read may end
in the middle of a frame or hold several frames), resynchronises on garbage
and counts what it discards; it never raises on input.
"""

import dataclasses
import struct

import numpy as np

START = 0x3A
END = b'\r\n'
CMD_GET_SENSOR_DATA = 9
TIMESTAMP_RATE = 500.0          # [Hz] of the u32 timestamp
MAX_PAYLOAD = 512               # longest payload accepted [bytes]

_HEADER = struct.Struct('<BHHH')     # start, id, command, length
_CHECKSUM = struct.Struct('<H')
_TIMESTAMP = struct.Struct('<I')

#: Output fields in stream order: (name, count, int16 scale, unit of the value).
#: Bit k of the transmit-data bitmask enables FIELDS[k] (LPMS-IG1 manual; the int16
#: scales assume SI/radian output, the 'degree' variants are in :data:`DEGREE_SCALES`).
FIELDS = (
    ('acc_raw', 3, 1000.0, 'g'),
    ('acc_calibrated', 3, 1000.0, 'g'),
    ('gyr0_raw', 3, 1000.0, 'rad/s'),
    ('gyr1_raw', 3, 100.0, 'rad/s'),
    ('gyr0_bias_calibrated', 3, 1000.0, 'rad/s'),
    ('gyr1_bias_calibrated', 3, 100.0, 'rad/s'),
    ('gyr0_align_calibrated', 3, 1000.0, 'rad/s'),
    ('gyr1_align_calibrated', 3, 100.0, 'rad/s'),
    ('mag_raw', 3, 100.0, 'uT'),
    ('mag_calibrated', 3, 100.0, 'uT'),
    ('angular_velocity', 3, 100.0, 'rad/s'),
    ('quaternion', 4, 10000.0, '1'),       # w, x, y, z
    ('euler', 3, 10000.0, 'rad'),          # x (roll), y (pitch), z (yaw)
    ('linear_acceleration', 3, 1000.0, 'g'),
    ('pressure', 1, 100.0, 'kPa'),
    ('altitude', 1, 10.0, 'm'),
    ('temperature', 1, 100.0, 'degC'),
)
FIELD_BITS = {name: 1 << k for k, (name, _, _, _) in enumerate(FIELDS)}

#: int16 scales of the angle-valued fields when the sensor outputs degrees.
DEGREE_SCALES = {'gyr0_raw': 10.0, 'gyr1_raw': 10.0, 'gyr0_bias_calibrated': 10.0,
                 'gyr1_bias_calibrated': 10.0, 'gyr0_align_calibrated': 10.0,
                 'gyr1_align_calibrated': 10.0, 'euler': 100.0}


class LpBusError(ValueError):
    """A payload that does not match the configured output fields."""


@dataclasses.dataclass(frozen=True)
class LpBusFrame:
    """One checked LP-BUS frame."""

    sensor_id: int
    command: int
    payload: bytes


def checksum(sensor_id, command, payload):
    """Return the LP-BUS checksum: 16-bit sum of id, command, length and payload bytes."""
    head = struct.pack('<HHH', sensor_id, command, len(payload))
    return (sum(head) + sum(payload)) & 0xFFFF


def encode_frame(sensor_id, command, payload=b''):
    """Return the bytes of an LP-BUS frame."""
    payload = bytes(payload)
    if len(payload) > MAX_PAYLOAD:
        raise LpBusError('payload of %d bytes exceeds %d' % (len(payload), MAX_PAYLOAD))
    return (_HEADER.pack(START, sensor_id, command, len(payload)) + payload
            + _CHECKSUM.pack(checksum(sensor_id, command, payload)) + END)


class LpBusParser:
    """Incremental LP-BUS frame parser (see the module docstring)."""

    def __init__(self):
        """Create a parser with an empty buffer and zero counters."""
        self._buffer = bytearray()
        self.frames = 0
        self.bad_checksum = 0
        self.bad_length = 0
        self.bad_end = 0
        self.garbage_bytes = 0

    def feed(self, data):
        """Add received bytes; return the list of complete, valid :class:`LpBusFrame`."""
        self._buffer += data
        out = []
        buffer = self._buffer
        while True:
            start = buffer.find(START)
            if start < 0:
                self.garbage_bytes += len(buffer)
                buffer.clear()
                break
            if start:
                self.garbage_bytes += start
                del buffer[:start]
            if len(buffer) < _HEADER.size:
                break
            _, sensor_id, command, length = _HEADER.unpack_from(buffer)
            if length > MAX_PAYLOAD:
                self.bad_length += 1
                self.garbage_bytes += 1
                del buffer[:1]
                continue
            total = _HEADER.size + length + _CHECKSUM.size + len(END)
            if len(buffer) < total:
                break
            payload = bytes(buffer[_HEADER.size:_HEADER.size + length])
            (received,) = _CHECKSUM.unpack_from(buffer, _HEADER.size + length)
            if buffer[total - 2:total] != END:
                self.bad_end += 1
                self.garbage_bytes += 1
                del buffer[:1]       # a 0x3A inside data: resynchronise
                continue
            if received != checksum(sensor_id, command, payload):
                self.bad_checksum += 1
                self.garbage_bytes += 1
                del buffer[:1]
                continue
            del buffer[:total]
            self.frames += 1
            out.append(LpBusFrame(sensor_id, command, payload))
        return out


@dataclasses.dataclass(frozen=True)
class SensorData:
    """Decoded GET_SENSOR_DATA payload: timestamp [s] and the enabled fields."""

    timestamp: float
    frame_count: int
    fields: dict          # name -> ndarray, shape (count,)


def payload_size(mask, low_precision=False):
    """Return the GET_SENSOR_DATA payload length [bytes] for a transmit-data bitmask."""
    width = 2 if low_precision else 4
    return _TIMESTAMP.size + sum(count * width for k, (_, count, _, _) in enumerate(FIELDS)
                                 if mask & (1 << k))


def decode_sensor_data(payload, mask, low_precision=False, degrees=False):
    """
    Decode a GET_SENSOR_DATA payload.

    Parameters
    ----------
    payload : bytes
        Frame payload.
    mask : int
        Transmit-data bitmask (bit k enables FIELDS[k]).
    low_precision : bool
        int16 scaled values instead of float32.
    degrees : bool
        The sensor outputs degrees: angle fields are converted to radians.

    Raises
    ------
    LpBusError
        Payload length does not match the bitmask.

    """
    expected = payload_size(mask, low_precision)
    if len(payload) != expected:
        raise LpBusError('sensor data payload has %d bytes, transmit mask 0x%X needs %d'
                         % (len(payload), mask, expected))
    (count,) = _TIMESTAMP.unpack_from(payload)
    offset = _TIMESTAMP.size
    fields = {}
    for k, (name, n, scale, unit) in enumerate(FIELDS):
        if not mask & (1 << k):
            continue
        if low_precision:
            raw = np.frombuffer(payload, dtype='<i2', count=n, offset=offset)
            if degrees and name in DEGREE_SCALES:
                scale = DEGREE_SCALES[name]
            value = raw.astype(float) / scale
            offset += 2 * n
        else:
            value = np.frombuffer(payload, dtype='<f4', count=n, offset=offset).astype(float)
            offset += 4 * n
        if degrees and (name in DEGREE_SCALES or name == 'angular_velocity'):
            value = np.deg2rad(value)
        fields[name] = value
    return SensorData(count / TIMESTAMP_RATE, count, fields)


def encode_sensor_data(frame_count, fields, low_precision=False):
    """Return a GET_SENSOR_DATA payload (for tests and the simulated IMU), radian units."""
    out = bytearray(_TIMESTAMP.pack(frame_count))
    for name, n, scale, _ in FIELDS:
        if name not in fields:
            continue
        value = np.asarray(fields[name], dtype=float).reshape(n)
        if low_precision:
            out += np.rint(value * scale).astype('<i2').tobytes()
        else:
            out += value.astype('<f4').tobytes()
    return bytes(out)


def mask_for(names):
    """Return the transmit-data bitmask enabling the fields ``names``."""
    try:
        return sum(FIELD_BITS[name] for name in set(names))
    except KeyError as error:
        raise LpBusError('unknown LP-BUS field %s; known: %s'
                         % (error, list(FIELD_BITS))) from None
