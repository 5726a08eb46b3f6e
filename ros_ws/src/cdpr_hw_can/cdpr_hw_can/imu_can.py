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
The LPMS-IG1's CAN output in CANopen-style mode: TPDO frames to IMU values.

The sensor sends up to four TPDO-like frames per sample, COB-IDs 0x180, 0x280,
0x380, 0x480 + its CAN id.  Which value sits in which slot is the sensor's
configurable CAN mapping: 16-bit precision gives four int16 slots per frame
(scaled as LP-BUS low-precision values, :data:`cdpr_hw_can.lpbus.FIELDS`),
32-bit precision two float32 slots.  The mapping here is a list of slot names
like ``'quaternion.w'`` or ``'euler.z'`` (empty string = unused slot), in the
order TPDO1 slot 1, slot 2, ..., TPDO2 slot 1, ...

:meth:`ImuCanDecoder.feed` takes the id and data of an 11-bit data frame: the
caller drops extended, remote and error frames first
(:meth:`cdpr_hw_can.imu_readers.CanYawReader.on_message` does).  The values
are decoded as sent; their plausibility is checked by
:func:`cdpr_hw_can.imu_yaw.check_orientation` on the components of
:attr:`ImuCanDecoder.mapped`.
"""

import struct

from cdpr_hw_can import lpbus
from cdpr_hw_can import objects as od
import numpy as np

_COMPONENTS = {'x': 0, 'y': 1, 'z': 2}
_QUATERNION = {'w': 0, 'x': 1, 'y': 2, 'z': 3}
_SCALES = {name: scale for name, _, scale, _ in lpbus.FIELDS}
_COUNTS = {name: n for name, n, _, _ in lpbus.FIELDS}
_INT16x4 = struct.Struct('<4h')
_FLOAT32x2 = struct.Struct('<2f')


class ImuCanError(ValueError):
    """A bad IMU CAN mapping or a frame that does not fit it."""


def _slot(name):
    if not name:
        return None
    field, _, component = name.partition('.')
    if field not in _COUNTS:
        raise ImuCanError('unknown IMU field %r in the CAN mapping' % name)
    table = _QUATERNION if field == 'quaternion' else _COMPONENTS
    if _COUNTS[field] == 1:
        if component:
            raise ImuCanError('%r is a scalar field: no component' % name)
        return field, 0
    if component not in table:
        raise ImuCanError('IMU field %r needs a component %s' % (name, sorted(table)))
    return field, table[component]


class ImuCanDecoder:
    """Decode the IMU's TPDO frames into values; a sample completes with its last TPDO."""

    def __init__(self, node_id, mapping, precision_bits=16):
        """
        Create the decoder.

        Parameters
        ----------
        node_id : int
            The IMU's CAN id (1..127).
        mapping : sequence of str
            Slot names (see the module docstring), up to 16 (16-bit) or 8 (32-bit).
        precision_bits : int
            16 (int16 scaled) or 32 (float32).

        """
        od.cob_id(0, node_id)
        if precision_bits not in (16, 32):
            raise ImuCanError('IMU CAN precision must be 16 or 32 bit, got %r'
                              % (precision_bits,))
        per_frame = 4 if precision_bits == 16 else 2
        mapping = list(mapping)
        if not 1 <= len(mapping) <= 4 * per_frame:
            raise ImuCanError('IMU CAN mapping needs 1..%d slots, got %d'
                              % (4 * per_frame, len(mapping)))
        self.node_id = node_id
        self.precision_bits = precision_bits
        self.per_frame = per_frame
        self.slots = [_slot(name) for name in mapping]
        #: field -> indices of its components the mapping carries (others stay NaN).
        self.mapped = {}
        for slot in self.slots:
            if slot is not None:
                self.mapped[slot[0]] = tuple(sorted({*self.mapped.get(slot[0], ()), slot[1]}))
        self.n_frames = -(-len(mapping) // per_frame)
        self.cob_ids = tuple(od.COB_TPDO[n] + node_id for n in range(self.n_frames))
        self._layout = _INT16x4 if precision_bits == 16 else _FLOAT32x2
        self.values = {field: np.full(_COUNTS[field], np.nan)
                       for field in {s[0] for s in self.slots if s is not None}}
        self._received = [False] * self.n_frames
        self.malformed = 0

    def handles(self, arbitration_id):
        """Tell whether ``arbitration_id`` is one of the IMU's TPDOs."""
        return arbitration_id in self.cob_ids

    def feed(self, arbitration_id, data):
        """
        Decode one frame; return a dict of the fields when a sample is complete, else None.

        Frames of the wrong length are counted in :attr:`malformed` and ignored.
        """
        try:
            n = self.cob_ids.index(arbitration_id)
        except ValueError:
            return None
        if len(data) != self._layout.size:
            self.malformed += 1
            return None
        raw = self._layout.unpack(bytes(data))
        for k, value in enumerate(raw):
            slot_index = n * self.per_frame + k
            if slot_index >= len(self.slots) or self.slots[slot_index] is None:
                continue
            field, component = self.slots[slot_index]
            scale = _SCALES[field] if self.precision_bits == 16 else 1.0
            self.values[field][component] = value / scale
        self._received[n] = True
        if n == self.n_frames - 1:
            complete = all(self._received)
            self._received = [False] * self.n_frames
            if complete:
                return {field: value.copy() for field, value in self.values.items()}
        return None

    def encode(self, fields):
        """Return [(arbitration_id, data)] frames for a sample (test helper, simulated IMU)."""
        frames = []
        for n in range(self.n_frames):
            raw = []
            for k in range(self.per_frame):
                slot_index = n * self.per_frame + k
                slot = self.slots[slot_index] if slot_index < len(self.slots) else None
                if slot is None:
                    raw.append(0)
                    continue
                value = float(np.atleast_1d(fields[slot[0]])[slot[1]])
                raw.append(int(round(value * _SCALES[slot[0]]))
                           if self.precision_bits == 16 else value)
            frames.append((self.cob_ids[n], self._layout.pack(*raw)))
        return frames
