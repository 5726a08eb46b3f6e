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

* bring-up (:meth:`DriveBridge.boot`, the SDO work in :mod:`cdpr_hw_can.bringup`):
  NMT and SDO configuration of every drive through the ``canopen`` library
  (blocking waits are fine here), each node's object dictionary built from its
  EDS / DCF (``drives.eds``).  First every node's identity is read, 0x1000
  device type (against the EDS) and 0x1018 vendor id, product code, revision
  number (against ``drives.vendor_ids``, ``product_codes``,
  ``revision_numbers``): one wrong node and no drive is configured or started,
  :class:`DriveBootError` names the node and the values, the bridge stays
  UNCONFIGURED (enable refused).  Then: mode of operation cyclic synchronous
  torque (0x6060 = 10), interpolation period 0x60C2, communication cycle 0x1006,
  heartbeat 0x1017, max torque 0x6072, PDO mapping of :mod:`cdpr_hw_can.pdo`
  with transmission type 1; then NMT start.
  canopen's notifiers are stopped afterwards: the cyclic path owns the buses.
* the cycle: :meth:`DriveBridge.read` drains every bus without blocking and
  decodes TPDOs, heartbeats, EMCY and error frames into preallocated arrays;
  :meth:`DriveBridge.write` packs one RPDO1 per drive (hand-packed
  :class:`struct.Struct`, measured faster than canopen's PDO objects, see
  ``benchmarks/bench_can.py``) and, in ``sync_mode: bridge``, one SYNC per
  bus.  The CiA 402 state machine advances one controlword per cycle
  (enable, quick stop, fault reset with retries); nothing waits.

The bridge composes one object per concern and adds the units (:mod:`cdpr_hw_can.units`),
the calibration (:mod:`cdpr_hw_can.homing`) and the requests of its callers:

* :class:`cdpr_hw_can.dispatch.Dispatcher` and :class:`~cdpr_hw_can.dispatch.TpdoConsumer`:
  the receive path, COB-ID -> handler, and the TPDOs with their timestamp checks;
* :class:`cdpr_hw_can.supervision.Supervision`: heartbeat / boot-up / NMT state,
  EMCY (and the read of the error register 0x1001 after one), bus state from error
  frames, the event queue and the safe reaction;
* :class:`cdpr_hw_can.cia402_sequencer.Cia402Sequencer`: the pure CiA 402 device
  control, statuswords in, controlwords out, the mode of the bridge;
* :class:`cdpr_hw_can.producer.Producer`: RPDO1 per drive and SYNC per bus;
* :mod:`cdpr_hw_can.bringup`: the blocking SDO configuration of :meth:`DriveBridge.boot`.

Faults arrive as typed :class:`cdpr_hw_can.events.Event` in a bounded queue
(:meth:`DriveBridge.drain_events`); those of :data:`events.FAULT_KINDS` put
every drive in quick stop (the safe state: torque off, drive brakes) until
:meth:`DriveBridge.fault_reset` and :meth:`DriveBridge.enable`.  Torque
control is refused until a valid homing calibration exists.

What the receive path refuses is counted in :attr:`DriveBridge.counters`, never
raised, never decoded (:mod:`cdpr_hw_can.dispatch`): extended and remote frames,
ids of no configured object, TPDOs with an implausible timestamp (``stale``,
``bad_stamp``) or older than the previous one (``out_of_order``; a wall clock
stepped back resynchronises the order check, ``clock_steps``).  A clock step
therefore costs at most the frames in flight at that moment.  A wall clock that
stays wrong (frozen, or far off the frames' stamps) refuses every TPDO: the
feedback stops being ``fresh`` (counted in ``missed_tpdo``) and the controller's
feedback timeout takes the robot to its safe state, as for any loss of feedback.
Nothing here faults the drives on its own.
"""

import dataclasses
import time

import can
from cdpr_hardware_interface.hardware_interface import DriveMode
from cdpr_hw_can import bringup, busload, homing, nmt, objects as od, units
from cdpr_hw_can.bringup import DriveBootError, interpolation_period
from cdpr_hw_can.cia402_sequencer import BridgeMode, Cia402Sequencer, CW_QUICK_STOP
from cdpr_hw_can.dispatch import Dispatcher, TpdoConsumer
from cdpr_hw_can.events import EventKind, Severity
from cdpr_hw_can.producer import Producer
from cdpr_hw_can.supervision import Supervision
import numpy as np

__all__ = ('BridgeError', 'BridgeMode', 'DriveBootError', 'DriveBridge', 'Feedback',
           'interpolation_period', 'open_buses')

#: Bridge modes in which the drives take torque commands.
_ACTIVE = (BridgeMode.ENABLED, BridgeMode.ENABLING)


class BridgeError(ValueError):
    """A request the bridge refuses in its current state (the message says why)."""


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
        self.counters = dict.fromkeys((
            'stale', 'out_of_order', 'bad_stamp', 'clock_steps', 'malformed', 'unknown',
            'extended', 'clamped', 'send_failed', 'missed_tpdo', 'error_frames', 'foreign',
            'cycles'), 0)
        # The concerns (module docstring), sharing the counters and one event sink.
        self.supervision = supervision = Supervision(
            config, self.counters, clock, armed=self._armed, safe_reaction=self._enter_fault,
            send=lambda k, msg: self.producer.send_to(k, msg), on_reboot=self._on_reboot,
            event_queue_length=event_queue_length)
        self._event = event = supervision.event
        self.events = supervision.events
        self.sequencer = Cia402Sequencer(self.joints, config.enable_timeout,
                                         config.fault_reset_retries, event, self.counters)
        # Plausible TPDO ages [s]: -dispatch.FUTURE_STAMP_TOLERANCE <= wall - stamp <= this.
        self.tpdo = tpdo = TpdoConsumer(n, config.stale_cycles * self._period, self.counters,
                                        event, supervision.malformed)
        self.dispatcher = dispatcher = Dispatcher(self.buses, self.counters, event,
                                                  supervision.on_error_frame)
        for k, d in enumerate(drives):
            dispatcher.subscribe(d.bus, od.COB_TPDO1 + d.node_id, tpdo.on_tpdo1, k)
            dispatcher.subscribe(d.bus, od.COB_TPDO2 + d.node_id, tpdo.on_tpdo2, k)
            dispatcher.subscribe(d.bus, od.COB_HEARTBEAT + d.node_id,
                                 supervision.on_heartbeat_frame, k)
            dispatcher.subscribe(d.bus, od.COB_EMCY + d.node_id, supervision.on_emcy_frame, k)
            dispatcher.subscribe(d.bus, od.COB_SDO_TX + d.node_id, supervision.on_sdo_response,
                                 k)
        imu = config.imu
        if imu.enabled:
            # The IMU's TPDOs share a bus with drives; its own listener reads them.
            for number in range(imu.frames_per_sample):
                dispatcher.subscribe(imu.bus, od.COB_TPDO[number] + imu.node_id,
                                     dispatcher.on_foreign, -1)
        # Preallocated state of the cycle.
        self._statusword = np.zeros(n, dtype=np.int64)
        self._counts = np.zeros(n, dtype=np.int64)
        self._vel_counts = np.zeros(n, dtype=np.int64)
        self._fresh = np.zeros(n, dtype=bool)
        self._torque = np.zeros(n)
        self._permille = np.zeros(n)
        self._cycles_since_write = 0
        self.feedback = Feedback(
            time=0.0, lengths=np.full(n, np.nan), velocities=np.zeros(n),
            angles=np.zeros(n), counts=self._counts, statuswords=self._statusword,
            fresh=self._fresh)
        self.producer = Producer(config, self.buses, supervision.bus_off, self._send_failed)
        self.calibration = None
        self._offsets = np.full(n, np.nan)
        self.calibration_file = (config.calibration_file if calibration_file is None
                                 else calibration_file)
        self._load_calibration()

    # ------------------------------------------------------------- mode
    @property
    def mode(self):
        """Return the :class:`BridgeMode` (the sequencer's)."""
        return self.sequencer.mode

    @mode.setter
    def mode(self, mode):
        self.sequencer.mode = BridgeMode(mode)

    @property
    def command_mode(self):
        """Return the :class:`DriveMode` of the last :meth:`write`."""
        return self.sequencer.command_mode

    def _armed(self):
        return self.sequencer.mode is not BridgeMode.UNCONFIGURED

    # ------------------------------------------------------------ events
    def drain_events(self):
        """Return and remove the queued events, oldest first."""
        return self.events.drain()

    def _enter_fault(self):
        """Safe reaction: FAULT, and quick stop to every drive now if it was not."""
        if self.sequencer.enter_fault():
            self._send_all(CW_QUICK_STOP)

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

    def _on_reboot(self, k):
        if self.calibration is not None:
            self._drop_calibration('drive %s rebooted' % self.joints[k])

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
        seen = self.tpdo.seen
        if not all(seen):
            raise BridgeError('homing needs position feedback from every drive; none from %s'
                              % [j for j, s in zip(self.joints, seen) if not s])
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
        self.producer.stop_periodic_sync()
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
                    node = canopen.RemoteNode(self.node_ids[k],
                                              bringup.object_dictionary(config.drives[k]))
                    node.sdo.RESPONSE_TIMEOUT = config.sdo_timeout
                    network.add_node(node)
                    nodes.append((k, node))
            # Every node's identity first: a wrong node is never configured, and no
            # bus is started while one is wrong (the drives stay PRE-OPERATIONAL).
            for bus_name, network, nodes in networks:
                network.nmt.send_command(od.NMT_ENTER_PRE_OPERATIONAL)
            wrong = [bringup.identity_error(config.drives[k], node)
                     for _, _, nodes in networks for k, node in nodes]
            wrong = [message for message in wrong if message]
            if wrong:
                raise DriveBootError('; '.join(wrong))
            for bus_name, network, nodes in networks:
                for k, node in nodes:
                    max_permille = int(np.ceil(abs(self.torque_limit[k]
                                                   * self.permille_per_nm[k])))
                    bringup.configure_drive(config.drives[k], node, self._period,
                                            config.heartbeat_producer_ms, max_permille)
                network.nmt.send_command(od.NMT_START_REMOTE_NODE)
                for k, node in nodes:
                    bringup.wait_operational(config.drives[k], node, heartbeat_timeout)
                    self.supervision.heard(k, self._clock(), nmt.NmtState.OPERATIONAL)
                    self._event(EventKind.BOOTED, Severity.OK, 'drive configured, CST mode',
                                k)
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
                self.supervision.heard(
                    k, now - min(max(age, 0.0), self.config.heartbeat_timeout))
        self.mode = BridgeMode.DISABLED
        self.producer.start_periodic_sync()

    def shutdown(self):
        """Quick-stop every drive and stop the periodic SYNC (the buses stay open)."""
        if self.mode is not BridgeMode.UNCONFIGURED:
            self._send_all(CW_QUICK_STOP)
        self.producer.stop_periodic_sync()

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
        mode = self.sequencer.mode
        if mode is BridgeMode.UNCONFIGURED:
            raise BridgeError('drives not booted: call boot() first')
        if self.calibration is None:
            raise homing.CalibrationError(homing.how_to_home(self.config.home_pose))
        if mode in (BridgeMode.FAULT, BridgeMode.RESETTING):
            raise BridgeError('a fault is active: call fault_reset() and wait for mode '
                              'DISABLED before enable()')
        lost = self.supervision.lost_joints()
        if lost:
            raise BridgeError('no heartbeat from %s: check power and wiring' % lost)
        stopped = self.supervision.not_operational_joints()
        if stopped:
            raise BridgeError('drives %s are not NMT OPERATIONAL (rebooted?): call boot() '
                              'again' % stopped)
        self.sequencer.enable(self._clock())

    def disable(self):
        """Park every drive (shutdown: READY_TO_SWITCH_ON, no torque)."""
        self.sequencer.disable()

    def quick_stop(self, reason='quick stop requested'):
        """Quick-stop every drive now; the bridge stays in FAULT until fault_reset()."""
        self._event(EventKind.QUICK_STOP, Severity.WARN, reason)
        if self.sequencer.mode is not BridgeMode.UNCONFIGURED:
            self.sequencer.mode = BridgeMode.FAULT
            self._send_all(CW_QUICK_STOP)

    def fault_reset(self):
        """
        Request a fault reset of every drive (rising edge of controlword bit 7, retried).

        Raises
        ------
        BridgeError
            Not booted, or a bus still off (recover it first).

        """
        if self.sequencer.mode is BridgeMode.UNCONFIGURED:
            raise BridgeError('drives not booted: call boot() first')
        bus_off = self.supervision.bus_off
        if bus_off:
            raise BridgeError('bus %s is off: restart the CAN controller (ip link set <bus> '
                              'type can restart) before a fault reset' % sorted(bus_off))
        now = self._clock()
        self.supervision.recheck_heartbeats(now)
        self.sequencer.fault_reset(now)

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
        tpdo = self.tpdo
        tpdo.begin()
        self.dispatcher.drain(wall)
        fresh = tpdo.fresh
        self._statusword[:] = tpdo.statuswords
        self._counts[:] = tpdo.positions
        self._vel_counts[:] = tpdo.velocities
        self._fresh[:] = fresh
        now = self._clock()
        self.counters['cycles'] += 1
        sequencer = self.sequencer
        if sequencer.mode is not BridgeMode.UNCONFIGURED:
            self.supervision.check_heartbeats(now)
        self._cycles_since_write += 1
        if (sequencer.mode in _ACTIVE
                and self._cycles_since_write > self.config.watchdog_cycles):
            self._event(EventKind.WATCHDOG, Severity.ERROR,
                        'no drive command for %d cycles: quick stop'
                        % self._cycles_since_write)
        if sequencer.mode is BridgeMode.RESETTING:
            sequencer.advance(now, tpdo.statuswords, fresh, self.supervision.lost_joints(),
                              sorted(self.supervision.bus_off))
        else:
            sequencer.advance(now, tpdo.statuswords, fresh)
        fb = self.feedback
        fb.time = now
        np.multiply(self.length_per_count, self._counts, out=fb.lengths)
        fb.lengths += self._offsets
        np.multiply(self.length_per_count, self._vel_counts, out=fb.velocities)
        np.multiply(self.angle_per_count, self._counts, out=fb.angles)
        mode = fb.mode = sequencer.mode
        if mode is BridgeMode.ENABLED:
            self.counters['missed_tpdo'] += fresh.count(False)
        return fb

    # -------------------------------------------------------------- write
    def write(self, torques, mode=DriveMode.TORQUE):
        """
        Send one cycle of drive commands (RPDO1 per drive, then SYNC if configured).

        Parameters
        ----------
        torques : array_like, shape (8,)
            Winch torques [N m] (Eq. (60)'s tau, positive pays cable out);
            clamped to ``torque_limit_nm``.  Used only in mode ENABLED.
        mode : DriveMode
            TORQUE, HOLD (disable operation: the drives brake), QUICK_STOP or
            DISABLED (values of cdpr_msgs/ControlSamples MODE_*).

        Notes
        -----
        Non-finite or wrongly shaped torques quick-stop every drive (event
        BAD_COMMAND).  Never blocks.

        """
        self._cycles_since_write = 0
        mode = DriveMode(mode)
        sequencer = self.sequencer
        sequencer.command_mode = mode
        permille = self._permille
        permille[:] = 0.0
        if sequencer.mode in _ACTIVE:
            if mode is DriveMode.QUICK_STOP:
                self.quick_stop('quick stop commanded')
            elif mode is DriveMode.DISABLED:
                self.disable()
        torque = mode is DriveMode.TORQUE and sequencer.mode in _ACTIVE
        if torque:
            # While ENABLING the torque goes out too, so that a drive entering
            # OPERATION_ENABLED applies it at once (bumpless: the load does not
            # drop for a cycle on zero torque when the brake releases).
            torque_nm = self._torque
            try:
                torque_nm[:] = torques
                ok = bool(np.isfinite(torque_nm).all())
            except (ValueError, TypeError):
                ok = False
            if not ok:
                self._event(EventKind.BAD_COMMAND, Severity.ERROR,
                            'torque command is not %d finite numbers: quick stop' % self.n)
                return
            limit = self.torque_limit
            if (np.abs(torque_nm) > limit).any():
                self.counters['clamped'] += 1
                self._event(EventKind.TORQUE_CLAMPED, Severity.WARN,
                            'torque command clamped to +-%s N m' % limit.tolist(),
                            throttle=True)
                np.clip(torque_nm, -limit, limit, out=torque_nm)
            np.multiply(torque_nm, self.permille_per_nm, out=permille)
            np.rint(permille, out=permille)
        controlwords = sequencer.next_controlwords(torque)
        if controlwords is None:
            return      # not booted: nothing on the bus
        self.producer.send_rpdos(controlwords, permille)

    def _send_all(self, controlword):
        self.sequencer.set_all(controlword)
        self._permille[:] = 0.0
        self.producer.send_rpdos(self.sequencer.controlwords, self._permille)

    def _send_failed(self, bus_name, error):
        self.counters['send_failed'] += 1
        self.supervision.bus_event(EventKind.BUS_SEND_FAILED, Severity.ERROR,
                                   'send failed on %s: %s' % (bus_name, error), bus_name,
                                   throttle=True)
        if self.sequencer.mode not in (BridgeMode.FAULT, BridgeMode.UNCONFIGURED):
            self.sequencer.mode = BridgeMode.FAULT

    # ------------------------------------------------------------ queries
    @property
    def states(self):
        """Return the CiA 402 state of every drive (last statusword)."""
        return tuple(self.sequencer.states)

    def run_cycles(self, count, torques=None, mode=DriveMode.TORQUE, sleep=None):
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
