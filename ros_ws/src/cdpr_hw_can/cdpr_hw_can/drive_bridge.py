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
The drive bridge: CiA 402 torque control of the eight winch drives over CAN.

Two phases, as in ros2_control's hardware interfaces:

* bring-up (:meth:`DriveBridge.boot`): NMT and SDO configuration of every
  drive through the ``canopen`` library (blocking waits are fine here), each
  node's object dictionary built from its EDS / DCF (``drives.eds``).  First
  every node's identity is read, 0x1000 device type (against the EDS) and
  0x1018 vendor id, product code, revision number (against ``drives.vendor_ids``,
  ``product_codes``, ``revision_numbers``): one wrong node and no drive is
  configured or started, :class:`DriveBootError` names the node and the values,
  the bridge stays UNCONFIGURED (enable refused).  Then: mode
  of operation cyclic synchronous torque (0x6060 = 10), interpolation period
  0x60C2, communication cycle 0x1006, heartbeat 0x1017, max torque 0x6072, PDO
  mapping of :mod:`cdpr_hw_can.pdo` with transmission type 1; then NMT start.
  canopen's notifiers are stopped afterwards: the cyclic path owns the buses.
* the cycle: :meth:`DriveBridge.read` drains every bus without blocking and
  decodes TPDOs, heartbeats, EMCY and error frames into preallocated arrays;
  :meth:`DriveBridge.write` packs one RPDO1 per drive (hand-packed
  :class:`struct.Struct`, measured faster than canopen's PDO objects, see
  ``benchmarks/bench_can.py``) and, in ``sync_mode: bridge``, one SYNC per
  bus.  The CiA 402 state machine advances one controlword per cycle
  (enable, quick stop, fault reset with retries); nothing waits.

After an EMCY with an error code the bridge reads the drive's error register
0x1001 by one expedited SDO upload, sent and answered within the cycle (no
wait): the event ERROR_REGISTER tells its bits and whether they agree with the
register the EMCY carried.  Only EMCY frames cost this; SDO responses nobody
asked for are counted as ``unknown``.  No SDO is sent to a drive the bridge has
not seen in NMT OPERATIONAL or PRE-OPERATIONAL (CiA 301: a STOPPED node
answers NMT only).

Faults arrive as typed :class:`cdpr_hw_can.events.Event` in a bounded queue
(:meth:`DriveBridge.drain_events`); those of :data:`events.FAULT_KINDS` put
every drive in quick stop (the safe state: torque off, drive brakes) until
:meth:`DriveBridge.fault_reset` and :meth:`DriveBridge.enable`.  Torque
control is refused until a valid homing calibration exists.

What the receive path refuses (counted in :attr:`DriveBridge.counters`, never
raised, never decoded):

* extended (29-bit) frames, even with an id equal to a drive's COB-ID: CANopen
  CiA 301 objects are 11-bit frames (``extended``); remote frames and ids of
  no configured object (``unknown``); error frames go to the bus-state
  handling (``error_frames``).
* TPDOs with an implausible timestamp.  The frames are stamped on the wall
  clock (``wall_clock``, python-can's ``time.time``; a timestamp of 0 means
  "not stamped" and is not checked); at each :meth:`DriveBridge.read` a stamp
  must lie within ``[wall - stale_cycles * period, wall + FUTURE_STAMP_TOLERANCE]``.
  Older frames are ``stale``; NaN, infinite or future stamps are
  ``bad_stamp``.  Each such frame is refused on its own: it does not become
  the reference of the order check, so one bad stamp (say 2 s in the future)
  costs that frame only, never the good frames after it.
* TPDOs older than the previous accepted one of the same COB-ID
  (``out_of_order``), unless that previous stamp now lies ahead of the wall
  clock: then the clock stepped back (NTP step, manual setting), the order
  reference is resynchronised to the new frame and ``clock_steps`` counts it
  (event CLOCK_STEP, a warning).  Frames in flight when the clock steps carry
  stamps of the old time base: they are refused as ``stale`` (forward step) or
  ``bad_stamp`` (backward step), the frames after them are decoded again.

A step therefore costs at most the frames in flight at that moment.  A wall
clock that stays wrong (frozen, or far off the frames' stamps) refuses every
TPDO: the feedback stops being ``fresh`` (counted in ``missed_tpdo``) and the
controller's feedback timeout takes the robot to its safe state, as for any
loss of feedback.  Nothing here faults the drives on its own.
"""

import dataclasses
import enum
import os
import struct
import time

import can
from cdpr_hw_can import busload
from cdpr_hw_can import cia402
from cdpr_hw_can import eds
from cdpr_hw_can import emcy
from cdpr_hw_can import homing
from cdpr_hw_can import nmt
from cdpr_hw_can import objects as od
from cdpr_hw_can import pdo
from cdpr_hw_can import units
from cdpr_hw_can.events import Event
from cdpr_hw_can.events import EventKind
from cdpr_hw_can.events import EventQueue
from cdpr_hw_can.events import FAULT_KINDS
from cdpr_hw_can.events import Severity
import numpy as np

State = cia402.State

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

#: How far a TPDO's timestamp may lie ahead of the wall clock read at the start of
#: :meth:`DriveBridge.read` [s]: frames stamped while the bus is drained, scheduling
#: jitter. Frames further in the future are refused (module docstring).
FUTURE_STAMP_TOLERANCE = 0.01

_SDO_REQUEST = struct.Struct('<BHB4s')

_CW_QUICK_STOP = cia402.controlword_for(cia402.Command.QUICK_STOP)
_CW_SHUTDOWN = cia402.controlword_for(cia402.Command.SHUTDOWN)
_CW_DISABLE_VOLTAGE = cia402.controlword_for(cia402.Command.DISABLE_VOLTAGE)
_CW_ENABLE = cia402.controlword_for(cia402.Command.ENABLE_OPERATION)
_CW_DISABLE_OPERATION = cia402.controlword_for(cia402.Command.DISABLE_OPERATION)
_CW_FAULT_RESET = cia402.controlword_for(cia402.Command.FAULT_RESET)


class BridgeError(ValueError):
    """A request the bridge refuses in its current state (the message says why)."""


class DriveBootError(OSError):
    """A drive did not answer or refused its configuration during bring-up."""


class BridgeMode(enum.IntEnum):
    """Mode of the bridge as a whole."""

    UNCONFIGURED = 0   # before boot()
    DISABLED = 1       # drives parked (READY_TO_SWITCH_ON), no torque
    ENABLING = 2       # stepping every drive to OPERATION_ENABLED
    ENABLED = 3        # torque control
    FAULT = 4          # safe state: quick stop, waiting for fault_reset()
    RESETTING = 5      # fault reset in progress


class CommandMode(enum.IntEnum):
    """Command modes of the drives (values of cdpr_msgs/ControlSamples MODE_*)."""

    TORQUE = 0
    HOLD = 1
    QUICK_STOP = 2
    DISABLED = 3


@dataclasses.dataclass
class Feedback:
    """Drive feedback of one cycle; arrays are reused by every :meth:`DriveBridge.read`."""

    time: float                 # bridge clock [s]
    lengths: np.ndarray         # (8,) cable lengths [m] (NaN before homing)
    velocities: np.ndarray      # (8,) cable velocities [m/s]
    angles: np.ndarray          # (8,) winch angles relative to power-up [rad]
    counts: np.ndarray          # (8,) position actual values [increments]
    statuswords: np.ndarray     # (8,) statusword 0x6041
    fresh: np.ndarray           # (8,) bool: TPDO1 received since the last read
    mode: BridgeMode = BridgeMode.UNCONFIGURED
    calibrated: bool = False


class DriveBridge:
    """CiA 402 drives of a :class:`CanConfig` on python-can buses (module docstring)."""

    def __init__(self, config, winch_radius, buses, clock=time.monotonic,
                 wall_clock=time.time, calibration_file=None, event_queue_length=256):
        """
        Check the configuration and prepare the cyclic buffers.

        Parameters
        ----------
        config : CanConfig
            Drives, buses, rates and limits (:mod:`cdpr_hw_can.can_config`).
        winch_radius : array_like, shape (8,)
            r_w of each winch [m] (``RobotParams.r_w``).
        buses : dict
            Bus name -> open python-can bus (see :func:`open_buses`).
        clock : callable
            Monotonic clock [s] for timeouts.
        wall_clock : callable
            Clock of the frames' timestamps [s] (python-can uses ``time.time``).
        calibration_file : str, optional
            Homing file; default ``config.calibration_file``.  Loaded if valid.
        event_queue_length : int
            Capacity of the event queue.

        Raises
        ------
        busload.BusLoadError
            If the worst-case load of a bus exceeds the configured ceiling.

        """
        busload.check_config_load(config)
        self.config = config
        drives = config.drives
        self.n = n = len(drives)
        self.joints = tuple(d.joint for d in drives)
        self.node_ids = tuple(d.node_id for d in drives)
        self._bus_of = tuple(d.bus for d in drives)
        missing = set(config.bus_names) - set(buses)
        if missing:
            raise BridgeError('no open bus for %s' % sorted(missing))
        self.buses = {name: buses[name] for name in config.bus_names}
        r_w = np.broadcast_to(np.asarray(winch_radius, dtype=float), (n,)).copy()
        counts_per_rev = np.array([d.counts_per_rev for d in drives], dtype=float)
        gear = np.array([d.gear_ratio for d in drives])
        sign = np.array([d.sign for d in drives], dtype=float)
        rated = np.array([d.rated_torque for d in drives])
        units.check_drive_units(counts_per_rev, gear, sign, rated, r_w)
        self.winch_radius = r_w
        self.length_per_count = units.length_per_count(counts_per_rev, gear, sign, r_w)
        self.angle_per_count = self.length_per_count / r_w
        self.permille_per_nm = units.permille_per_newton_metre(rated, gear, sign)
        self.torque_limit = np.array([d.torque_limit for d in drives])
        self._clock = clock
        self._wall = wall_clock
        self._period = config.period
        self.events = EventQueue(event_queue_length)
        self._last_event = {}
        self.mode = BridgeMode.UNCONFIGURED
        self.command_mode = CommandMode.TORQUE
        # Preallocated state of the cycle.
        self._statusword = np.zeros(n, dtype=np.int64)
        self._state = [State.NOT_READY_TO_SWITCH_ON] * n
        self._counts = np.zeros(n, dtype=np.int64)
        self._vel_counts = np.zeros(n, dtype=np.int64)
        self._fresh = np.zeros(n, dtype=bool)
        self._seen = [False] * n
        # Hot-path copies as Python lists (element access is ~10x faster than numpy's).
        self._sw_list = [0] * n
        self._pos_list = [0] * n
        self._vel_list = [0] * n
        self._fresh_list = [False] * n
        self._last_ts = {}
        self._state_of_statusword = {}
        self._hb_time = [None] * n
        self._hb_state = [None] * n
        self._hb_lost = [False] * n
        self._torque = np.zeros(n)
        self._permille = np.zeros(n)
        self._controlword = [_CW_SHUTDOWN] * n
        self._reset_attempt = [0] * n
        self._reset_started = [0.0] * n
        self._reset_phase = [0] * n
        self._enable_deadline = 0.0
        self._reset_deadline = 0.0
        self._cycles_since_write = 0
        self._bus_off = set()
        self.counters = dict.fromkeys((
            'stale', 'out_of_order', 'bad_stamp', 'clock_steps', 'malformed', 'unknown',
            'extended', 'clamped', 'send_failed', 'missed_tpdo', 'error_frames', 'foreign',
            'cycles'), 0)
        # Plausible TPDO ages [s]: -FUTURE_STAMP_TOLERANCE <= wall - stamp <= this.
        self._stale_window = config.stale_cycles * self._period
        self.feedback = Feedback(
            time=0.0, lengths=np.full(n, np.nan), velocities=np.zeros(n),
            angles=np.zeros(n), counts=self._counts, statuswords=self._statusword,
            fresh=self._fresh)
        # Receive dispatch: (bus, COB-ID) -> (handler, drive index).
        self._rx = {}
        for k, d in enumerate(drives):
            self._rx[(d.bus, od.COB_TPDO1 + d.node_id)] = (self._on_tpdo1, k)
            self._rx[(d.bus, od.COB_TPDO2 + d.node_id)] = (self._on_tpdo2, k)
            self._rx[(d.bus, od.COB_HEARTBEAT + d.node_id)] = (self._on_heartbeat_frame, k)
            self._rx[(d.bus, od.COB_EMCY + d.node_id)] = (self._on_emcy_frame, k)
            self._rx[(d.bus, od.COB_SDO_TX + d.node_id)] = (self._on_sdo_response, k)
        imu = config.imu
        if imu.enabled:
            # The IMU's TPDOs share a bus with drives; its own listener reads them.
            for number in range(imu.frames_per_sample):
                self._rx[(imu.bus, od.COB_TPDO[number] + imu.node_id)] = (self._on_foreign,
                                                                          -1)
        self._rpdo_msgs = [can.Message(arbitration_id=od.COB_RPDO1 + d.node_id,
                                       data=bytearray(pdo.RPDO1_STRUCT.size),
                                       is_extended_id=False) for d in drives]
        self._sync_msg = can.Message(arbitration_id=od.COB_SYNC, data=b'',
                                     is_extended_id=False)
        # Expedited SDO upload request of the error register 0x1001 (sent after an EMCY).
        self._error_register_msgs = [can.Message(
            arbitration_id=od.COB_SDO_RX + d.node_id,
            data=_SDO_REQUEST.pack(od.SDO_CCS_UPLOAD_INITIATE, od.OD_ERROR_REGISTER, 0,
                                   bytes(4)), is_extended_id=False) for d in drives]
        self._emcy_register = [None] * n    # register of the EMCY awaiting the read-back
        self._periodic = []
        self.calibration = None
        self._offsets = np.full(n, np.nan)
        self.calibration_file = (config.calibration_file if calibration_file is None
                                 else calibration_file)
        self._load_calibration()

    # ------------------------------------------------------------ events
    def _event(self, kind, severity, message, k=None, code=0, throttle=False):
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
            event = Event(kind, severity, now, message, self._bus_of[k], self.node_ids[k],
                          self.joints[k], code)
        self.events.push(event)
        if kind in FAULT_KINDS and severity is Severity.ERROR:
            self._enter_fault()

    def drain_events(self):
        """Return and remove the queued events, oldest first."""
        return self.events.drain()

    def _enter_fault(self):
        if self.mode in (BridgeMode.UNCONFIGURED,):
            return
        was = self.mode
        self.mode = BridgeMode.FAULT
        if was is not BridgeMode.FAULT:
            self._send_all(_CW_QUICK_STOP)

    # -------------------------------------------------------- calibration
    def _load_calibration(self):
        try:
            calibration = homing.load_calibration(self.calibration_file)
            homing.check_calibration(calibration, self.joints, self.node_ids,
                                     self.length_per_count)
        except homing.CalibrationError as error:
            self._event(EventKind.CALIBRATION_INVALID, Severity.WARN, str(error))
            return
        self._set_calibration(calibration)

    def _set_calibration(self, calibration):
        self.calibration = calibration
        self._offsets[:] = calibration.offsets_array
        self.feedback.calibrated = True

    def _drop_calibration(self, reason):
        self.calibration = None
        self._offsets[:] = np.nan
        self.feedback.calibrated = False
        self._event(EventKind.CALIBRATION_INVALID, Severity.WARN,
                    reason + '; ' + homing.how_to_home(self.config.home_pose))

    def home(self, home_lengths, max_speed=1e-3, save=True):
        """
        Calibrate the cable-length offsets with the robot at the home pose.

        Parameters
        ----------
        home_lengths : array_like, shape (8,)
            IK cable lengths of the home pose [m]
            (:func:`cdpr_kinematics.inverse_kinematics.cable_lengths`, Eq. (9)).
        max_speed : float
            Largest cable speed [m/s] accepted while homing (the robot must rest).
        save : bool
            Write the calibration file.

        Raises
        ------
        BridgeError
            Position feedback missing from a drive, or the robot moving.

        """
        if not np.all(self._seen):
            raise BridgeError('homing needs position feedback from every drive; none from %s'
                              % [j for j, s in zip(self.joints, self._seen) if not s])
        speed = np.abs(self.length_per_count * self._vel_counts)
        if np.any(speed > max_speed):
            raise BridgeError('homing needs the robot at rest: cable speeds %s m/s exceed '
                              '%g m/s' % (np.round(speed, 5).tolist(), max_speed))
        calibration = homing.calibrate(self._counts, home_lengths, self.length_per_count,
                                       self.joints, self.node_ids, self.config.home_pose)
        if save:
            homing.save_calibration(calibration, self.calibration_file)
        self._set_calibration(calibration)
        self._event(EventKind.CALIBRATED, Severity.OK,
                    'cable-length offsets calibrated at %s' % calibration.timestamp)
        return calibration

    # ----------------------------------------------------------- bring-up
    def boot(self, heartbeat_timeout=None):
        """
        Configure and start every drive (NMT, SDO) with ``canopen``; blocking.

        Raises
        ------
        DriveBootError
            A drive did not answer, aborted an SDO, or sent no heartbeat; an EDS
            not readable; a node whose device type or identity differs from
            the configuration (then no drive is configured or started).

        """
        import canopen
        config = self.config
        self._stop_periodic_sync()
        self.mode = BridgeMode.UNCONFIGURED
        # The heartbeat consumer time of the cycle (heartbeat_consumer_factor producer
        # periods), and at least 3 producer periods.
        heartbeat_timeout = (max(config.heartbeat_timeout,
                                 3.0 * config.heartbeat_producer_ms * 1e-3)
                             if heartbeat_timeout is None else heartbeat_timeout)
        networks = []
        try:
            for bus_name in config.bus_names:
                indices = [k for k in range(self.n) if self._bus_of[k] == bus_name]
                if not indices:
                    continue
                network = canopen.Network(self.buses[bus_name])
                network.NOTIFIER_CYCLE = 0.01
                network.connect()
                nodes = []
                networks.append((bus_name, network, nodes))
                for k in indices:
                    node = canopen.RemoteNode(self.node_ids[k], self._object_dictionary(k))
                    node.sdo.RESPONSE_TIMEOUT = config.sdo_timeout
                    network.add_node(node)
                    nodes.append((k, node))
            # Every node's identity first: a wrong node is never configured, and no
            # bus is started while one is wrong (the drives stay PRE-OPERATIONAL).
            for bus_name, network, nodes in networks:
                network.nmt.send_command(od.NMT_ENTER_PRE_OPERATIONAL)
            wrong = [self._identity_error(k, node) for _, _, nodes in networks
                     for k, node in nodes]
            wrong = [message for message in wrong if message]
            if wrong:
                raise DriveBootError('; '.join(wrong))
            for bus_name, network, nodes in networks:
                for k, node in nodes:
                    self._configure_drive(k, node)
                network.nmt.send_command(od.NMT_START_REMOTE_NODE)
                for k, node in nodes:
                    self._wait_operational(k, node, bus_name, heartbeat_timeout)
        finally:
            for _, network, _ in networks:
                network.notifier.stop(1.0)
                network.notifier = None
        # canopen saw the heartbeats until now: the consumer starts from the last one
        # (its age on the frames' wall clock), not from the bus's NMT start.
        wall, now = self._wall(), self._clock()
        for _, _, nodes in networks:
            for k, node in nodes:
                stamp = node.nmt.timestamp
                age = wall - stamp if stamp else 0.0
                self._hb_time[k] = now - min(max(age, 0.0), self.config.heartbeat_timeout)
        self.mode = BridgeMode.DISABLED
        if config.sync_mode == 'periodic':
            self._start_periodic_sync()

    def _wait_operational(self, k, node, bus_name, heartbeat_timeout):
        import canopen
        # A heartbeat sent just before the drive processed NMT start still says
        # PRE-OPERATIONAL: wait for OPERATIONAL until the deadline.
        deadline = time.monotonic() + heartbeat_timeout
        state = None
        while state != 'OPERATIONAL' and time.monotonic() < deadline:
            try:
                state = node.nmt.wait_for_heartbeat(max(deadline - time.monotonic(), 1e-3))
            except canopen.nmt.NmtError as error:
                raise DriveBootError('drive %s (node %d on %s): no heartbeat: %s'
                                     % (self.joints[k], self.node_ids[k], bus_name,
                                        error)) from None
        if state != 'OPERATIONAL':
            raise DriveBootError('drive %s (node %d on %s) is %s after NMT start'
                                 % (self.joints[k], self.node_ids[k], bus_name, state))
        self._hb_time[k] = self._clock()
        self._hb_state[k] = nmt.NmtState.OPERATIONAL
        self._event(EventKind.BOOTED, Severity.OK, 'drive configured, CST mode', k)

    def _object_dictionary(self, k):
        """Return the object dictionary of drive ``k`` from its EDS / DCF (drives.eds)."""
        try:
            return eds.import_od(self.config.drives[k].eds, self.node_ids[k])
        except eds.EdsError as error:
            raise DriveBootError('drive %s (node %d): %s' % (self.joints[k], self.node_ids[k],
                                                             error)) from None

    def _identity_error(self, k, node):
        """
        Return why node ``k`` is not the configured drive, or ''.

        Reads 0x1000 device type (expected: the EDS's default) and 0x1018 sub 1..3
        (expected: drives.vendor_ids, product_codes, revision_numbers).
        """
        import canopen
        drive = self.config.drives[k]
        where = 'drive %s (node %d on %s)' % (drive.joint, drive.node_id, drive.bus)
        expected = [('device type 0x1000', od.OD_DEVICE_TYPE, 0, None)]
        device_type = node.object_dictionary.get(od.OD_DEVICE_TYPE)
        if device_type is not None and device_type.default is not None:
            expected[0] = expected[0][:3] + (device_type.default,)
        expected += [
            ('vendor id 0x1018:1', od.OD_IDENTITY, od.IDENTITY_SUB_VENDOR_ID, drive.vendor_id),
            ('product code 0x1018:2', od.OD_IDENTITY, od.IDENTITY_SUB_PRODUCT_CODE,
             drive.product_code),
            ('revision number 0x1018:3', od.OD_IDENTITY, od.IDENTITY_SUB_REVISION,
             drive.revision_number)]
        wrong = []
        for name, index, subindex, value in expected:
            try:
                data = node.sdo.upload(index, subindex)
            except (canopen.SdoAbortedError, canopen.SdoCommunicationError) as error:
                raise DriveBootError('%s: SDO read of the %s failed: %s'
                                     % (where, name, error)) from None
            actual = int.from_bytes(bytes(data[:4]), 'little')
            if value is not None and actual != value:
                wrong.append('%s 0x%08X, expected 0x%08X' % (name, actual, value))
        if not wrong:
            return ''
        return ('%s is not the configured drive (%s; EDS %s): not configured, not '
                'started' % (where, ', '.join(wrong), os.path.basename(drive.eds)))

    def _configure_drive(self, k, node):
        import canopen
        config = self.config

        def write(index, subindex, fmt, value):
            import struct
            try:
                node.sdo.download(index, subindex, struct.pack(fmt, value))
            except (canopen.SdoAbortedError, canopen.SdoCommunicationError) as error:
                raise DriveBootError('drive %s (node %d): SDO write 0x%04X:%d = %r failed: %s'
                                     % (self.joints[k], self.node_ids[k], index, subindex,
                                        value, error)) from None

        period_us = int(round(self._period * 1e6))
        value, exponent = interpolation_period(self._period)
        write(od.OD_MODES_OF_OPERATION, 0, '<b', od.MODE_CYCLIC_SYNC_TORQUE)
        write(od.OD_COMMUNICATION_CYCLE_PERIOD, 0, '<I', period_us)
        write(od.OD_INTERPOLATION_TIME_PERIOD, 1, '<B', value)
        write(od.OD_INTERPOLATION_TIME_PERIOD, 2, '<b', exponent)
        write(od.OD_PRODUCER_HEARTBEAT_TIME, 0, '<H', config.heartbeat_producer_ms)
        max_permille = int(np.ceil(abs(self.torque_limit[k] * self.permille_per_nm[k])))
        write(od.OD_MAX_TORQUE, 0, '<H', min(max_permille, 0xFFFF))
        used = {(layout.direction, layout.number): layout for layout in pdo.DRIVE_PDOS}
        node_id = self.node_ids[k]
        for direction in (pdo.Direction.RECEIVE, pdo.Direction.TRANSMIT):
            for number in range(1, 5):
                layout = used.get((direction, number))
                table = od.COB_RPDO if direction is pdo.Direction.RECEIVE else od.COB_TPDO
                comm = (od.OD_RPDO_COMMUNICATION if direction is pdo.Direction.RECEIVE
                        else od.OD_TPDO_COMMUNICATION) + number - 1
                cob = table[number - 1] + node_id
                write(comm, od.PDO_SUB_COB_ID, '<I', cob | od.PDO_COB_ID_INVALID)
                if layout is None:
                    continue    # unused PDO stays invalid: no bus load
                write(layout.mapping_index, 0, '<B', 0)
                for sub, obj in enumerate(layout.mapped, start=1):
                    write(layout.mapping_index, sub, '<I', obj.mapping_entry)
                write(layout.mapping_index, 0, '<B', len(layout.mapped))
                write(comm, od.PDO_SUB_TRANSMISSION_TYPE, '<B', od.TRANSMISSION_SYNC_EVERY)
                write(comm, od.PDO_SUB_COB_ID, '<I', cob)

    def _start_periodic_sync(self):
        for bus in self.buses.values():
            # SocketCAN: the kernel's broadcast manager sends it; elsewhere a thread.
            self._periodic.append(bus.send_periodic(self._sync_msg, self._period))

    def _stop_periodic_sync(self):
        for task in self._periodic:
            task.stop()
        self._periodic = []

    def shutdown(self):
        """Quick-stop every drive and stop the periodic SYNC (the buses stay open)."""
        if self.mode is not BridgeMode.UNCONFIGURED:
            self._send_all(_CW_QUICK_STOP)
        self._stop_periodic_sync()

    # ----------------------------------------------------- state requests
    def enable(self):
        """
        Request torque control: step every drive to OPERATION_ENABLED (non-blocking).

        Raises
        ------
        homing.CalibrationError
            No valid homing calibration (the message says how to home).
        BridgeError
            Not booted, a fault active, or a drive without heartbeat.

        """
        if self.mode is BridgeMode.UNCONFIGURED:
            raise BridgeError('drives not booted: call boot() first')
        if self.calibration is None:
            raise homing.CalibrationError(homing.how_to_home(self.config.home_pose))
        if self.mode in (BridgeMode.FAULT, BridgeMode.RESETTING):
            raise BridgeError('a fault is active: call fault_reset() and wait for mode '
                              'DISABLED before enable()')
        lost = [self.joints[k] for k in range(self.n) if self._hb_lost[k]]
        if lost:
            raise BridgeError('no heartbeat from %s: check power and wiring' % lost)
        stopped = [self.joints[k] for k in range(self.n)
                   if self._hb_state[k] is not nmt.NmtState.OPERATIONAL]
        if stopped:
            raise BridgeError('drives %s are not NMT OPERATIONAL (rebooted?): call boot() '
                              'again' % stopped)
        if self.mode is not BridgeMode.ENABLED:
            self.mode = BridgeMode.ENABLING
            self._enable_deadline = self._clock() + self.config.enable_timeout
        self.command_mode = CommandMode.TORQUE

    def disable(self):
        """Park every drive (shutdown: READY_TO_SWITCH_ON, no torque)."""
        if self.mode in (BridgeMode.ENABLING, BridgeMode.ENABLED):
            self.mode = BridgeMode.DISABLED
            self._event(EventKind.DISABLED, Severity.OK, 'drives disabled on request')

    def quick_stop(self, reason='quick stop requested'):
        """Quick-stop every drive now; the bridge stays in FAULT until fault_reset()."""
        self._event(EventKind.QUICK_STOP, Severity.WARN, reason)
        if self.mode is not BridgeMode.UNCONFIGURED:
            self.mode = BridgeMode.FAULT
            self._send_all(_CW_QUICK_STOP)

    def fault_reset(self):
        """
        Request a fault reset of every drive (rising edge of controlword bit 7, retried).

        Raises
        ------
        BridgeError
            Not booted, or a bus still off (recover it first).

        """
        if self.mode is BridgeMode.UNCONFIGURED:
            raise BridgeError('drives not booted: call boot() first')
        if self._bus_off:
            raise BridgeError('bus %s is off: restart the CAN controller (ip link set <bus> '
                              'type can restart) before a fault reset' % sorted(self._bus_off))
        now = self._clock()
        for k in range(self.n):
            self._reset_attempt[k] = 1
            self._reset_started[k] = now
            self._reset_phase[k] = 0
        self._hb_lost = [self._hb_time[k] is None or now - self._hb_time[k]
                         > self.config.heartbeat_timeout for k in range(self.n)]
        self._reset_deadline = now + self.config.enable_timeout * self.config.fault_reset_retries
        self.mode = BridgeMode.RESETTING

    # --------------------------------------------------------------- read
    def read(self):
        """
        Receive and decode every pending frame; advance the state handling.

        Returns
        -------
        Feedback
            The reused feedback object (lengths [m], velocities [m/s], ...).

        """
        wall = self._wall()
        fresh = self._fresh_list
        for k in range(self.n):
            fresh[k] = False
        rx = self._rx
        for bus_name, bus in self.buses.items():
            recv = bus.recv
            while True:
                try:
                    msg = recv(0.0)
                except can.CanError as error:
                    self._event(EventKind.BUS_ERROR_WARNING, Severity.WARN,
                                'receive failed on %s: %s' % (bus_name, error), throttle=True)
                    break
                if msg is None:
                    break
                if msg.is_error_frame:
                    self._on_error_frame(bus_name, msg)
                    continue
                key = (bus_name, msg.arbitration_id)
                entry = rx.get(key)
                if entry is None or msg.is_remote_frame or msg.is_extended_id:
                    # A 29-bit frame is no CANopen object, whatever its id.
                    self.counters['extended' if msg.is_extended_id else 'unknown'] += 1
                    continue
                entry[0](entry[1], key, msg, wall)
        self._statusword[:] = self._sw_list
        self._counts[:] = self._pos_list
        self._vel_counts[:] = self._vel_list
        self._fresh[:] = fresh
        now = self._clock()
        self.counters['cycles'] += 1
        self._check_heartbeats(now)
        self._cycles_since_write += 1
        if (self.mode in (BridgeMode.ENABLED, BridgeMode.ENABLING)
                and self._cycles_since_write > self.config.watchdog_cycles):
            self._event(EventKind.WATCHDOG, Severity.ERROR,
                        'no drive command for %d cycles: quick stop'
                        % self._cycles_since_write)
        self._advance_states(now)
        fb = self.feedback
        fb.time = now
        np.multiply(self.length_per_count, self._counts, out=fb.lengths)
        fb.lengths += self._offsets
        np.multiply(self.length_per_count, self._vel_counts, out=fb.velocities)
        np.multiply(self.angle_per_count, self._counts, out=fb.angles)
        fb.mode = self.mode
        if self.mode is BridgeMode.ENABLED:
            self.counters['missed_tpdo'] += fresh.count(False)
        return fb

    def _accept_tpdo(self, k, key, msg, wall):
        """Return True for a plausible, in-order TPDO (module docstring; others counted)."""
        ts = msg.timestamp
        last = self._last_ts.get(key)
        if last is not None and ts < last:
            if not last > wall:
                self.counters['out_of_order'] += 1
                self._event(EventKind.OUT_OF_ORDER_FRAME, Severity.WARN,
                            'TPDO 0x%03X older than the previous one: ignored'
                            % msg.arbitration_id, k, throttle=True)
                return False
            # The previous stamp lies ahead of the clock: the clock stepped back.
            self.counters['clock_steps'] += 1
            self._event(EventKind.CLOCK_STEP, Severity.WARN,
                        'TPDO 0x%03X: previous stamp %.3f s ahead of the clock (clock '
                        'stepped back): order check resynchronised'
                        % (msg.arbitration_id, last - wall), k, throttle=True)
            del self._last_ts[key]
        # One chained comparison on the hot path; False for NaN too.
        if ts and not -FUTURE_STAMP_TOLERANCE <= wall - ts <= self._stale_window:
            self._refuse_stamp(k, msg, wall)
            return False
        self._last_ts[key] = ts
        return True

    def _refuse_stamp(self, k, msg, wall):
        age = wall - msg.timestamp
        if age > self._stale_window:
            self.counters['stale'] += 1
            self._event(EventKind.STALE_FRAME, Severity.WARN,
                        'TPDO 0x%03X %.1f ms old: ignored'
                        % (msg.arbitration_id, 1e3 * age), k, throttle=True)
        else:       # NaN, +-inf or in the future
            self.counters['bad_stamp'] += 1
            self._event(EventKind.BAD_STAMP, Severity.WARN,
                        'TPDO 0x%03X stamped %r, clock %r: implausible, ignored'
                        % (msg.arbitration_id, msg.timestamp, wall), k, throttle=True)

    def _on_tpdo1(self, k, key, msg, wall):
        if not self._accept_tpdo(k, key, msg, wall):
            return
        data = msg.data
        if len(data) != 6:      # pdo.TPDO1_STRUCT.size
            self._malformed(k, msg, pdo.TPDO1_STRUCT.size)
            return
        self._sw_list[k], self._pos_list[k] = pdo.TPDO1_STRUCT.unpack_from(data)
        self._fresh_list[k] = True
        self._seen[k] = True

    def _on_tpdo2(self, k, key, msg, wall):
        if not self._accept_tpdo(k, key, msg, wall):
            return
        data = msg.data
        if len(data) != 4:      # pdo.TPDO2_STRUCT.size
            self._malformed(k, msg, pdo.TPDO2_STRUCT.size)
            return
        self._vel_list[k] = pdo.TPDO2_STRUCT.unpack_from(data)[0]

    def _on_foreign(self, k, key, msg, wall):
        self.counters['foreign'] += 1

    def _on_heartbeat_frame(self, k, key, msg, wall):
        self._on_heartbeat(k, msg.data)

    def _on_emcy_frame(self, k, key, msg, wall):
        self._on_emcy(k, msg.data)

    def _malformed(self, k, msg, expected):
        self.counters['malformed'] += 1
        self._event(EventKind.MALFORMED_FRAME, Severity.WARN,
                    'frame 0x%03X has %d data bytes, its mapping needs %d: ignored'
                    % (msg.arbitration_id, len(msg.data), expected), k, throttle=True)

    def _on_heartbeat(self, k, data):
        try:
            state = nmt.decode_heartbeat(bytes(data))
        except nmt.NmtFrameError as error:
            self.counters['malformed'] += 1
            self._event(EventKind.MALFORMED_FRAME, Severity.WARN, str(error), k, throttle=True)
            return
        self._hb_time[k] = self._clock()
        previous = self._hb_state[k]
        self._hb_state[k] = state
        if self._hb_lost[k]:
            self._hb_lost[k] = False
            self._event(EventKind.HEARTBEAT_LOST, Severity.OK, 'heartbeat back', k)
        if state is nmt.NmtState.BOOT_UP:
            if self.mode is not BridgeMode.UNCONFIGURED:
                self._event(EventKind.DRIVE_REBOOTED, Severity.ERROR,
                            'drive rebooted: its encoder count restarted', k)
                if self.calibration is not None:
                    self._drop_calibration('drive %s rebooted' % self.joints[k])
        elif (state is not nmt.NmtState.OPERATIONAL and previous is nmt.NmtState.OPERATIONAL
              and self.mode is not BridgeMode.UNCONFIGURED):
            self._event(EventKind.NMT_STATE, Severity.ERROR,
                        'drive left NMT OPERATIONAL (now %s)' % state.name, k)

    def _on_emcy(self, k, data):
        try:
            emergency = emcy.decode_emcy(bytes(data))
        except emcy.EmcyFrameError as error:
            self.counters['malformed'] += 1
            self._event(EventKind.MALFORMED_FRAME, Severity.WARN, str(error), k, throttle=True)
            return
        if emergency.is_reset:
            self._event(EventKind.EMCY_RESET, Severity.OK, 'EMCY: ' + emergency.reason(), k)
        else:
            self._event(EventKind.EMCY, Severity.ERROR, 'EMCY: ' + emergency.reason(), k,
                        emergency.code)
            self._read_error_register(k, emergency.register)

    def _read_error_register(self, k, emcy_register):
        """Send the SDO upload request of 0x1001 to drive ``k`` (answer in read())."""
        if self._hb_state[k] not in (nmt.NmtState.OPERATIONAL, nmt.NmtState.PRE_OPERATIONAL):
            return      # STOPPED (or unknown): SDO not allowed
        bus_name = self._bus_of[k]
        if bus_name in self._bus_off:
            return
        self._emcy_register[k] = emcy_register
        try:
            self.buses[bus_name].send(self._error_register_msgs[k], timeout=0.0)
        except can.CanError as error:
            self._emcy_register[k] = None
            self._send_failed(bus_name, error)

    def _on_sdo_response(self, k, key, msg, wall):
        expected = self._emcy_register[k]
        data = msg.data
        if expected is None or len(data) != 8:
            self.counters['unknown'] += 1
            return
        command, index, subindex, payload = _SDO_REQUEST.unpack(bytes(data))
        if (index, subindex) != (od.OD_ERROR_REGISTER, 0):
            self.counters['unknown'] += 1
            return
        self._emcy_register[k] = None
        if command == od.SDO_ABORT:
            self._event(EventKind.ERROR_REGISTER, Severity.WARN,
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
        self._event(EventKind.ERROR_REGISTER, Severity.WARN if register else Severity.OK,
                    message, k, register)

    def _on_error_frame(self, bus_name, msg):
        self.counters['error_frames'] += 1
        cls = msg.arbitration_id
        status = msg.data[1] if len(msg.data) > 1 else 0
        if cls & CAN_ERR_BUSOFF:
            self._bus_off.add(bus_name)
            self.events.push(Event(EventKind.BUS_OFF, Severity.ERROR, self._clock(),
                                   'bus off: its drives are unreachable', bus_name,
                                   code=cls))
            self._enter_fault()
        elif cls & CAN_ERR_RESTARTED or (cls & CAN_ERR_CRTL and status & CAN_ERR_CRTL_ACTIVE):
            self._bus_off.discard(bus_name)
            self.events.push(Event(EventKind.BUS_RECOVERED, Severity.OK, self._clock(),
                                   'CAN controller back to error active', bus_name,
                                   code=cls))
        elif cls & CAN_ERR_CRTL and status & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE):
            self.events.push(Event(EventKind.BUS_ERROR_PASSIVE, Severity.WARN, self._clock(),
                                   'CAN controller error passive (check termination and '
                                   'wiring)', bus_name, code=cls))
        elif cls & CAN_ERR_CRTL and status & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING):
            self.events.push(Event(EventKind.BUS_ERROR_WARNING, Severity.WARN, self._clock(),
                                   'CAN error counters above the warning limit', bus_name,
                                   code=cls))

    def _check_heartbeats(self, now):
        if self.mode is BridgeMode.UNCONFIGURED:
            return
        timeout = self.config.heartbeat_timeout
        for k in range(self.n):
            seen = self._hb_time[k]
            if not self._hb_lost[k] and seen is not None and now - seen > timeout:
                self._hb_lost[k] = True
                self._event(EventKind.HEARTBEAT_LOST, Severity.ERROR,
                            'no heartbeat for %.0f ms (consumer time %.0f ms)'
                            % (1e3 * (now - seen), 1e3 * timeout), k)

    def _advance_states(self, now):
        cache = self._state_of_statusword
        for k in range(self.n):
            if not self._fresh_list[k]:
                continue
            statusword = self._sw_list[k]
            state = cache.get(statusword)
            if state is None:
                try:
                    state = cia402.state_from_statusword(statusword)
                except cia402.StatuswordError as error:
                    self.counters['malformed'] += 1
                    self._event(EventKind.MALFORMED_FRAME, Severity.WARN, str(error), k,
                                throttle=True)
                    continue
                cache[statusword] = state
            previous = self._state[k]
            self._state[k] = state
            if state is previous:
                continue
            if state is State.FAULT and self.mode is not BridgeMode.RESETTING:
                self._event(EventKind.DRIVE_FAULT, Severity.ERROR,
                            'drive reports FAULT (statusword 0x%04X)' % self._statusword[k], k)
            elif (previous is State.OPERATION_ENABLED and self.mode is BridgeMode.ENABLED
                  and not (state is State.SWITCHED_ON
                           and self.command_mode is CommandMode.HOLD)):
                self._event(EventKind.DRIVE_FAULT, Severity.ERROR,
                            'drive left OPERATION_ENABLED on its own (now %s)' % state.name, k)
        if self.mode is BridgeMode.ENABLING:
            if all(s is State.OPERATION_ENABLED for s in self._state):
                self.mode = BridgeMode.ENABLED
                self._event(EventKind.ENABLED, Severity.OK, 'all drives OPERATION_ENABLED')
            elif now > self._enable_deadline:
                slow = [self.joints[k] for k in range(self.n)
                        if self._state[k] is not State.OPERATION_ENABLED]
                self.mode = BridgeMode.DISABLED
                self._event(EventKind.DISABLED, Severity.WARN,
                            'enable timed out after %.1f s: %s not OPERATION_ENABLED'
                            % (self.config.enable_timeout, slow))
        elif self.mode is BridgeMode.RESETTING:
            self._advance_reset(now)

    def _advance_reset(self, now):
        done = True
        for k in range(self.n):
            if self._state[k] is not State.FAULT:
                continue
            done = False
            if now - self._reset_started[k] > self.config.enable_timeout:
                if self._reset_attempt[k] >= self.config.fault_reset_retries:
                    self.mode = BridgeMode.FAULT
                    self._event(EventKind.FAULT_RESET_FAILED, Severity.ERROR,
                                'drive still in FAULT after %d reset attempts'
                                % self._reset_attempt[k], k)
                    return
                self._reset_attempt[k] += 1
                self._reset_started[k] = now
                self._reset_phase[k] = 0
        lost = [self.joints[k] for k in range(self.n) if self._hb_lost[k]]
        if done and not lost and not self._bus_off:
            self.mode = BridgeMode.DISABLED
            self._event(EventKind.FAULT_CLEARED, Severity.OK, 'fault reset done')
        elif done and now > self._reset_deadline:
            self.mode = BridgeMode.FAULT
            self._event(EventKind.FAULT_RESET_FAILED, Severity.ERROR,
                        'fault reset incomplete after %.1f s: no heartbeat from %s, buses '
                        'off: %s' % (self.config.enable_timeout * self.config.fault_reset_retries,
                                     lost, sorted(self._bus_off)))

    # -------------------------------------------------------------- write
    def write(self, torques, mode=CommandMode.TORQUE):
        """
        Send one cycle of drive commands (RPDO1 per drive, then SYNC if configured).

        Parameters
        ----------
        torques : array_like, shape (8,)
            Winch torques [N m] (Eq. (60)'s tau, positive pays cable out);
            clamped to ``torque_limit_nm``.  Used only in mode ENABLED.
        mode : CommandMode
            TORQUE, HOLD (disable operation: the drives brake), QUICK_STOP or
            DISABLED (values of cdpr_msgs/ControlSamples MODE_*).

        Notes
        -----
        Non-finite or wrongly shaped torques quick-stop every drive (event
        BAD_COMMAND).  Never blocks.

        """
        self._cycles_since_write = 0
        mode = CommandMode(mode)
        self.command_mode = mode
        permille = self._permille
        permille[:] = 0.0
        bridge_mode = self.mode
        active = bridge_mode in (BridgeMode.ENABLED, BridgeMode.ENABLING)
        if mode is CommandMode.QUICK_STOP and active:
            self.quick_stop('quick stop commanded')
            bridge_mode = self.mode
        elif mode is CommandMode.DISABLED and active:
            self.disable()
            bridge_mode = self.mode
        active = bridge_mode in (BridgeMode.ENABLED, BridgeMode.ENABLING)
        if mode is CommandMode.TORQUE and active:
            # While ENABLING the torque goes out too, so that a drive entering
            # OPERATION_ENABLED applies it at once (bumpless: the load does not
            # drop for a cycle on zero torque when the brake releases).
            torque = self._torque
            try:
                torque[:] = torques
                ok = bool(np.isfinite(torque).all())
            except (ValueError, TypeError):
                ok = False
            if not ok:
                self._event(EventKind.BAD_COMMAND, Severity.ERROR,
                            'torque command is not %d finite numbers: quick stop' % self.n)
                return
            limit = self.torque_limit
            if (np.abs(torque) > limit).any():
                self.counters['clamped'] += 1
                self._event(EventKind.TORQUE_CLAMPED, Severity.WARN,
                            'torque command clamped to +-%s N m' % limit.tolist(),
                            throttle=True)
                np.clip(torque, -limit, limit, out=torque)
            np.multiply(torque, self.permille_per_nm, out=permille)
            np.rint(permille, out=permille)
            if bridge_mode is BridgeMode.ENABLED:
                self._controlword[:] = [_CW_ENABLE] * self.n
            else:
                self._enabling_controlwords()
        elif bridge_mode is BridgeMode.ENABLED:        # HOLD
            self._controlword[:] = [_CW_DISABLE_OPERATION] * self.n
        elif bridge_mode is BridgeMode.ENABLING:
            self._enabling_controlwords()
        elif bridge_mode is BridgeMode.RESETTING:
            for k in range(self.n):
                if self._state[k] is State.FAULT:
                    # Rising edge of bit 7: one cycle at 0, then 0x80.
                    self._controlword[k] = (_CW_DISABLE_VOLTAGE if self._reset_phase[k] == 0
                                            else _CW_FAULT_RESET)
                    self._reset_phase[k] = 1
                else:
                    self._controlword[k] = _CW_DISABLE_VOLTAGE
        elif bridge_mode is BridgeMode.FAULT:
            self._controlword[:] = [_CW_QUICK_STOP] * self.n
        elif bridge_mode is BridgeMode.DISABLED:
            self._controlword[:] = [_CW_SHUTDOWN] * self.n
        else:
            return      # not booted: nothing on the bus
        self._send_rpdos(permille)

    def _enabling_controlwords(self):
        for k in range(self.n):
            command = cia402.NEXT_COMMAND_TO_ENABLE.get(self._state[k])
            self._controlword[k] = (_CW_ENABLE if command is None or command is
                                    cia402.Command.FAULT_RESET
                                    else cia402.controlword_for(command))

    def _send_all(self, controlword):
        self._controlword[:] = [controlword] * self.n
        self._permille[:] = 0.0
        self._send_rpdos(self._permille)

    def _send_rpdos(self, permille):
        pack = pdo.RPDO1_STRUCT.pack_into
        buses = self.buses
        for k in range(self.n):
            bus_name = self._bus_of[k]
            if bus_name in self._bus_off:
                continue
            msg = self._rpdo_msgs[k]
            pack(msg.data, 0, self._controlword[k], int(permille[k]))
            try:
                buses[bus_name].send(msg, timeout=0.0)
            except can.CanError as error:
                self._send_failed(bus_name, error)
        if self.config.sync_mode == 'bridge':
            for bus_name, bus in buses.items():
                if bus_name in self._bus_off:
                    continue
                try:
                    bus.send(self._sync_msg, timeout=0.0)
                except can.CanError as error:
                    self._send_failed(bus_name, error)

    def _send_failed(self, bus_name, error):
        self.counters['send_failed'] += 1
        key = (EventKind.BUS_SEND_FAILED, bus_name)
        now = self._clock()
        if now - self._last_event.get(key, -1e9) >= EVENT_THROTTLE:
            self._last_event[key] = now
            self.events.push(Event(EventKind.BUS_SEND_FAILED, Severity.ERROR, now,
                                   'send failed on %s: %s' % (bus_name, error), bus_name))
        if self.mode not in (BridgeMode.FAULT, BridgeMode.UNCONFIGURED):
            self.mode = BridgeMode.FAULT

    # ------------------------------------------------------------ queries
    @property
    def states(self):
        """Return the CiA 402 state of every drive (last statusword)."""
        return tuple(self._state)

    def run_cycles(self, count, torques=None, mode=CommandMode.TORQUE, sleep=None):
        """
        Run ``count`` read/write cycles at the control period (bring-up helper, blocking).

        Returns the last :class:`Feedback`.
        """
        torques = np.zeros(self.n) if torques is None else torques
        fb = None
        for _ in range(int(count)):
            fb = self.read()
            self.write(torques, mode)
            time.sleep(self._period if sleep is None else sleep)
        return fb


def interpolation_period(period):
    """
    Return (value u8, exponent i8) of 0x60C2 for ``period`` [s]: value * 10**exponent.

    Raises
    ------
    ValueError
        If no exact 1..255 mantissa with exponent -1..-6 exists.

    """
    for exponent in range(-1, -7, -1):
        value = period / 10.0 ** exponent
        if abs(value - round(value)) < 1e-9 * max(1.0, value) and 1 <= round(value) <= 255:
            return int(round(value)), exponent
    raise ValueError('interpolation period %r s has no u8 mantissa with exponent -1..-6'
                     % (period,))


def open_buses(config, interface=None, channels=None, **kwargs):
    """Open one python-can bus per configured bus (``interface`` overrides the config)."""
    interface = config.interface if interface is None else interface
    channels = dict(config.channels if channels is None else channels)
    buses = {}
    for name in config.bus_names:
        options = dict(kwargs)
        if interface == 'virtual':
            options.setdefault('receive_own_messages', False)
        buses[name] = can.Bus(interface=interface, channel=channels[name], **options)
    return buses
