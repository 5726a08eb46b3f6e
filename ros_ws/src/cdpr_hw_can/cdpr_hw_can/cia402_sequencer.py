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
CiA 402 device control of a set of drives, as the master runs it: pure, one step per cycle.

The drives' states come from their statuswords (0x6041, CiA 402 Table 30, through
:func:`cdpr_hw_can.cia402.state_from_statusword`); the sequencer answers with the
controlword (0x6040, Table 28) each drive gets this cycle, for the sequences of
Fig. 5:

* enable (:attr:`BridgeMode.ENABLING`): per drive the next command of
  :data:`cia402.NEXT_COMMAND_TO_ENABLE` (transitions 2, 3, 4; 12 from QUICK STOP
  ACTIVE), ENABLE OPERATION once there; every drive OPERATION ENABLED within
  ``enable_timeout`` gives :attr:`BridgeMode.ENABLED`, else back to DISABLED;
* torque (ENABLED): ENABLE OPERATION; hold (:attr:`DriveMode.HOLD`): DISABLE
  OPERATION (transition 5, the drive brakes in SWITCHED ON);
* disable (DISABLED): SHUTDOWN (transitions 6, 8: READY TO SWITCH ON);
* fault (the safe state): QUICK STOP (transition 11) to every drive;
* fault reset (RESETTING): per drive in FAULT a rising edge of controlword bit 7
  (one cycle DISABLE VOLTAGE, then FAULT RESET, transition 15), repeated after
  ``enable_timeout`` up to ``fault_reset_retries`` times; DISABLE VOLTAGE to the
  drives already out of FAULT.

No I/O and no clock: the caller passes the time [s] and the statuswords in, sends
the controlwords out, and gets the sequencer's events through ``emit`` (a callable
with the signature of :meth:`cdpr_hw_can.supervision.Supervision.event`; the
reaction to a fault event may call :meth:`Cia402Sequencer.enter_fault` back).
"""

import enum

from cdpr_hardware_interface.hardware_interface import DriveMode
from cdpr_hw_can import cia402
from cdpr_hw_can.events import EventKind, Severity

State = cia402.State

CW_QUICK_STOP = cia402.controlword_for(cia402.Command.QUICK_STOP)
CW_SHUTDOWN = cia402.controlword_for(cia402.Command.SHUTDOWN)
CW_DISABLE_VOLTAGE = cia402.controlword_for(cia402.Command.DISABLE_VOLTAGE)
CW_ENABLE_OPERATION = cia402.controlword_for(cia402.Command.ENABLE_OPERATION)
CW_DISABLE_OPERATION = cia402.controlword_for(cia402.Command.DISABLE_OPERATION)
CW_FAULT_RESET = cia402.controlword_for(cia402.Command.FAULT_RESET)


class BridgeMode(enum.IntEnum):
    """Mode of the drive set as a whole."""

    UNCONFIGURED = 0   # before boot()
    DISABLED = 1       # drives parked (READY_TO_SWITCH_ON), no torque
    ENABLING = 2       # stepping every drive to OPERATION_ENABLED
    ENABLED = 3        # torque control
    FAULT = 4          # safe state: quick stop, waiting for fault_reset()
    RESETTING = 5      # fault reset in progress


def enabling_controlword(state):
    """
    Return the controlword that moves a drive in ``state`` towards OPERATION ENABLED.

    The command of :data:`cia402.NEXT_COMMAND_TO_ENABLE`; ENABLE OPERATION in
    OPERATION ENABLED and in the states the master cannot leave by a command
    (NOT READY TO SWITCH ON, FAULT REACTION ACTIVE) and in FAULT (a fault is
    reset by the fault-reset sequence, never while enabling).
    """
    command = cia402.NEXT_COMMAND_TO_ENABLE.get(state)
    if command is None or command is cia402.Command.FAULT_RESET:
        return CW_ENABLE_OPERATION
    return cia402.controlword_for(command)


#: State -> controlword while enabling (:func:`enabling_controlword`), one lookup per drive.
ENABLING_CONTROLWORD = {state: enabling_controlword(state) for state in State}


class Cia402Sequencer:
    """Device control of ``len(joints)`` CiA 402 drives (module docstring)."""

    def __init__(self, joints, enable_timeout, fault_reset_retries, emit, counters):
        """
        Start UNCONFIGURED, every drive NOT READY TO SWITCH ON, controlword SHUTDOWN.

        Parameters
        ----------
        joints : sequence of str
            Joint name of each drive (in the event messages); n = len(joints).
        enable_timeout : float
            Time [s] an enable, or one fault-reset attempt, may take.
        fault_reset_retries : int
            Fault-reset attempts per drive before FAULT_RESET_FAILED.
        emit : callable
            ``emit(kind, severity, message, k=None, code=0, throttle=False)``: event sink.
        counters : dict
            Shared counters; a statusword of no CiA 402 state counts ``'malformed'``.

        """
        self.joints = tuple(joints)
        self.n = n = len(self.joints)
        self.enable_timeout = float(enable_timeout)
        self.fault_reset_retries = int(fault_reset_retries)
        self._emit = emit
        self.counters = counters
        self.mode = BridgeMode.UNCONFIGURED
        self.command_mode = DriveMode.TORQUE
        #: CiA 402 state of each drive, from its last statusword.
        self.states = [State.NOT_READY_TO_SWITCH_ON] * n
        #: Controlword of each drive for this cycle (reused list).
        self.controlwords = [CW_SHUTDOWN] * n
        self.reset_attempt = [0] * n
        self.reset_started = [0.0] * n
        self.reset_phase = [0] * n      # 0: bit 7 low this cycle; 1: bit 7 high
        self.enable_deadline = 0.0
        self.reset_deadline = 0.0
        self._state_of_statusword = {}
        self._all = {cw: [cw] * n for cw in (CW_QUICK_STOP, CW_SHUTDOWN,
                                             CW_ENABLE_OPERATION, CW_DISABLE_OPERATION)}

    # ------------------------------------------------------------ requests
    def enable(self, now):
        """Start the enable sequence at time ``now`` [s] (checks are the caller's)."""
        if self.mode is not BridgeMode.ENABLED:
            self.mode = BridgeMode.ENABLING
            self.enable_deadline = now + self.enable_timeout
        self.command_mode = DriveMode.TORQUE

    def disable(self):
        """Park every drive (SHUTDOWN) if enabling or enabled; event DISABLED."""
        if self.mode in (BridgeMode.ENABLING, BridgeMode.ENABLED):
            self.mode = BridgeMode.DISABLED
            self._emit(EventKind.DISABLED, Severity.OK, 'drives disabled on request')

    def fault_reset(self, now):
        """Start the fault-reset sequence at time ``now`` [s]: attempt 1 for every drive."""
        for k in range(self.n):
            self.reset_attempt[k] = 1
            self.reset_started[k] = now
            self.reset_phase[k] = 0
        self.reset_deadline = now + self.enable_timeout * self.fault_reset_retries
        self.mode = BridgeMode.RESETTING

    def enter_fault(self):
        """
        Go to the safe state FAULT (quick stop); nothing before boot.

        Returns
        -------
        bool
            True if the mode changed to FAULT now (the caller sends QUICK STOP at once).

        """
        if self.mode is BridgeMode.UNCONFIGURED:
            return False
        was = self.mode
        self.mode = BridgeMode.FAULT
        return was is not BridgeMode.FAULT

    # --------------------------------------------------------------- cycle
    def state_of(self, statusword):
        """Return the :class:`cia402.State` of ``statusword`` (cached; StatuswordError)."""
        state = self._state_of_statusword.get(statusword)
        if state is None:
            state = cia402.state_from_statusword(statusword)
            self._state_of_statusword[statusword] = state
        return state

    def advance(self, now, statuswords, fresh, lost=(), buses_off=()):
        """
        Take this cycle's statuswords and advance the enable or fault-reset sequence.

        Parameters
        ----------
        now : float
            Time [s] of the cycle (same clock as :meth:`enable`, :meth:`fault_reset`).
        statuswords : sequence of int, length n
            Last statusword 0x6041 of each drive.
        fresh : sequence of bool, length n
            True where the statusword arrived this cycle (only those are decoded).
        lost : sequence of str
            Joints without heartbeat (while RESETTING: the reset is not done).
        buses_off : sequence of str
            Buses off (while RESETTING: the reset is not done).

        """
        cache = self._state_of_statusword
        states = self.states
        for k in range(self.n):
            if not fresh[k]:
                continue
            statusword = statuswords[k]
            state = cache.get(statusword)
            if state is None:
                try:
                    state = cia402.state_from_statusword(statusword)
                except cia402.StatuswordError as error:
                    self.counters['malformed'] += 1
                    self._emit(EventKind.MALFORMED_FRAME, Severity.WARN, str(error), k,
                               throttle=True)
                    continue
                cache[statusword] = state
            previous = states[k]
            states[k] = state
            if state is previous:
                continue
            if state is State.FAULT and self.mode is not BridgeMode.RESETTING:
                self._emit(EventKind.DRIVE_FAULT, Severity.ERROR,
                           'drive reports FAULT (statusword 0x%04X)' % statusword, k)
            elif (previous is State.OPERATION_ENABLED and self.mode is BridgeMode.ENABLED
                  and not (state is State.SWITCHED_ON
                           and self.command_mode is DriveMode.HOLD)):
                self._emit(EventKind.DRIVE_FAULT, Severity.ERROR,
                           'drive left OPERATION_ENABLED on its own (now %s)' % state.name, k)
        if self.mode is BridgeMode.ENABLING:
            if all(s is State.OPERATION_ENABLED for s in states):
                self.mode = BridgeMode.ENABLED
                self._emit(EventKind.ENABLED, Severity.OK, 'all drives OPERATION_ENABLED')
            elif now > self.enable_deadline:
                slow = [self.joints[k] for k in range(self.n)
                        if states[k] is not State.OPERATION_ENABLED]
                self.mode = BridgeMode.DISABLED
                self._emit(EventKind.DISABLED, Severity.WARN,
                           'enable timed out after %.1f s: %s not OPERATION_ENABLED'
                           % (self.enable_timeout, slow))
        elif self.mode is BridgeMode.RESETTING:
            self._advance_reset(now, lost, buses_off)

    def _advance_reset(self, now, lost, buses_off):
        done = True
        for k in range(self.n):
            if self.states[k] is not State.FAULT:
                continue
            done = False
            if now - self.reset_started[k] > self.enable_timeout:
                if self.reset_attempt[k] >= self.fault_reset_retries:
                    self.mode = BridgeMode.FAULT
                    self._emit(EventKind.FAULT_RESET_FAILED, Severity.ERROR,
                               'drive still in FAULT after %d reset attempts'
                               % self.reset_attempt[k], k)
                    return
                self.reset_attempt[k] += 1
                self.reset_started[k] = now
                self.reset_phase[k] = 0
        if done and not lost and not buses_off:
            self.mode = BridgeMode.DISABLED
            self._emit(EventKind.FAULT_CLEARED, Severity.OK, 'fault reset done')
        elif done and now > self.reset_deadline:
            self.mode = BridgeMode.FAULT
            self._emit(EventKind.FAULT_RESET_FAILED, Severity.ERROR,
                       'fault reset incomplete after %.1f s: no heartbeat from %s, buses '
                       'off: %s' % (self.enable_timeout * self.fault_reset_retries,
                                    list(lost), list(buses_off)))

    def next_controlwords(self, torque=True):
        """
        Return this cycle's controlword of every drive (the reused list), None before boot.

        ``torque`` False in ENABLED sends DISABLE OPERATION (hold: the drives brake).
        """
        mode = self.mode
        controlwords = self.controlwords
        if mode is BridgeMode.ENABLED:
            controlwords[:] = self._all[CW_ENABLE_OPERATION if torque
                                        else CW_DISABLE_OPERATION]
        elif mode is BridgeMode.ENABLING:
            # While ENABLING the torque goes out too (bumpless, see DriveBridge.write).
            table = ENABLING_CONTROLWORD
            states = self.states
            for k in range(self.n):
                controlwords[k] = table[states[k]]
        elif mode is BridgeMode.RESETTING:
            for k in range(self.n):
                if self.states[k] is State.FAULT:
                    # Rising edge of bit 7: one cycle at 0, then 0x80.
                    controlwords[k] = (CW_DISABLE_VOLTAGE if self.reset_phase[k] == 0
                                       else CW_FAULT_RESET)
                    self.reset_phase[k] = 1
                else:
                    controlwords[k] = CW_DISABLE_VOLTAGE
        elif mode is BridgeMode.FAULT:
            controlwords[:] = self._all[CW_QUICK_STOP]
        elif mode is BridgeMode.DISABLED:
            controlwords[:] = self._all[CW_SHUTDOWN]
        else:
            return None     # not booted: nothing on the bus
        return controlwords

    def set_all(self, controlword):
        """Set the controlword of every drive (quick stop now, outside the cycle)."""
        self.controlwords[:] = [controlword] * self.n
