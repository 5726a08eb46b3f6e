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
CiA 301 emergency (EMCY) frames: layout, error codes and readable reasons.

An EMCY frame (COB-ID 0x80 + node id) has 8 data bytes: emergency error code
(u16), error register 0x1001 (u8), 5 manufacturer-specific bytes
(CiA 301 §7.2.7.3.1).  Error code 0x0000 means "error reset / no error".
"""

import dataclasses
import struct

#: EMCY frame layout: error code, error register, manufacturer bytes.
EMCY_FRAME = struct.Struct('<HB5s')

ERROR_RESET = 0x0000

#: Error code -> reason (CiA 301 Table 21, CiA 402 Annex A, the ones drives send).
ERROR_CODES = {
    0x0000: 'error reset or no error',
    0x1000: 'generic error',
    0x2310: 'continuous over-current on the motor side',
    0x2320: 'short circuit / earth leakage on the motor side',
    0x3210: 'DC link over-voltage',
    0x3220: 'DC link under-voltage',
    0x4210: 'excess temperature of the device',
    0x4310: 'excess temperature of the drive',
    0x5000: 'device hardware fault',
    0x5530: 'data storage (EEPROM) fault',
    0x6000: 'device software fault',
    0x7121: 'motor blocked',
    0x7305: 'incremental encoder 1 fault',
    0x8110: 'CAN overrun (objects lost)',
    0x8120: 'CAN in error passive mode',
    0x8130: 'life guard or heartbeat error',
    0x8140: 'recovered from bus off',
    0x8150: 'CAN-ID collision',
    0x8200: 'protocol error (e.g. invalid PDO mapping)',
    0x8210: 'PDO not processed due to length error',
    0x8220: 'PDO length exceeded',
    0x8250: 'RPDO timeout',
    0x8611: 'following error',
    0x8700: 'SYNC controller error (SYNC lost)',
    0xFF00: 'manufacturer-specific error',
}

#: Error code classes (high byte, then high nibble) -> reason, for unlisted codes.
ERROR_CLASSES = {
    0x10: 'generic error', 0x20: 'current', 0x21: 'current, device input side',
    0x22: 'current inside the device', 0x23: 'current, device output side',
    0x30: 'voltage', 0x31: 'mains voltage', 0x32: 'voltage inside the device',
    0x33: 'output voltage', 0x40: 'temperature', 0x41: 'ambient temperature',
    0x42: 'device temperature', 0x50: 'device hardware', 0x60: 'device software',
    0x61: 'internal software', 0x62: 'user software', 0x63: 'data set',
    0x70: 'additional modules', 0x80: 'monitoring', 0x81: 'communication',
    0x82: 'protocol error', 0x90: 'external error', 0xF0: 'additional functions',
    0xFF: 'device specific',
}

#: Error register 0x1001 bits -> meaning (CiA 301 Table 47).
ERROR_REGISTER_BITS = (
    (0x01, 'generic'), (0x02, 'current'), (0x04, 'voltage'), (0x08, 'temperature'),
    (0x10, 'communication'), (0x20, 'device profile'), (0x80, 'manufacturer'),
)


class EmcyFrameError(ValueError):
    """A malformed EMCY frame."""


@dataclasses.dataclass(frozen=True)
class Emergency:
    """A decoded EMCY frame."""

    code: int
    register: int
    data: bytes = bytes(5)

    @property
    def is_reset(self):
        """Tell whether this is the 'error reset / no error' frame (code 0x0000)."""
        return self.code == ERROR_RESET

    def reason(self):
        """Return a readable reason: code, meaning and the error register's bits."""
        return '0x%04X %s (error register 0x%02X: %s)' % (
            self.code, describe_error_code(self.code), self.register,
            ', '.join(describe_error_register(self.register)) or 'none')


def describe_error_code(code):
    """Return the meaning of an emergency error code, by exact code or by class."""
    if code in ERROR_CODES:
        return ERROR_CODES[code]
    high = code >> 8
    if high in ERROR_CLASSES:
        return ERROR_CLASSES[high] + ' (code not in table)'
    if (high & 0xF0) in ERROR_CLASSES:
        return ERROR_CLASSES[high & 0xF0] + ' (code not in table)'
    return 'unknown error code'


def describe_error_register(register):
    """Return the list of meanings of the bits set in an error register value."""
    return [name for bit, name in ERROR_REGISTER_BITS if register & bit]


def encode_emcy(code, register, data=bytes(5)):
    """Return the 8 data bytes of an EMCY frame."""
    if not 0 <= code <= 0xFFFF or not 0 <= register <= 0xFF or len(data) > 5:
        raise EmcyFrameError('EMCY code must be 0..0xFFFF, register 0..0xFF, '
                             'data at most 5 bytes')
    return EMCY_FRAME.pack(code, register, bytes(data))


def decode_emcy(data):
    """Return the :class:`Emergency` in an EMCY frame's 8 data bytes."""
    if len(data) != EMCY_FRAME.size:
        raise EmcyFrameError('EMCY frame has %d data bytes, expected 8' % len(data))
    code, register, extra = EMCY_FRAME.unpack(bytes(data))
    return Emergency(code, register, extra)
