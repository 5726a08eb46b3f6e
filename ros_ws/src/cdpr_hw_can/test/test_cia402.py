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
"""Consistency of the CiA 402 tables and the drive-side state machine."""

from cdpr_hw_can import cia402
from cdpr_hw_can.cia402 import Command
from cdpr_hw_can.cia402 import State
import pytest


def test_every_statusword_matches_at_most_one_state():
    for statusword in range(0x80):
        matches = [s for s, (mask, value) in cia402.STATUSWORD_PATTERNS.items()
                   if statusword & mask == value]
        assert len(matches) <= 1, (hex(statusword), matches)


def test_statusword_round_trip_with_extra_bits():
    for state in State:
        for extra in (0, cia402.SW_REMOTE, cia402.SW_WARNING | cia402.SW_TARGET_REACHED,
                      0xC000):
            word = cia402.statusword_for_state(state) | extra
            assert cia402.state_from_statusword(word) is state


def test_unknown_statusword_raises():
    with pytest.raises(cia402.StatuswordError, match='0x0001'):
        cia402.state_from_statusword(0x0001)


def test_controlwords_decode_to_their_commands():
    for command, (mask, value, written) in cia402.CONTROLWORD_COMMANDS.items():
        assert written & mask == value
        if command is Command.FAULT_RESET:
            continue
        state = (State.OPERATION_ENABLED if command is Command.DISABLE_OPERATION
                 else State.SWITCHED_ON)
        assert cia402.command_from_controlword(written, state) is command


def test_transitions_table_is_what_the_drive_does():
    numbers = [number for number, _ in cia402.TRANSITIONS.values()]
    assert len(numbers) == len(set(numbers))
    for (src, dst), (_, command) in cia402.TRANSITIONS.items():
        if command is Command.FAULT_RESET:
            continue    # an edge, handled by the drive itself
        decoded = cia402.command_from_controlword(cia402.controlword_for(command), src)
        assert cia402.next_state(src, decoded) is dst, (src, command, dst)


def test_next_command_reaches_operation_enabled_from_every_state():
    for start in cia402.NEXT_COMMAND_TO_ENABLE:
        state = start
        for _ in range(6):
            if state is State.OPERATION_ENABLED:
                break
            command = cia402.NEXT_COMMAND_TO_ENABLE[state]
            if command is Command.FAULT_RESET:
                state = State.SWITCH_ON_DISABLED     # transition 15
            else:
                state = cia402.next_state(state, command)
        assert state is State.OPERATION_ENABLED, start


def test_quick_stop_is_reachable_only_from_operation_enabled():
    assert cia402.next_state(State.OPERATION_ENABLED, Command.QUICK_STOP) is \
        State.QUICK_STOP_ACTIVE
    assert cia402.next_state(State.SWITCHED_ON, Command.QUICK_STOP) is \
        State.SWITCH_ON_DISABLED
    assert cia402.next_state(State.FAULT, Command.ENABLE_OPERATION) is State.FAULT
