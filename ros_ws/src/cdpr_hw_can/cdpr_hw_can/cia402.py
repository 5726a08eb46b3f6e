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
CiA 402 drive state machine as data: statusword masks, controlword commands.

Three tables, keyed by :class:`enum.IntEnum` members (never strings):

* :data:`STATUSWORD_PATTERNS` -- state -> (mask, value) of the statusword 0x6041;
* :data:`CONTROLWORD_COMMANDS` -- command -> (mask, value) of the controlword 0x6040
  and the value the master writes;
* :data:`TRANSITIONS` -- (from, to) -> (transition number of CiA 402 Fig. 5, command).

The master (:mod:`cdpr_hw_can.cia402_sequencer`) uses :func:`state_from_statusword` and
:data:`NEXT_COMMAND_TO_ENABLE`; the simulated drive uses :func:`command_from_controlword`
and :func:`next_state`.  Fault reset is the rising edge of controlword bit 7.
"""

import enum


class State(enum.IntEnum):
    """Power drive system states (CiA 402 §6.2)."""

    NOT_READY_TO_SWITCH_ON = 0
    SWITCH_ON_DISABLED = 1
    READY_TO_SWITCH_ON = 2
    SWITCHED_ON = 3
    OPERATION_ENABLED = 4
    QUICK_STOP_ACTIVE = 5
    FAULT_REACTION_ACTIVE = 6
    FAULT = 7


class Command(enum.IntEnum):
    """Device control commands coded in the controlword (CiA 402 Table 28)."""

    SHUTDOWN = 0
    SWITCH_ON = 1
    DISABLE_VOLTAGE = 2
    QUICK_STOP = 3
    DISABLE_OPERATION = 4
    ENABLE_OPERATION = 5
    FAULT_RESET = 6


#: Statusword bit 4: voltage enabled; bit 5: quick stop (0 = quick stop active);
#: bit 7: warning; bit 9: remote; bit 10: target reached.
SW_VOLTAGE_ENABLED = 0x0010
SW_QUICK_STOP = 0x0020
SW_WARNING = 0x0080
SW_REMOTE = 0x0200
SW_TARGET_REACHED = 0x0400

#: Controlword bit 7: fault reset (acts on the rising edge).
CW_FAULT_RESET = 0x0080

#: State -> (mask, value) of the statusword (CiA 402 Table 30).
STATUSWORD_PATTERNS = {
    State.NOT_READY_TO_SWITCH_ON: (0x4F, 0x00),
    State.SWITCH_ON_DISABLED: (0x4F, 0x40),
    State.READY_TO_SWITCH_ON: (0x6F, 0x21),
    State.SWITCHED_ON: (0x6F, 0x23),
    State.OPERATION_ENABLED: (0x6F, 0x27),
    State.QUICK_STOP_ACTIVE: (0x6F, 0x07),
    State.FAULT_REACTION_ACTIVE: (0x4F, 0x0F),
    State.FAULT: (0x4F, 0x08),
}

#: Command -> (mask, value, controlword written by the master) (CiA 402 Table 28).
#: SWITCH_ON and DISABLE_OPERATION share one bit pattern; the current state decides.
CONTROLWORD_COMMANDS = {
    Command.SHUTDOWN: (0x87, 0x06, 0x0006),
    Command.SWITCH_ON: (0x8F, 0x07, 0x0007),
    Command.DISABLE_VOLTAGE: (0x82, 0x00, 0x0000),
    Command.QUICK_STOP: (0x86, 0x02, 0x0002),
    Command.DISABLE_OPERATION: (0x8F, 0x07, 0x0007),
    Command.ENABLE_OPERATION: (0x8F, 0x0F, 0x000F),
    Command.FAULT_RESET: (0x80, 0x80, 0x0080),
}

#: (from, to) -> (transition number, command), CiA 402 Fig. 5 / Table 29.
#: Transitions 0, 1 (power-up), 13 (fault) and 14 (fault reaction done) are
#: automatic and have no command; they are in :data:`AUTOMATIC_TRANSITIONS`.
TRANSITIONS = {
    (State.SWITCH_ON_DISABLED, State.READY_TO_SWITCH_ON): (2, Command.SHUTDOWN),
    (State.READY_TO_SWITCH_ON, State.SWITCHED_ON): (3, Command.SWITCH_ON),
    (State.SWITCHED_ON, State.OPERATION_ENABLED): (4, Command.ENABLE_OPERATION),
    (State.OPERATION_ENABLED, State.SWITCHED_ON): (5, Command.DISABLE_OPERATION),
    (State.SWITCHED_ON, State.READY_TO_SWITCH_ON): (6, Command.SHUTDOWN),
    (State.READY_TO_SWITCH_ON, State.SWITCH_ON_DISABLED): (7, Command.DISABLE_VOLTAGE),
    (State.OPERATION_ENABLED, State.READY_TO_SWITCH_ON): (8, Command.SHUTDOWN),
    (State.OPERATION_ENABLED, State.SWITCH_ON_DISABLED): (9, Command.DISABLE_VOLTAGE),
    (State.SWITCHED_ON, State.SWITCH_ON_DISABLED): (10, Command.DISABLE_VOLTAGE),
    (State.OPERATION_ENABLED, State.QUICK_STOP_ACTIVE): (11, Command.QUICK_STOP),
    (State.QUICK_STOP_ACTIVE, State.SWITCH_ON_DISABLED): (12, Command.DISABLE_VOLTAGE),
    (State.FAULT, State.SWITCH_ON_DISABLED): (15, Command.FAULT_RESET),
    (State.QUICK_STOP_ACTIVE, State.OPERATION_ENABLED): (16, Command.ENABLE_OPERATION),
}

#: Automatic transitions: (from, to) -> transition number.
AUTOMATIC_TRANSITIONS = {
    (State.NOT_READY_TO_SWITCH_ON, State.SWITCH_ON_DISABLED): 1,
    (State.FAULT_REACTION_ACTIVE, State.FAULT): 14,
}

#: Command the master sends, in each state, on the way to OPERATION_ENABLED.
NEXT_COMMAND_TO_ENABLE = {
    State.SWITCH_ON_DISABLED: Command.SHUTDOWN,
    State.READY_TO_SWITCH_ON: Command.SWITCH_ON,
    State.SWITCHED_ON: Command.ENABLE_OPERATION,
    State.QUICK_STOP_ACTIVE: Command.DISABLE_VOLTAGE,
    State.FAULT: Command.FAULT_RESET,
}

#: Statewords of the drive in torque-producing states.
TORQUE_STATES = frozenset((State.OPERATION_ENABLED,))


class StatuswordError(ValueError):
    """A statusword that matches no CiA 402 state."""


def state_from_statusword(statusword):
    """
    Return the :class:`State` coded in a statusword (0x6041).

    Raises
    ------
    StatuswordError
        If the low bits match no state of CiA 402 Table 30.

    """
    for state, (mask, value) in STATUSWORD_PATTERNS.items():
        if statusword & mask == value:
            return state
    raise StatuswordError('statusword 0x%04X matches no CiA 402 state' % statusword)


def statusword_for_state(state, remote=True):
    """Return the statusword a drive in ``state`` reports (bit 4 set when powered)."""
    value = STATUSWORD_PATTERNS[State(state)][1]
    if state in (State.READY_TO_SWITCH_ON, State.SWITCHED_ON, State.OPERATION_ENABLED,
                 State.QUICK_STOP_ACTIVE):
        value |= SW_VOLTAGE_ENABLED
    if remote:
        value |= SW_REMOTE
    return value


def controlword_for(command):
    """Return the controlword value the master writes for ``command``."""
    return CONTROLWORD_COMMANDS[Command(command)][2]


def command_from_controlword(controlword, state):
    """
    Return the :class:`Command` a drive in ``state`` reads from ``controlword``.

    Fault reset (bit 7) is handled by the caller as a rising edge and never
    returned here.  SWITCH_ON and DISABLE_OPERATION share a bit pattern: it is
    DISABLE_OPERATION in OPERATION_ENABLED, SWITCH_ON elsewhere.  Returns None
    for a pattern that is no command.
    """
    controlword &= 0x7F
    for command in (Command.DISABLE_VOLTAGE, Command.QUICK_STOP, Command.SHUTDOWN,
                    Command.ENABLE_OPERATION, Command.SWITCH_ON):
        mask, value, _ = CONTROLWORD_COMMANDS[command]
        if controlword & mask & 0x7F == value:
            if command is Command.SWITCH_ON and state is State.OPERATION_ENABLED:
                return Command.DISABLE_OPERATION
            return command
    return None


#: (state, command) -> next state, derived from :data:`TRANSITIONS`.
NEXT_STATE = {(src, command): dst for (src, dst), (_, command) in TRANSITIONS.items()}
# The commands that pass READY/SWITCHED_ON on the way (CiA 402 allows 'enable
# operation' from READY only through SWITCHED_ON, transitions 3 + 4).
NEXT_STATE[(State.READY_TO_SWITCH_ON, Command.ENABLE_OPERATION)] = State.SWITCHED_ON
NEXT_STATE[(State.SWITCHED_ON, Command.SWITCH_ON)] = State.SWITCHED_ON
NEXT_STATE[(State.READY_TO_SWITCH_ON, Command.QUICK_STOP)] = State.SWITCH_ON_DISABLED
NEXT_STATE[(State.SWITCHED_ON, Command.QUICK_STOP)] = State.SWITCH_ON_DISABLED


def next_state(state, command):
    """Return the state a drive reaches from ``state`` on ``command`` (unchanged if none)."""
    if command is None:
        return state
    return NEXT_STATE.get((State(state), Command(command)), state)
