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
Supervision of the drives and their buses: NMT error control, EMCY, bus state, events.

Per node, what the master knows of it besides its process data:

* heartbeat consumer (CiA 301 §7.2.8.3.2.2): time and NMT state of the last
  heartbeat (:attr:`Supervision.heartbeat_time`, :attr:`Supervision.nmt_state`);
  none for the consumer time ``heartbeat_timeout`` -> HEARTBEAT_LOST
  (:attr:`Supervision.heartbeat_lost`), and "heartbeat back" when it returns;
  a boot-up message after boot -> DRIVE_REBOOTED (the encoder count restarted:
  ``on_reboot`` drops the calibration); OPERATIONAL -> anything else -> NMT_STATE;
* EMCY consumer (CiA 301 §7.2.7): EMCY or EMCY_RESET, and after an error code
  one expedited SDO upload of the error register 0x1001, sent at once and
  answered within a later cycle (ERROR_REGISTER: its bits, and whether they agree
  with the EMCY's).  No SDO to a node not seen PRE-OPERATIONAL or OPERATIONAL (a
  STOPPED node answers NMT only), nor on a bus that is off; an SDO response nobody
  asked for counts ``unknown``;
* bus state from SocketCAN error frames (linux/can/error.h): bus off (its drives
  are unreachable), error passive, error warning, back to error active.

Every event goes through :meth:`Supervision.event` into the bounded queue; an event
of :data:`events.FAULT_KINDS` with severity ERROR triggers the safe reaction
(``safe_reaction``: quick stop of every drive).  The supervision does not send
process data; its only frame is the SDO request, through ``send``.
"""

import struct

import can
from cdpr_hw_can import emcy
from cdpr_hw_can import nmt
from cdpr_hw_can import objects as od
from cdpr_hw_can.events import Event
from cdpr_hw_can.events import EventKind
from cdpr_hw_can.events import EventQueue
from cdpr_hw_can.events import FAULT_KINDS
from cdpr_hw_can.events import Severity

#: SocketCAN error-frame classes and controller status bits (linux/can/error.h).
CAN_ERR_CRTL = 0x00000004
CAN_ERR_BUSOFF = 0x00000040
CAN_ERR_RESTARTED = 0x00000100
CAN_ERR_CRTL_RX_WARNING = 0x04
CAN_ERR_CRTL_TX_WARNING = 0x08
CAN_ERR_CRTL_RX_PASSIVE = 0x10
CAN_ERR_CRTL_TX_PASSIVE = 0x20
CAN_ERR_CRTL_ACTIVE = 0x40

#: Events of one kind and drive logged at most this often [s] (counters always count).
EVENT_THROTTLE = 1.0

#: Expedited SDO frame: command specifier, index, subindex, 4 data bytes (CiA 301 §7.2.4.3).
SDO_FRAME = struct.Struct('<BHB4s')

#: NMT states in which a node serves SDO (CiA 301 Table 52).
SDO_STATES = (nmt.NmtState.OPERATIONAL, nmt.NmtState.PRE_OPERATIONAL)


#: Expedited SDO upload request of the error register 0x1001 sub 0 (sent after an EMCY).
ERROR_REGISTER_REQUEST = SDO_FRAME.pack(od.SDO_CCS_UPLOAD_INITIATE, od.OD_ERROR_REGISTER, 0,
                                        bytes(4))


class Supervision:
    """Heartbeat, EMCY and bus-state supervision of the drives of a CanConfig."""

    def __init__(self, config, counters, clock, armed, safe_reaction, send, on_reboot,
                 event_queue_length=256):
        """
        Start with no heartbeat seen, no bus off, an empty event queue.

        Parameters
        ----------
        config : CanConfig
            Drives (joint, node id, bus) and ``heartbeat_timeout`` [s].
        counters : dict
            Shared counters (``malformed``, ``unknown``, ``error_frames``).
        clock : callable
            Monotonic clock [s]: heartbeat times and event stamps.
        armed : callable
            ``armed()`` True once the drives are booted: reboots and NMT-state
            changes are faults, heartbeats are checked.
        safe_reaction : callable
            ``safe_reaction()``: called for every fault event (quick stop).
        send : callable
            ``send(k, msg)`` -> bool: send ``msg`` on drive ``k``'s bus, False if it failed.
        on_reboot : callable
            ``on_reboot(k)``: drive ``k`` sent a boot-up message after boot (its
            encoder count restarted: the owner drops the calibration).
        event_queue_length : int
            Capacity of the event queue.

        """
        drives = config.drives
        self.n = n = len(drives)
        self.joints = tuple(d.joint for d in drives)
        self.node_ids = tuple(d.node_id for d in drives)
        self.bus_of = tuple(d.bus for d in drives)
        self.heartbeat_timeout = config.heartbeat_timeout
        self.counters = counters
        self._clock = clock
        self._armed = armed
        self._safe_reaction = safe_reaction
        self._send = send
        self._on_reboot = on_reboot
        self.events = EventQueue(event_queue_length)
        self._last_event = {}
        #: Clock time [s] of each node's last heartbeat (None: never seen).
        self.heartbeat_time = [None] * n
        #: NMT state of each node's last heartbeat (None: never seen).
        self.nmt_state = [None] * n
        #: True while a node's heartbeat is missing for the consumer time.
        self.heartbeat_lost = [False] * n
        #: Names of the buses off.
        self.bus_off = set()
        #: Error register of the EMCY whose 0x1001 read-back is awaited (None: none).
        self.emcy_register = [None] * n
        self._error_register_msgs = [can.Message(
            arbitration_id=od.COB_SDO_RX + d.node_id, data=ERROR_REGISTER_REQUEST,
            is_extended_id=False) for d in drives]

    # -------------------------------------------------------------- events
    def event(self, kind, severity, message, k=None, code=0, throttle=False):
        """
        Queue an event of drive ``k`` (None: of the drive set); fault kinds react.

        ``throttle``: at most one event of this kind and drive per
        :data:`EVENT_THROTTLE` seconds.
        """
        now = self._clock()
        if throttle:
            key = (kind, k)
            last = self._last_event.get(key)
            if last is not None and now - last < EVENT_THROTTLE:
                return
            self._last_event[key] = now
        if k is None:
            event = Event(kind, severity, now, message, code=code)
        else:
            event = Event(kind, severity, now, message, self.bus_of[k], self.node_ids[k],
                          self.joints[k], code)
        self.events.push(event)
        if kind in FAULT_KINDS and severity is Severity.ERROR:
            self._safe_reaction()

    def bus_event(self, kind, severity, message, bus_name, code=0, throttle=False):
        """
        Queue an event of bus ``bus_name`` (no safe reaction: the caller decides).

        Returns
        -------
        bool
            False if throttled (not queued).

        """
        now = self._clock()
        if throttle:
            key = (kind, bus_name)
            if now - self._last_event.get(key, -1e9) < EVENT_THROTTLE:
                return False
            self._last_event[key] = now
        self.events.push(Event(kind, severity, now, message, bus_name, code=code))
        return True

    def malformed(self, k, message):
        """Count a malformed frame of drive ``k`` and queue MALFORMED_FRAME (throttled)."""
        self.counters['malformed'] += 1
        self.event(EventKind.MALFORMED_FRAME, Severity.WARN, message, k, throttle=True)

    # ---------------------------------------------------- NMT error control
    def heard(self, k, now, state=None):
        """Record a heartbeat of node ``k`` at ``now`` [s] outside the cycle (boot)."""
        self.heartbeat_time[k] = now
        if state is not None:
            self.nmt_state[k] = state

    def on_heartbeat_frame(self, k, key, msg, wall):
        """Receive handler of COB-ID 0x700 + node id (heartbeat, boot-up)."""
        self.on_heartbeat(k, msg.data)

    def on_heartbeat(self, k, data):
        """Take the data of one heartbeat frame of drive ``k``."""
        try:
            state = nmt.decode_heartbeat(bytes(data))
        except nmt.NmtFrameError as error:
            self.malformed(k, str(error))
            return
        self.heartbeat_time[k] = self._clock()
        previous = self.nmt_state[k]
        self.nmt_state[k] = state
        if self.heartbeat_lost[k]:
            self.heartbeat_lost[k] = False
            self.event(EventKind.HEARTBEAT_LOST, Severity.OK, 'heartbeat back', k)
        if state is nmt.NmtState.BOOT_UP:
            if self._armed():
                self.event(EventKind.DRIVE_REBOOTED, Severity.ERROR,
                           'drive rebooted: its encoder count restarted', k)
                self._on_reboot(k)
        elif (state is not nmt.NmtState.OPERATIONAL and previous is nmt.NmtState.OPERATIONAL
              and self._armed()):
            self.event(EventKind.NMT_STATE, Severity.ERROR,
                       'drive left NMT OPERATIONAL (now %s)' % state.name, k)

    def check_heartbeats(self, now):
        """Heartbeat consumer: HEARTBEAT_LOST for each node silent longer than the timeout."""
        timeout = self.heartbeat_timeout
        for k in range(self.n):
            seen = self.heartbeat_time[k]
            if not self.heartbeat_lost[k] and seen is not None and now - seen > timeout:
                self.heartbeat_lost[k] = True
                self.event(EventKind.HEARTBEAT_LOST, Severity.ERROR,
                           'no heartbeat for %.0f ms (consumer time %.0f ms)'
                           % (1e3 * (now - seen), 1e3 * timeout), k)

    def recheck_heartbeats(self, now):
        """Recompute which nodes are lost at ``now`` (before a fault reset), no events."""
        timeout = self.heartbeat_timeout
        self.heartbeat_lost = [self.heartbeat_time[k] is None
                               or now - self.heartbeat_time[k] > timeout
                               for k in range(self.n)]

    def lost_joints(self):
        """Return the joints whose heartbeat is lost."""
        return [self.joints[k] for k in range(self.n) if self.heartbeat_lost[k]]

    def not_operational_joints(self):
        """Return the joints whose last heartbeat was not NMT OPERATIONAL."""
        return [self.joints[k] for k in range(self.n)
                if self.nmt_state[k] is not nmt.NmtState.OPERATIONAL]

    # --------------------------------------------------------------- EMCY
    def on_emcy_frame(self, k, key, msg, wall):
        """Receive handler of COB-ID 0x80 + node id (EMCY)."""
        self.on_emcy(k, msg.data)

    def on_emcy(self, k, data):
        """Take the data of one EMCY frame of drive ``k``; read 0x1001 after an error."""
        try:
            emergency = emcy.decode_emcy(bytes(data))
        except emcy.EmcyFrameError as error:
            self.malformed(k, str(error))
            return
        if emergency.is_reset:
            self.event(EventKind.EMCY_RESET, Severity.OK, 'EMCY: ' + emergency.reason(), k)
        else:
            self.event(EventKind.EMCY, Severity.ERROR, 'EMCY: ' + emergency.reason(), k,
                       emergency.code)
            self.read_error_register(k, emergency.register)

    def read_error_register(self, k, emcy_register):
        """Send the SDO upload request of 0x1001 to drive ``k`` (answer in a later read)."""
        if self.nmt_state[k] not in SDO_STATES:
            return      # STOPPED (or unknown): SDO not allowed
        if self.bus_of[k] in self.bus_off:
            return
        self.emcy_register[k] = emcy_register
        if not self._send(k, self._error_register_msgs[k]):
            self.emcy_register[k] = None

    def on_sdo_response(self, k, key, msg, wall):
        """Receive handler of COB-ID 0x580 + node id: the answer of the 0x1001 read."""
        expected = self.emcy_register[k]
        data = msg.data
        if expected is None or len(data) != 8:
            self.counters['unknown'] += 1
            return
        command, index, subindex, payload = SDO_FRAME.unpack(bytes(data))
        if (index, subindex) != (od.OD_ERROR_REGISTER, 0):
            self.counters['unknown'] += 1
            return
        self.emcy_register[k] = None
        if command == od.SDO_ABORT:
            self.event(EventKind.ERROR_REGISTER, Severity.WARN,
                       'error register 0x1001 not readable after the EMCY: SDO abort '
                       '0x%08X' % struct.unpack('<I', payload)[0], k)
            return
        if command & 0xE0 != od.SDO_SCS_UPLOAD_INITIATE or not command & od.SDO_EXPEDITED:
            self.counters['malformed'] += 1
            return
        register = payload[0]
        bits = ', '.join(emcy.describe_error_register(register)) or 'none'
        if register == expected:
            message = ('error register 0x1001 = 0x%02X (%s), as the EMCY said'
                       % (register, bits))
        else:
            message = ('error register 0x1001 = 0x%02X (%s), the EMCY said 0x%02X'
                       % (register, bits, expected))
        self.event(EventKind.ERROR_REGISTER, Severity.WARN if register else Severity.OK,
                   message, k, register)

    # ---------------------------------------------------------- bus state
    def on_error_frame(self, bus_name, msg):
        """Take one SocketCAN error frame of ``bus_name``: bus off, passive, warning, active."""
        self.counters['error_frames'] += 1
        cls = msg.arbitration_id
        status = msg.data[1] if len(msg.data) > 1 else 0
        if cls & CAN_ERR_BUSOFF:
            self.bus_off.add(bus_name)
            self.bus_event(EventKind.BUS_OFF, Severity.ERROR,
                           'bus off: its drives are unreachable', bus_name, cls)
            self._safe_reaction()
        elif cls & CAN_ERR_RESTARTED or (cls & CAN_ERR_CRTL and status & CAN_ERR_CRTL_ACTIVE):
            self.bus_off.discard(bus_name)
            self.bus_event(EventKind.BUS_RECOVERED, Severity.OK,
                           'CAN controller back to error active', bus_name, cls)
        elif cls & CAN_ERR_CRTL and status & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE):
            self.bus_event(EventKind.BUS_ERROR_PASSIVE, Severity.WARN,
                           'CAN controller error passive (check termination and wiring)',
                           bus_name, cls)
        elif cls & CAN_ERR_CRTL and status & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING):
            self.bus_event(EventKind.BUS_ERROR_WARNING, Severity.WARN,
                           'CAN error counters above the warning limit', bus_name, cls)
