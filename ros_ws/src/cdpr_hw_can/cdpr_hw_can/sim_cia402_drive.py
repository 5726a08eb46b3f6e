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
A simulated CiA 402 servo drive: object dictionary, SDO server, NMT, PDOs, EMCY.

The object dictionary is the EDS :data:`cdpr_hw_can.eds.SIM_DRIVE_EDS`
(CiA 306): objects, data types, access, PDO mapping flags and default values.

The drive behaves on the bus like the real ones as far as the bridge can
tell: expedited SDO upload/download of its object dictionary, NMT commands and
heartbeat producer, PDO mapping written by SDO and applied at NMT start,
synchronous TPDOs on SYNC, RPDO1 with controlword and target torque, the CiA
402 state machine of :mod:`cdpr_hw_can.cia402`, an RPDO timeout, and EMCY
frames.  It has no physics: :class:`cdpr_hw_can.sim_can_robot.SimCanRobot`
gives it the winch angle and velocity at each SYNC and takes its torque.

Fault injection: :meth:`SimCia402Drive.inject_fault` (EMCY + FAULT),
:attr:`SimCia402Drive.heartbeat_enabled` (lost heartbeat), :attr:`SimCia402Drive.silent`
(drive gone), :attr:`SimCia402Drive.stuck_fault` (fault reset refused),
:meth:`SimCia402Drive.drop_tpdos`, :meth:`SimCia402Drive.corrupt_tpdo_length`.
Frames are sent through a ``send(arbitration_id, data)`` callable.

An NMT start while a PDO mapping is invalid (an object that cannot be
mapped, such as the unwritten entry 0x00000000, more than 4 entries, or more
than 64 bits) leaves the drive in PRE-OPERATIONAL without PDOs and sends an
EMCY: :data:`EMCY_PDO_MAPPING` (0x8200, protocol error) for an entry, or
:data:`EMCY_PDO_LENGTH_EXCEEDED` (0x8220) for the length, error register 0x11
(generic, communication).  Extended (29-bit) frames are ignored: CANopen
objects are 11-bit frames.

CiA 301 / 402 as real drives speak it:

* NMT STOPPED: only NMT commands are processed and only the heartbeat is sent
  (no SDO answer, no PDO, no EMCY).
* Reset communication restores the communication area 0x1000..0x1FFF to its
  power-on values (0x1017, PDO parameters, ...), reset node and power-on every
  object (0x6060, 0x6072, ...).  The error register 0x1001 is a status: it is
  kept on reset communication, cleared on reset node.
* 0x1018 identity (vendor id, product code, revision, serial number) and
  0x6502 supported drive modes (CSP, CSV, CST).
* SDO abort codes (CiA 301 Table 22): 0x06020000 object does not exist,
  0x06090011 sub-index does not exist (of an existing object), 0x06010002
  read-only, 0x06070010 wrong length, 0x06090030 value range, 0x08000022
  mapping written in OPERATIONAL, and for PDO mappings written by SDO
  0x06040041 (object cannot be mapped: unknown, wrong length, or read-only
  such as 0x6041 in an RPDO), 0x06040042 (more than 4 objects or 64 bits) and
  0x06040043 (sub-index 0 = N with an empty entry among 1..N: the number of
  objects is incompatible with the entries).  A client's abort transfer
  (command specifier 4) is not answered.
* 0x1001 error register: the register of the last EMCY sent; the EMCY "error
  reset" (after a fault reset) clears it.
"""

import struct

from cdpr_hw_can import cia402
from cdpr_hw_can import eds as eds_file
from cdpr_hw_can import emcy
from cdpr_hw_can import nmt
from cdpr_hw_can import objects as od
import numpy as np

State = cia402.State

#: The modes of operation 0x6060 accepts (CSP, CSV, CST; 0x6502 of the EDS says so).
_MODES = (od.MODE_CYCLIC_SYNC_POSITION, od.MODE_CYCLIC_SYNC_VELOCITY,
          od.MODE_CYCLIC_SYNC_TORQUE)

#: EMCY codes of an invalid PDO mapping at NMT start (CiA 301 Table 21).
EMCY_PDO_MAPPING = 0x8200            # protocol error: an entry that cannot be mapped
EMCY_PDO_LENGTH_EXCEEDED = 0x8220    # PDO length exceeded: more than 64 bits
EMCY_REGISTER_COMMUNICATION = 0x11   # error register 0x1001: generic + communication
PDO_MAX_BITS = 64
PDO_MAX_ENTRIES = 4

_SDO = struct.Struct('<BHB4s')
_U32 = struct.Struct('<I')


class _PdoMappingError(ValueError):
    """An invalid PDO mapping found at NMT start; ``code`` is the EMCY error code."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


class SimCia402Drive:
    """One simulated drive with node id ``node_id`` (see the module docstring)."""

    def __init__(self, node_id, send, rated_torque, counts_per_rev, gear_ratio=1.0,
                 sign=1, rpdo_timeout_syncs=20, eds=eds_file.SIM_DRIVE_EDS, vendor_id=None,
                 product_code=None, revision=None, serial_number=None):
        """
        Create a drive in NMT PRE-OPERATIONAL, CiA 402 SWITCH_ON_DISABLED.

        Parameters
        ----------
        node_id : int
            CANopen node id, 1..127.
        send : callable
            ``send(arbitration_id, data)`` puts a frame on the drive's bus.
        rated_torque : float
            Motor rated torque [N m] (0x6076 holds it in mN m).
        counts_per_rev : int
            Encoder increments per motor revolution.
        gear_ratio : float
            Motor revolutions per winch revolution.
        sign : int
            +1 / -1: direction of the motor relative to paying cable out.
        rpdo_timeout_syncs : int
            SYNCs without RPDO1 in OPERATION_ENABLED before an RPDO-timeout fault.
        eds : str
            EDS (CiA 306) the drive answers from: its objects, types, access,
            PDO mapping flags and default values.
        vendor_id, product_code, revision, serial_number : int, optional
            Identity object 0x1018 sub 1..4 instead of the EDS's (a drive of
            another identity); the serial number defaults to the node id.

        """
        od.cob_id(0, node_id)
        self.node_id = node_id
        self._send = send
        self.rated_torque = float(rated_torque)
        self.counts_per_rev = int(counts_per_rev)
        self.gear_ratio = float(gear_ratio)
        self.sign = int(sign)
        self.rpdo_timeout_syncs = int(rpdo_timeout_syncs)
        self.eds = eds
        self.objects = objects = eds_file.entries(eds, node_id)
        self._indices = frozenset(index for index, _ in objects)
        # Objects that may be mapped -> struct format character: readable ones in
        # TPDOs, writable ones in RPDOs (CiA 301 §7.4.7.1).
        mappable = {(e.index, e.subindex, e.bits): e.fmt[1] for e in objects.values()
                    if e.pdo_mappable}
        self._mappable = {
            True: {key: code for key, code in mappable.items() if objects[key[:2]].writable},
            False: {key: code for key, code in mappable.items() if objects[key[:2]].readable}}
        self.values = {key: entry.default for key, entry in objects.items()}
        self.values[(od.OD_MOTOR_RATED_TORQUE, 0)] = int(round(self.rated_torque * 1000))
        identity = (vendor_id, product_code, revision,
                    node_id if serial_number is None else serial_number)
        for sub, value in enumerate(identity, start=od.IDENTITY_SUB_VENDOR_ID):
            if value is not None:
                self.values[(od.OD_IDENTITY, sub)] = value
        self._defaults = dict(self.values)    # restored by reset communication / node
        self.nmt_state = nmt.NmtState.PRE_OPERATIONAL
        self.state = State.SWITCH_ON_DISABLED
        self.heartbeat_enabled = True
        self.silent = False
        self.stuck_fault = False  # fault reset refused (a fault that persists)
        self.angle = 0.0          # winch angle [rad] given by the plant
        self.velocity = 0.0       # winch angular velocity [rad/s]
        self._angle0 = None       # angle at power-up: the encoder is relative
        self._last_controlword = 0
        self._syncs_without_rpdo = 0
        self._drop_tpdos = 0
        self._corrupt_tpdos = 0
        self._rpdos = {}
        self._tpdos = []
        self._next_heartbeat = 0.0
        self.rpdo_count = 0
        self.sync_count = 0
        self.last_rpdo_time = None
        self.sdo_requests = 0
        self.ignored_frames = 0         # extended frames: not CANopen objects
        self.mapping_error = None       # why the last NMT start was refused

    # ----------------------------------------------------------------- values
    @property
    def controlword(self):
        """Return the last controlword received."""
        return self.values[(od.OD_CONTROLWORD, 0)]

    @property
    def statusword(self):
        """Return the statusword of the current state."""
        return cia402.statusword_for_state(self.state)

    @property
    def torque_enabled(self):
        """Tell whether the drive produces the commanded torque (OPERATION_ENABLED, CST)."""
        return (self.state is State.OPERATION_ENABLED
                and self.nmt_state is nmt.NmtState.OPERATIONAL
                and self.values[(od.OD_MODES_OF_OPERATION, 0)] == od.MODE_CYCLIC_SYNC_TORQUE)

    @property
    def winch_torque(self):
        """Return the winch torque [N m] the drive applies (0 unless torque_enabled)."""
        if not self.torque_enabled:
            return 0.0
        permille = self.values[(od.OD_TARGET_TORQUE, 0)]
        limit = self.values[(od.OD_MAX_TORQUE, 0)]
        permille = min(max(permille, -limit), limit)
        return self.sign * permille * 1e-3 * self.rated_torque * self.gear_ratio

    def position_counts(self):
        """Return the position actual value 0x6064 [increments] (relative to power-up)."""
        if self._angle0 is None:
            self._angle0 = self.angle
        turns = (self.angle - self._angle0) * self.gear_ratio / (2.0 * np.pi)
        return int(np.floor(self.sign * turns * self.counts_per_rev + 0.5))

    def velocity_counts(self):
        """Return the velocity actual value 0x606C [increments/s]."""
        return int(round(self.sign * self.velocity * self.gear_ratio
                         * self.counts_per_rev / (2.0 * np.pi)))

    def _refresh_actuals(self):
        self.values[(od.OD_STATUSWORD, 0)] = self.statusword
        self.values[(od.OD_POSITION_ACTUAL_VALUE, 0)] = self.position_counts()
        self.values[(od.OD_VELOCITY_ACTUAL_VALUE, 0)] = self.velocity_counts()
        self.values[(od.OD_MODES_OF_OPERATION_DISPLAY, 0)] = self.values[
            (od.OD_MODES_OF_OPERATION, 0)]
        rated = self.rated_torque * self.gear_ratio
        self.values[(od.OD_TORQUE_ACTUAL_VALUE, 0)] = int(round(
            self.sign * self.winch_torque / rated * 1000.0))

    # --------------------------------------------------------------- frames
    def on_frame(self, arbitration_id, data, now, is_extended_id=False):
        """
        Handle one received frame (SYNC, NMT, RPDO, SDO); ``now`` [s].

        Extended (29-bit) frames are counted in :attr:`ignored_frames` and
        otherwise ignored.  In NMT STOPPED only NMT commands are processed (CiA
        301 §7.3.2.2.4.4: no SDO, SYNC, PDO or EMCY; the heartbeat goes on).
        """
        if self.silent:
            return
        if is_extended_id:
            self.ignored_frames += 1
            return
        if arbitration_id == od.COB_NMT:
            self._on_nmt(data)
        elif self.nmt_state is nmt.NmtState.STOPPED:
            return
        elif arbitration_id == od.COB_SYNC:
            self._on_sync()
        elif arbitration_id == od.COB_SDO_RX + self.node_id:
            self._on_sdo(bytes(data))
        elif arbitration_id in self._rpdos:
            self._on_rpdo(arbitration_id, bytes(data), now)

    def tick(self, now):
        """Send the heartbeat when due; ``now`` [s] on a monotonic clock."""
        period = self.values[(od.OD_PRODUCER_HEARTBEAT_TIME, 0)] * 1e-3
        if self.silent or not self.heartbeat_enabled or period <= 0.0:
            return
        if now >= self._next_heartbeat:
            self._next_heartbeat = max(self._next_heartbeat + period, now)
            self._send(od.COB_HEARTBEAT + self.node_id, nmt.encode_heartbeat(self.nmt_state))

    def power_on(self):
        """
        Start with the default values and send the boot-up message.

        The encoder count starts from the current angle.
        """
        self._angle0 = self.angle
        self._restore_defaults(communication_only=False)
        self.nmt_state = nmt.NmtState.PRE_OPERATIONAL
        self.state = State.SWITCH_ON_DISABLED
        self._rpdos, self._tpdos = {}, []
        self._send(od.COB_HEARTBEAT + self.node_id, nmt.encode_heartbeat(nmt.NmtState.BOOT_UP))

    def _on_nmt(self, data):
        try:
            command, target = nmt.decode_nmt(bytes(data))
        except nmt.NmtFrameError:
            return
        if target not in (0, self.node_id):
            return
        if command in (nmt.NmtCommand.RESET_NODE, nmt.NmtCommand.RESET_COMMUNICATION):
            # CiA 301 §7.3.2.2.4.2: reset communication restores the communication
            # area (0x1000..0x1FFF) to its power-on values, reset node every object.
            reset_node = command is nmt.NmtCommand.RESET_NODE
            if reset_node:
                self._angle0 = self.angle
                self.state = State.SWITCH_ON_DISABLED
                self._last_controlword = 0
            self._restore_defaults(communication_only=not reset_node)
            self.mapping_error = None
            self._next_heartbeat = 0.0
            self.nmt_state = nmt.NmtState.PRE_OPERATIONAL
            self._rpdos, self._tpdos = {}, []
            self._send(od.COB_HEARTBEAT + self.node_id,
                       nmt.encode_heartbeat(nmt.NmtState.BOOT_UP))
            return
        target_state = nmt.STATE_AFTER_COMMAND[command]
        if target_state is nmt.NmtState.OPERATIONAL:
            try:
                self._rpdos, self._tpdos = self._build_pdos()
            except _PdoMappingError as error:
                # Refused start: no half-built PDOs, stay (or fall back to) PRE-OPERATIONAL.
                self.mapping_error = str(error)
                self.send_emcy(error.code, EMCY_REGISTER_COMMUNICATION)
                target_state = nmt.NmtState.PRE_OPERATIONAL
            else:
                self.mapping_error = None
                self.nmt_state = target_state
                return
        if self.state is State.OPERATION_ENABLED:
            # Communication error reaction; its EMCY leaves before the drive stops.
            self._fault(0x8100, 0x11)
        self.nmt_state = target_state
        self._rpdos, self._tpdos = {}, []

    def _restore_defaults(self, communication_only):
        # The error register 0x1001 is a status, not a parameter: it keeps telling
        # of a FAULT that a reset communication does not clear.
        for key, value in self._defaults.items():
            if not communication_only or (key[0] < od.OD_COMMUNICATION_AREA_END
                                          and key[0] != od.OD_ERROR_REGISTER):
                self.values[key] = value

    def _build_pdos(self):
        """Return (RPDOs by COB-ID, TPDOs) of the mapping; raise _PdoMappingError."""
        rpdos, tpdos = {}, []
        mappable = self._mappable
        for n in range(4):
            for base_comm, base_map, receive in (
                    (od.OD_RPDO_COMMUNICATION, od.OD_RPDO_MAPPING, True),
                    (od.OD_TPDO_COMMUNICATION, od.OD_TPDO_MAPPING, False)):
                cob = self.values[(base_comm + n, 1)]
                count = self.values[(base_map + n, 0)]
                if cob & od.PDO_COB_ID_INVALID or count == 0:
                    continue
                name = '%s 0x%04X' % ('RPDO' if receive else 'TPDO', base_map + n)
                if not 0 < count <= PDO_MAX_ENTRIES:
                    raise _PdoMappingError(EMCY_PDO_MAPPING, '%s maps %r objects, at most %d'
                                           % (name, count, PDO_MAX_ENTRIES))
                keys, fmt, bits = [], '<', 0
                for sub in range(1, count + 1):
                    entry = self.values[(base_map + n, sub)]
                    key = (entry >> 16, (entry >> 8) & 0xFF, entry & 0xFF)
                    code = mappable[receive].get(key)
                    if code is None:
                        raise _PdoMappingError(
                            EMCY_PDO_MAPPING, '%s:%d = 0x%08X is not a mappable object'
                            % (name, sub, entry))
                    fmt += code
                    bits += key[2]
                    keys.append(key[:2])
                if bits > PDO_MAX_BITS:
                    raise _PdoMappingError(EMCY_PDO_LENGTH_EXCEEDED, '%s maps %d bits, at most %d'
                                           % (name, bits, PDO_MAX_BITS))
                layout = (struct.Struct(fmt), tuple(keys))
                if receive:
                    rpdos[cob & 0x7FF] = layout
                else:
                    tpdos.append((cob & 0x7FF, layout))
        return rpdos, tpdos

    def _on_rpdo(self, cob, data, now):
        layout, keys = self._rpdos[cob]
        if len(data) != layout.size:
            # CiA 301: PDO not processed due to length error.
            self.send_emcy(0x8210, 0x11)
            return
        for key, value in zip(keys, layout.unpack(data)):
            self.values[key] = value
        self.rpdo_count += 1
        self.last_rpdo_time = now
        self._syncs_without_rpdo = 0
        self._on_controlword(self.values[(od.OD_CONTROLWORD, 0)])

    def _on_controlword(self, controlword):
        rising_reset = (controlword & cia402.CW_FAULT_RESET
                        and not self._last_controlword & cia402.CW_FAULT_RESET)
        self._last_controlword = controlword
        if self.state is State.FAULT:
            if rising_reset and not self.stuck_fault:
                self.state = State.SWITCH_ON_DISABLED
                self.values[(od.OD_ERROR_CODE, 0)] = 0
                self.send_emcy(emcy.ERROR_RESET, 0)     # clears 0x1001 too
            return
        if rising_reset and self.values[(od.OD_ERROR_REGISTER, 0)]:
            # A fault reset outside FAULT acknowledges the communication errors
            # (EMCY 0x8210, refused PDO mapping) that left 0x1001 set.
            self.send_emcy(emcy.ERROR_RESET, 0)
        command = cia402.command_from_controlword(controlword, self.state)
        new = cia402.next_state(self.state, command)
        if new is State.OPERATION_ENABLED and self.state is not new:
            self._syncs_without_rpdo = 0
        self.state = new

    def _on_sync(self):
        self.sync_count += 1
        if self.nmt_state is not nmt.NmtState.OPERATIONAL:
            return
        if self.state is State.OPERATION_ENABLED:
            self._syncs_without_rpdo += 1
            if self._syncs_without_rpdo > self.rpdo_timeout_syncs:
                self._fault(0x8250, 0x11)   # RPDO timeout
        self._refresh_actuals()
        for cob, (layout, keys) in self._tpdos:
            if self._drop_tpdos > 0:
                self._drop_tpdos -= 1
                continue
            data = layout.pack(*[self.values[key] for key in keys])
            if self._corrupt_tpdos > 0:
                self._corrupt_tpdos -= 1
                data = data[:-1]
            self._send(cob, data)

    # ------------------------------------------------------------------ SDO
    def _on_sdo(self, request):
        self.sdo_requests += 1
        if len(request) != 8:
            return
        command, index, subindex, payload = _SDO.unpack(request)
        key = (index, subindex)
        ccs = command & 0xE0
        if ccs == od.SDO_ABORT:
            return      # CiA 301 §7.2.4.3.17: an abort transfer is not confirmed
        entry = self.objects.get(key)
        if entry is None and ccs in (od.SDO_CCS_DOWNLOAD_INITIATE,
                                     od.SDO_CCS_UPLOAD_INITIATE):
            self._sdo_abort(index, subindex, od.SDO_ABORT_SUBINDEX_DOES_NOT_EXIST
                            if index in self._indices else od.SDO_ABORT_OBJECT_DOES_NOT_EXIST)
            return
        if ccs == od.SDO_CCS_UPLOAD_INITIATE:
            if not entry.readable:
                self._sdo_abort(index, subindex, od.SDO_ABORT_WRITE_ONLY)
                return
            self._refresh_actuals()
            fmt = entry.fmt
            data = struct.pack(fmt, self.values[key])
            size = len(data)
            head = (od.SDO_SCS_UPLOAD_INITIATE | ((4 - size) << 2) | od.SDO_EXPEDITED
                    | od.SDO_SIZE_INDICATED)
            self._send(od.COB_SDO_TX + self.node_id,
                       _SDO.pack(head, index, subindex, data.ljust(4, b'\0')))
        elif ccs == od.SDO_CCS_DOWNLOAD_INITIATE:
            if not command & od.SDO_EXPEDITED:
                self._sdo_abort(index, subindex, od.SDO_ABORT_COMMAND_INVALID)
                return
            fmt, writable = entry.fmt, entry.writable
            size = struct.calcsize(fmt)
            if command & od.SDO_SIZE_INDICATED and 4 - ((command >> 2) & 3) != size:
                self._sdo_abort(index, subindex, od.SDO_ABORT_LENGTH_MISMATCH)
                return
            if not writable:
                self._sdo_abort(index, subindex, od.SDO_ABORT_READ_ONLY)
                return
            error = self._check_write(key, struct.unpack(fmt, payload[:size])[0])
            if error:
                self._sdo_abort(index, subindex, error)
                return
            self.values[key] = struct.unpack(fmt, payload[:size])[0]
            if key == (od.OD_CONTROLWORD, 0):
                self._on_controlword(self.values[key])
            self._send(od.COB_SDO_TX + self.node_id,
                       _SDO.pack(od.SDO_SCS_DOWNLOAD_INITIATE, index, subindex, bytes(4)))
        else:
            self._sdo_abort(index, subindex, od.SDO_ABORT_COMMAND_INVALID)

    def _check_write(self, key, value):
        index, subindex = key
        receive = od.OD_RPDO_MAPPING <= index < od.OD_RPDO_MAPPING + 4
        is_map = receive or od.OD_TPDO_MAPPING <= index < od.OD_TPDO_MAPPING + 4
        if is_map and self.nmt_state is nmt.NmtState.OPERATIONAL:
            return od.SDO_ABORT_STATE
        if is_map:
            return self._check_mapping(index, subindex, value, receive)
        if key == (od.OD_MODES_OF_OPERATION, 0) and value not in _MODES:
            return od.SDO_ABORT_VALUE_RANGE
        return 0

    def _check_mapping(self, index, subindex, value, receive):
        """
        Return the SDO abort code of writing ``value`` to mapping ``index``:``subindex``, or 0.

        CiA 301 §7.4.7.1 / Table 22: an object that cannot be mapped into this
        PDO (unknown, wrong length, or read-only such as 0x6041 in an RPDO) is
        0x06040041; more than 4 entries or more than 64 bits is 0x06040042; a
        sub-index 0 of N with an empty entry (0x00000000) among 1..N is
        0x06040043 (general parameter incompatibility: the number of mapped
        objects contradicts the entries).  An empty entry beyond N is allowed
        (that is how a mapping is cleared).
        """
        mappable = self._mappable[receive]
        count = self.values[(index, 0)]
        entries = [self.values[(index, sub)] for sub in range(1, PDO_MAX_ENTRIES + 1)]
        if subindex == 0:
            if value > PDO_MAX_ENTRIES:
                return od.SDO_ABORT_PDO_LENGTH_EXCEEDED
            count = value
        else:
            if value and (value >> 16, (value >> 8) & 0xFF, value & 0xFF) not in mappable:
                return od.SDO_ABORT_CANNOT_BE_MAPPED
            entries[subindex - 1] = value
        used = entries[:count]
        if not all(used):
            return od.SDO_ABORT_PARAMETER_INCOMPATIBLE
        if sum(entry & 0xFF for entry in used) > PDO_MAX_BITS:
            return od.SDO_ABORT_PDO_LENGTH_EXCEEDED
        return 0

    def _sdo_abort(self, index, subindex, code):
        self._send(od.COB_SDO_TX + self.node_id,
                   _SDO.pack(od.SDO_ABORT, index, subindex, _U32.pack(code)))

    # ------------------------------------------------------- fault injection
    def send_emcy(self, code, register):
        """
        Send an EMCY frame with ``code`` and error ``register``.

        The error register 0x1001 takes ``register`` (the EMCY frame carries
        0x1001, CiA 301 §7.2.7.3.1).  Nothing is sent in NMT STOPPED.
        """
        self.values[(od.OD_ERROR_REGISTER, 0)] = register
        if self.nmt_state is nmt.NmtState.STOPPED:
            return
        self._send(od.COB_EMCY + self.node_id, emcy.encode_emcy(code, register))

    def _fault(self, code, register):
        # Transition 13 then 14: FAULT_REACTION_ACTIVE is passed within one call.
        self.state = State.FAULT
        self.values[(od.OD_ERROR_CODE, 0)] = code
        self.send_emcy(code, register)

    def inject_fault(self, code=0x2310, register=0x03):
        """Put the drive in FAULT and send an EMCY with ``code`` and ``register``."""
        self._fault(code, register)

    def drop_tpdos(self, n):
        """Do not send the next ``n`` TPDO frames."""
        self._drop_tpdos += int(n)

    def corrupt_tpdo_length(self, n):
        """Send the next ``n`` TPDO frames one byte short (wrong PDO length)."""
        self._corrupt_tpdos += int(n)
