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
Process data objects of the CDPR drives: mapping and frame layouts.

The mapping, the same on every drive (all little-endian, CiA 301 §7.4.7.1):

========  ======  ===========================================  =====
PDO       COB-ID  mapped objects                               bytes
========  ======  ===========================================  =====
RPDO1     0x200+  controlword 0x6040 (u16), target torque       4
                  0x6071 (i16, per mille of rated torque)
TPDO1     0x180+  statusword 0x6041 (u16), position actual      6
                  value 0x6064 (i32, increments)
TPDO2     0x280+  velocity actual value 0x606C (i32,            4
                  increments per second)
========  ======  ===========================================  =====

statusword + position + velocity are 10 bytes, more than one classic frame,
so velocity goes in TPDO2.  Torque actual (0x6077) is not mapped: it would
cost 20 bits per drive per cycle and two drives per 1 Mbit/s bus at 1 kHz
would then exceed the 70 % ceiling (see :mod:`cdpr_hw_can.busload`); it can
be read by SDO.  All three PDOs use transmission type 1 (every SYNC).

The layouts are :class:`struct.Struct` objects compiled once at import.
"""

import dataclasses
import enum
import struct

from cdpr_hw_can import objects


class Direction(enum.IntEnum):
    """Direction of a PDO seen from the drive."""

    RECEIVE = 0    # RPDO: master -> drive
    TRANSMIT = 1   # TPDO: drive -> master


@dataclasses.dataclass(frozen=True)
class MappedObject:
    """One object mapped into a PDO."""

    index: int
    subindex: int
    bits: int
    fmt: str
    name: str

    @property
    def mapping_entry(self):
        """Return the u32 mapping parameter (index << 16 | subindex << 8 | bits)."""
        return (self.index << 16) | (self.subindex << 8) | self.bits


@dataclasses.dataclass(frozen=True)
class PdoLayout:
    """A PDO: its number, direction and mapped objects, with the compiled struct."""

    number: int
    direction: Direction
    mapped: tuple

    @property
    def layout(self):
        """Return the :class:`struct.Struct` of the PDO's data bytes."""
        return struct.Struct('<' + ''.join(obj.fmt for obj in self.mapped))

    @property
    def size(self):
        """Return the number of data bytes."""
        return sum(obj.bits for obj in self.mapped) // 8

    @property
    def cob_base(self):
        """Return the COB-ID base of the PDO (add the node id)."""
        table = objects.COB_RPDO if self.direction is Direction.RECEIVE else objects.COB_TPDO
        return table[self.number - 1]

    @property
    def communication_index(self):
        """Return the index of the communication parameter record (0x1400/0x1800 + n - 1)."""
        base = (objects.OD_RPDO_COMMUNICATION if self.direction is Direction.RECEIVE
                else objects.OD_TPDO_COMMUNICATION)
        return base + self.number - 1

    @property
    def mapping_index(self):
        """Return the index of the mapping parameter record (0x1600/0x1A00 + n - 1)."""
        base = (objects.OD_RPDO_MAPPING if self.direction is Direction.RECEIVE
                else objects.OD_TPDO_MAPPING)
        return base + self.number - 1


CONTROLWORD = MappedObject(objects.OD_CONTROLWORD, 0, 16, 'H', 'Controlword')
TARGET_TORQUE = MappedObject(objects.OD_TARGET_TORQUE, 0, 16, 'h', 'Target torque')
STATUSWORD = MappedObject(objects.OD_STATUSWORD, 0, 16, 'H', 'Statusword')
POSITION_ACTUAL = MappedObject(objects.OD_POSITION_ACTUAL_VALUE, 0, 32, 'i',
                               'Position actual value')
VELOCITY_ACTUAL = MappedObject(objects.OD_VELOCITY_ACTUAL_VALUE, 0, 32, 'i',
                               'Velocity actual value')

RPDO1 = PdoLayout(1, Direction.RECEIVE, (CONTROLWORD, TARGET_TORQUE))
TPDO1 = PdoLayout(1, Direction.TRANSMIT, (STATUSWORD, POSITION_ACTUAL))
TPDO2 = PdoLayout(2, Direction.TRANSMIT, (VELOCITY_ACTUAL,))

#: Every PDO the drives use, in configuration order.
DRIVE_PDOS = (RPDO1, TPDO1, TPDO2)

#: Compiled layouts of the hot path.
RPDO1_STRUCT = RPDO1.layout      # controlword, target torque
TPDO1_STRUCT = TPDO1.layout      # statusword, position actual
TPDO2_STRUCT = TPDO2.layout      # velocity actual


class PdoLengthError(ValueError):
    """A PDO frame whose length does not match its mapping."""


def encode_rpdo1(controlword, target_torque):
    """Return RPDO1's 4 bytes: controlword (u16), target torque (i16, per mille)."""
    return RPDO1_STRUCT.pack(controlword, target_torque)


def decode_rpdo1(data):
    """Return ``(controlword, target_torque)`` from RPDO1's data."""
    if len(data) != RPDO1_STRUCT.size:
        raise PdoLengthError('RPDO1 has %d bytes, mapping needs %d'
                             % (len(data), RPDO1_STRUCT.size))
    return RPDO1_STRUCT.unpack(data)


def encode_tpdo1(statusword, position):
    """Return TPDO1's 6 bytes: statusword (u16), position actual (i32, increments)."""
    return TPDO1_STRUCT.pack(statusword, position)


def decode_tpdo1(data):
    """Return ``(statusword, position)`` from TPDO1's data."""
    if len(data) != TPDO1_STRUCT.size:
        raise PdoLengthError('TPDO1 has %d bytes, mapping needs %d'
                             % (len(data), TPDO1_STRUCT.size))
    return TPDO1_STRUCT.unpack(data)


def encode_tpdo2(velocity):
    """Return TPDO2's 4 bytes: velocity actual (i32, increments per second)."""
    return TPDO2_STRUCT.pack(velocity)


def decode_tpdo2(data):
    """Return ``(velocity,)`` from TPDO2's data."""
    if len(data) != TPDO2_STRUCT.size:
        raise PdoLengthError('TPDO2 has %d bytes, mapping needs %d'
                             % (len(data), TPDO2_STRUCT.size))
    return TPDO2_STRUCT.unpack(data)
