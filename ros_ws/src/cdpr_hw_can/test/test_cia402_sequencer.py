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
The pure CiA 402 sequencer on its own, against the state table of CiA 402 Fig. 5.

No bus and no clock: each test plays the drives with the transitions of
:data:`cia402.TRANSITIONS` (a drive takes a controlword only along an edge of
Fig. 5, fault reset on the rising edge of bit 7) and checks the controlwords the
sequencer answers with, the transition numbers they cause, the mode and events.
"""

from cdpr_hardware_interface.hardware_interface import DriveMode
from cdpr_hw_can import cia402
from cdpr_hw_can.cia402 import State
from cdpr_hw_can.cia402_sequencer import BridgeMode, Cia402Sequencer
from cdpr_hw_can.events import EventKind, FAULT_KINDS, Severity
import pytest

JOINTS = ('cable_a', 'cable_b')
ENABLE_TIMEOUT = 0.5      # [s]
RETRIES = 3
PERIOD = 1e-3             # [s]

#: Controlwords written for each command, CiA 402 Table 28 (transcribed, not computed).
SHUTDOWN, SWITCH_ON, ENABLE_OPERATION = 0x0006, 0x0007, 0x000F
DISABLE_VOLTAGE, QUICK_STOP, DISABLE_OPERATION, FAULT_RESET = 0x0000, 0x0002, 0x0007, 0x0080

#: Statuswords of CiA 402 Table 30 (low byte, bit 4 voltage enabled, bit 9 remote).
STATUSWORD = {
    State.NOT_READY_TO_SWITCH_ON: 0x0200,
    State.SWITCH_ON_DISABLED: 0x0240,
    State.READY_TO_SWITCH_ON: 0x0231,
    State.SWITCHED_ON: 0x0233,
    State.OPERATION_ENABLED: 0x0237,
    State.QUICK_STOP_ACTIVE: 0x0217,
    State.FAULT_REACTION_ACTIVE: 0x021F,
    State.FAULT: 0x0208,
}


class Sink:
    """Event sink of the sequencer; with ``react`` a fault event enters FAULT (as the bridge)."""

    def __init__(self, react=False):
        self.events = []
        self.react = react
        self.sequencer = None

    def __call__(self, kind, severity, message, k=None, code=0, throttle=False):
        self.events.append((kind, severity, message, k))
        if self.react and kind in FAULT_KINDS and severity is Severity.ERROR:
            self.sequencer.enter_fault()

    def kinds(self):
        return [event[0] for event in self.events]


class Drives:
    """Drives that follow CiA 402 Fig. 5: one table transition per controlword."""

    def __init__(self, states):
        self.states = list(states)
        self.previous_cw = [0] * len(self.states)
        self.transitions = [[] for _ in self.states]

    def take(self, controlwords):
        for k, controlword in enumerate(controlwords):
            state = self.states[k]
            rising = controlword & FAULT_RESET and not self.previous_cw[k] & FAULT_RESET
            self.previous_cw[k] = controlword
            if state is State.FAULT:
                if rising:
                    self._go(k, State.SWITCH_ON_DISABLED)
                continue
            command = cia402.command_from_controlword(controlword, state)
            for (src, dst), (_, table_command) in cia402.TRANSITIONS.items():
                if src is state and table_command is command:
                    self._go(k, dst)
                    break

    def _go(self, k, dst):
        self.transitions[k].append(cia402.TRANSITIONS[(self.states[k], dst)][0])
        self.states[k] = dst

    def statuswords(self):
        return [STATUSWORD[state] for state in self.states]


def sequencer(mode=BridgeMode.DISABLED, react=False):
    """Return (sequencer, sink, counters) in ``mode``."""
    sink = Sink(react)
    counters = {'malformed': 0}
    seq = Cia402Sequencer(JOINTS, ENABLE_TIMEOUT, RETRIES, sink, counters)
    sink.sequencer = seq
    seq.mode = mode
    return seq, sink, counters


def run(seq, drives, now, cycles, torque=True, **advance):
    """Cycles of: statuswords in (all fresh), controlwords out; return the times and cws."""
    sent = []
    for _ in range(cycles):
        seq.advance(now, drives.statuswords(), [True] * len(JOINTS), **advance)
        controlwords = seq.next_controlwords(torque)
        sent.append(list(controlwords) if controlwords is not None else None)
        if controlwords is not None:
            drives.take(controlwords)
        now += PERIOD
    return now, sent


def test_statuswords_of_table_30_give_their_states():
    seq, _, _ = sequencer()
    for state, statusword in STATUSWORD.items():
        assert seq.state_of(statusword) is state
        assert seq.state_of(statusword | 0x0080 | 0x0400) is state   # warning, target reached


@pytest.mark.parametrize('start, path', [
    (State.SWITCH_ON_DISABLED, [2, 3, 4]),
    (State.READY_TO_SWITCH_ON, [3, 4]),
    (State.SWITCHED_ON, [4]),
    (State.OPERATION_ENABLED, []),
    (State.QUICK_STOP_ACTIVE, [12, 2, 3, 4]),
])
def test_enable_follows_fig_5_to_operation_enabled(start, path):
    seq, sink, _ = sequencer()
    drives = Drives([start] * len(JOINTS))
    seq.enable(0.0)
    assert seq.mode is BridgeMode.ENABLING
    run(seq, drives, 0.0, len(path) + 1)
    assert drives.transitions == [path] * len(JOINTS)
    assert seq.mode is BridgeMode.ENABLED
    assert sink.kinds() == [EventKind.ENABLED]
    assert seq.next_controlwords(True) == [ENABLE_OPERATION] * len(JOINTS)


def test_enabling_controlwords_are_table_28_values():
    seq, _, _ = sequencer(BridgeMode.ENABLING)
    expected = {State.SWITCH_ON_DISABLED: SHUTDOWN, State.READY_TO_SWITCH_ON: SWITCH_ON,
                State.SWITCHED_ON: ENABLE_OPERATION, State.OPERATION_ENABLED: ENABLE_OPERATION,
                State.QUICK_STOP_ACTIVE: DISABLE_VOLTAGE,
                # No command leaves these: the sequence waits (fault: fault_reset()).
                State.NOT_READY_TO_SWITCH_ON: ENABLE_OPERATION,
                State.FAULT_REACTION_ACTIVE: ENABLE_OPERATION, State.FAULT: ENABLE_OPERATION}
    for state, controlword in expected.items():
        seq.states[:] = [state] * len(JOINTS)
        assert seq.next_controlwords(True) == [controlword] * len(JOINTS), state.name


def test_enable_times_out_to_disabled_naming_the_slow_drive():
    seq, sink, _ = sequencer()
    drives = Drives([State.SWITCH_ON_DISABLED, State.NOT_READY_TO_SWITCH_ON])
    seq.enable(10.0)
    run(seq, drives, 10.0, 5)
    assert seq.mode is BridgeMode.ENABLING and not sink.events      # before the deadline
    assert drives.states == [State.OPERATION_ENABLED, State.NOT_READY_TO_SWITCH_ON]
    seq.advance(10.0 + ENABLE_TIMEOUT + PERIOD, drives.statuswords(), [True, True])
    assert seq.mode is BridgeMode.DISABLED
    (kind, severity, message, _), = sink.events
    assert kind is EventKind.DISABLED and severity is Severity.WARN
    assert message == "enable timed out after 0.5 s: ['cable_b'] not OPERATION_ENABLED"


def test_disable_shuts_down_transition_8_and_hold_disables_operation_transition_5():
    seq, sink, _ = sequencer()
    drives = Drives([State.SWITCHED_ON] * len(JOINTS))
    seq.enable(0.0)
    now, _ = run(seq, drives, 0.0, 2)
    assert seq.mode is BridgeMode.ENABLED
    seq.command_mode = DriveMode.HOLD
    now, sent = run(seq, drives, now, 2, torque=False)
    assert sent[0] == [DISABLE_OPERATION] * len(JOINTS)
    assert drives.transitions[0] == [4, 5] and drives.states[0] is State.SWITCHED_ON
    assert EventKind.DRIVE_FAULT not in sink.kinds()      # hold: SWITCHED_ON expected
    seq.command_mode = DriveMode.TORQUE
    now, _ = run(seq, drives, now, 2)
    assert drives.transitions[0] == [4, 5, 4]
    seq.disable()
    assert seq.mode is BridgeMode.DISABLED and sink.kinds()[-1] is EventKind.DISABLED
    now, sent = run(seq, drives, now, 2)
    assert sent[0] == [SHUTDOWN] * len(JOINTS)
    assert drives.transitions[0] == [4, 5, 4, 8]
    assert drives.states == [State.READY_TO_SWITCH_ON] * len(JOINTS)


def test_drive_leaving_operation_enabled_in_torque_mode_is_a_fault():
    seq, sink, _ = sequencer(react=True)
    drives = Drives([State.SWITCHED_ON] * len(JOINTS))
    seq.enable(0.0)
    now, _ = run(seq, drives, 0.0, 2)
    # Both drives drop out in the same cycle; the first fault event makes the
    # safe reaction, so the second drive's exit is not a second fault.
    statuswords = [STATUSWORD[State.SWITCH_ON_DISABLED], STATUSWORD[State.SWITCHED_ON]]
    seq.advance(now, statuswords, [True, True])
    faults = [e for e in sink.events if e[0] is EventKind.DRIVE_FAULT]
    assert [(e[3], e[2]) for e in faults] == [
        (0, 'drive left OPERATION_ENABLED on its own (now SWITCH_ON_DISABLED)')]
    assert seq.mode is BridgeMode.FAULT
    assert seq.next_controlwords(True) == [QUICK_STOP] * len(JOINTS)
    drives.states = [State.OPERATION_ENABLED] * len(JOINTS)
    drives.take(seq.controlwords)
    assert drives.transitions[0][-1] == 11 and drives.states[0] is State.QUICK_STOP_ACTIVE


def test_fault_reported_while_enabling_is_a_fault():
    seq, sink, _ = sequencer(react=True)
    seq.enable(0.0)
    seq.advance(0.0, [STATUSWORD[State.FAULT], STATUSWORD[State.SWITCHED_ON]], [True, True])
    assert sink.events[0][:2] == (EventKind.DRIVE_FAULT, Severity.ERROR)
    assert sink.events[0][2] == 'drive reports FAULT (statusword 0x0208)'
    assert seq.mode is BridgeMode.FAULT


def test_fault_reset_is_a_rising_edge_of_bit_7_transition_15():
    seq, sink, _ = sequencer(BridgeMode.FAULT)
    drives = Drives([State.FAULT, State.QUICK_STOP_ACTIVE])
    seq.states[:] = drives.states
    seq.fault_reset(0.0)
    assert seq.mode is BridgeMode.RESETTING
    now, sent = run(seq, drives, 0.0, 2)
    assert [cw[0] for cw in sent] == [DISABLE_VOLTAGE, FAULT_RESET]
    assert [cw[1] for cw in sent] == [DISABLE_VOLTAGE] * 2     # not in FAULT: 12
    assert drives.transitions == [[15], [12]]
    assert seq.mode is BridgeMode.RESETTING and not sink.events
    seq.advance(now, drives.statuswords(), [True, True])
    assert seq.mode is BridgeMode.DISABLED
    assert sink.kinds() == [EventKind.FAULT_CLEARED]


def test_fault_reset_retries_then_fails():
    seq, sink, _ = sequencer(BridgeMode.FAULT)
    seq.states[:] = [State.FAULT, State.SWITCH_ON_DISABLED]
    stuck = [STATUSWORD[State.FAULT], STATUSWORD[State.SWITCH_ON_DISABLED]]
    seq.fault_reset(0.0)
    edges, now = [], 0.0
    while seq.mode is BridgeMode.RESETTING and now < 10.0:
        seq.advance(now, stuck, [True, True])
        controlwords = seq.next_controlwords()
        if controlwords is not None and seq.mode is BridgeMode.RESETTING:
            edges.append(controlwords[0])
        now += 0.1
    # One rising edge per attempt (0x0000 then 0x0080), a new attempt each enable_timeout.
    rising = [i for i in range(1, len(edges))
              if edges[i] == FAULT_RESET and edges[i - 1] == DISABLE_VOLTAGE]
    assert len(rising) == RETRIES
    assert seq.mode is BridgeMode.FAULT
    assert sink.events[-1][:2] == (EventKind.FAULT_RESET_FAILED, Severity.ERROR)
    assert sink.events[-1][2] == 'drive still in FAULT after %d reset attempts' % RETRIES
    assert sink.events[-1][3] == 0
    assert RETRIES * ENABLE_TIMEOUT < now < (RETRIES + 1) * ENABLE_TIMEOUT


def test_fault_reset_waits_for_lost_drives_and_buses():
    seq, sink, _ = sequencer(BridgeMode.FAULT)
    seq.states[:] = [State.SWITCH_ON_DISABLED] * len(JOINTS)
    sw = [STATUSWORD[State.SWITCH_ON_DISABLED]] * len(JOINTS)
    seq.fault_reset(0.0)
    seq.advance(0.1, sw, [True, True], lost=['cable_b'], buses_off=['can1'])
    assert seq.mode is BridgeMode.RESETTING and not sink.events
    deadline = ENABLE_TIMEOUT * RETRIES
    seq.advance(deadline + 0.1, sw, [True, True], lost=['cable_b'], buses_off=['can1'])
    assert seq.mode is BridgeMode.FAULT
    assert sink.events[-1][2] == ('fault reset incomplete after 1.5 s: no heartbeat from '
                                  "['cable_b'], buses off: ['can1']")
    seq.fault_reset(2.0)
    seq.advance(2.1, sw, [True, True])
    assert seq.mode is BridgeMode.DISABLED and sink.kinds()[-1] is EventKind.FAULT_CLEARED


def test_statusword_of_no_state_is_counted_and_keeps_the_state():
    seq, sink, counters = sequencer()
    seq.states[:] = [State.SWITCHED_ON] * len(JOINTS)
    seq.advance(0.0, [0x0001, STATUSWORD[State.SWITCHED_ON]], [True, True])
    assert counters['malformed'] == 1
    assert sink.events[0][:2] == (EventKind.MALFORMED_FRAME, Severity.WARN)
    assert '0x0001' in sink.events[0][2]
    assert seq.states == [State.SWITCHED_ON] * len(JOINTS)


def test_only_fresh_statuswords_are_taken():
    seq, _, _ = sequencer()
    seq.advance(0.0, [STATUSWORD[State.FAULT], STATUSWORD[State.SWITCHED_ON]], [False, True])
    assert seq.states == [State.NOT_READY_TO_SWITCH_ON, State.SWITCHED_ON]


def test_enter_fault_and_unconfigured():
    seq, _, _ = sequencer(BridgeMode.UNCONFIGURED)
    assert seq.next_controlwords() is None          # nothing on the bus before boot
    assert seq.enter_fault() is False and seq.mode is BridgeMode.UNCONFIGURED
    seq.mode = BridgeMode.ENABLED
    assert seq.enter_fault() is True
    assert seq.enter_fault() is False                # already FAULT: no second quick stop
    assert seq.next_controlwords() == [QUICK_STOP] * len(JOINTS)
