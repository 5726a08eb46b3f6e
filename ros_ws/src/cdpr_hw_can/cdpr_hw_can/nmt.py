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
CiA 301 network management: NMT states, commands and heartbeat frames.

The heartbeat (NMT error control) frame carries one byte, the producer's NMT
state; the boot-up message is a heartbeat with state 0 (CiA 301 §7.2.8.3.2).
"""

import enum
import struct

from cdpr_hw_can import objects


class NmtState(enum.IntEnum):
    """NMT state as coded in heartbeat frames (CiA 301 Table 53)."""

    BOOT_UP = 0x00
    STOPPED = 0x04
    OPERATIONAL = 0x05
    PRE_OPERATIONAL = 0x7F


class NmtCommand(enum.IntEnum):
    """NMT module control command specifiers."""

    START_REMOTE_NODE = objects.NMT_START_REMOTE_NODE
    STOP_REMOTE_NODE = objects.NMT_STOP_REMOTE_NODE
    ENTER_PRE_OPERATIONAL = objects.NMT_ENTER_PRE_OPERATIONAL
    RESET_NODE = objects.NMT_RESET_NODE
    RESET_COMMUNICATION = objects.NMT_RESET_COMMUNICATION


#: State reached by a node after each NMT command.
STATE_AFTER_COMMAND = {
    NmtCommand.START_REMOTE_NODE: NmtState.OPERATIONAL,
    NmtCommand.STOP_REMOTE_NODE: NmtState.STOPPED,
    NmtCommand.ENTER_PRE_OPERATIONAL: NmtState.PRE_OPERATIONAL,
    NmtCommand.RESET_NODE: NmtState.PRE_OPERATIONAL,
    NmtCommand.RESET_COMMUNICATION: NmtState.PRE_OPERATIONAL,
}

#: NMT module control frame: command specifier, node id (0 = all).
NMT_FRAME = struct.Struct('<BB')


class NmtFrameError(ValueError):
    """A malformed NMT or heartbeat frame."""


def encode_nmt(command, node_id):
    """Return the 2 data bytes of an NMT command to ``node_id`` (0 = all nodes)."""
    command = NmtCommand(command)
    if not 0 <= node_id <= objects.NODE_ID_MAX:
        raise NmtFrameError('NMT node id %r outside 0..127' % (node_id,))
    return NMT_FRAME.pack(command, node_id)


def decode_nmt(data):
    """Return ``(NmtCommand, node_id)`` from the data of an NMT frame."""
    if len(data) != NMT_FRAME.size:
        raise NmtFrameError('NMT frame has %d data bytes, expected 2' % len(data))
    code, node_id = NMT_FRAME.unpack(data)
    try:
        return NmtCommand(code), node_id
    except ValueError:
        raise NmtFrameError('unknown NMT command specifier 0x%02X' % code) from None


def encode_heartbeat(state):
    """Return the 1 data byte of a heartbeat frame for ``state``."""
    return bytes((NmtState(state),))


def decode_heartbeat(data):
    """Return the :class:`NmtState` of a heartbeat frame's data (toggle bit ignored)."""
    if len(data) != 1:
        raise NmtFrameError('heartbeat frame has %d data bytes, expected 1' % len(data))
    try:
        return NmtState(data[0] & 0x7F)
    except ValueError:
        raise NmtFrameError('unknown NMT state 0x%02X in heartbeat' % data[0]) from None
