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
"""Exact bytes of PDOs, NMT, heartbeat and EMCY frames."""

from cdpr_hw_can import emcy
from cdpr_hw_can import nmt
from cdpr_hw_can import objects as od
from cdpr_hw_can import pdo
import pytest


def test_rpdo1_bytes():
    assert pdo.encode_rpdo1(0x000F, 100) == bytes([0x0F, 0x00, 0x64, 0x00])
    assert pdo.encode_rpdo1(0x0002, -1) == bytes([0x02, 0x00, 0xFF, 0xFF])
    assert pdo.decode_rpdo1(bytes([0x0F, 0x00, 0x18, 0xFC])) == (0x000F, -1000)


def test_tpdo_bytes():
    assert pdo.encode_tpdo1(0x0237, -2) == bytes([0x37, 0x02, 0xFE, 0xFF, 0xFF, 0xFF])
    assert pdo.decode_tpdo1(bytes([0x27, 0x06, 0x00, 0x00, 0x01, 0x00])) == (0x0627, 65536)
    assert pdo.encode_tpdo2(131072) == bytes([0x00, 0x00, 0x02, 0x00])
    with pytest.raises(pdo.PdoLengthError, match='TPDO1 has 5 bytes'):
        pdo.decode_tpdo1(bytes(5))


def test_mapping_entries_and_indices():
    assert [o.mapping_entry for o in pdo.TPDO1.mapped] == [0x60410010, 0x60640020]
    assert pdo.RPDO1.cob_base == 0x200 and pdo.TPDO2.cob_base == 0x280
    assert pdo.TPDO2.communication_index == 0x1801 and pdo.TPDO2.mapping_index == 0x1A01
    assert pdo.RPDO1.mapping_index == 0x1600
    for layout in pdo.DRIVE_PDOS:
        assert layout.size == layout.layout.size <= 8


def test_cob_ids():
    assert od.cob_id(od.COB_TPDO1, 5) == 0x185
    assert od.cob_id(od.COB_HEARTBEAT, 127) == 0x77F
    for bad in (0, 128, -1, 1.0, True):
        with pytest.raises(ValueError, match='1..127'):
            od.cob_id(od.COB_RPDO1, bad)


def test_nmt_and_heartbeat_frames():
    assert nmt.encode_nmt(nmt.NmtCommand.START_REMOTE_NODE, 0) == b'\x01\x00'
    assert nmt.decode_nmt(b'\x81\x07') == (nmt.NmtCommand.RESET_NODE, 7)
    assert nmt.encode_heartbeat(nmt.NmtState.OPERATIONAL) == b'\x05'
    assert nmt.decode_heartbeat(b'\x85') is nmt.NmtState.OPERATIONAL   # toggle bit
    with pytest.raises(nmt.NmtFrameError):
        nmt.decode_heartbeat(b'\x05\x00')
    with pytest.raises(nmt.NmtFrameError, match='0x33'):
        nmt.decode_heartbeat(b'\x33')
    with pytest.raises(nmt.NmtFrameError):
        nmt.decode_nmt(b'\x99\x01')


def test_emcy_round_trip_and_reasons():
    data = emcy.encode_emcy(0x2310, 0x03, b'\x01\x02')
    assert data == bytes([0x10, 0x23, 0x03, 0x01, 0x02, 0x00, 0x00, 0x00])
    decoded = emcy.decode_emcy(data)
    assert decoded.code == 0x2310 and decoded.register == 0x03
    assert 'over-current' in decoded.reason() and 'current' in decoded.reason()
    assert emcy.decode_emcy(bytes(8)).is_reset
    # A code not in the table is described by its class.
    assert 'DC link' not in emcy.describe_error_code(0x3299)
    assert emcy.describe_error_code(0x3299).startswith('voltage inside the device')
    assert emcy.describe_error_code(0xA000) == 'unknown error code'
    with pytest.raises(emcy.EmcyFrameError, match='7 data bytes'):
        emcy.decode_emcy(bytes(7))


def test_emcy_of_an_invalid_pdo_mapping_is_described():
    """The simulated drive's EMCY at an NMT start with an invalid mapping (issue 12)."""
    assert emcy.describe_error_code(0x8200).startswith('protocol error')
    assert emcy.describe_error_code(0x8220) == 'PDO length exceeded'
    reason = emcy.decode_emcy(emcy.encode_emcy(0x8200, 0x11)).reason()
    assert 'PDO mapping' in reason and 'communication' in reason
