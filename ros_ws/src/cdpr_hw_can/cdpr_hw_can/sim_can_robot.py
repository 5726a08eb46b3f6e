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
Eight simulated CiA 402 drives on python-can buses, driving a plant.

The "simulated over CAN" mode: the drive bridge talks to these drives exactly
as to the real ones (same buses, node ids, PDOs), through an in-process
python-can interface (``cdpr_loopback`` of :mod:`cdpr_hw_can.loopback_bus`, or
``virtual``) or ``udp_multicast`` across processes.
At each SYNC the drives of that bus send their TPDOs and latch their torque;
once every live bus has seen its SYNC of the cycle the plant advances by one
control period with the drives' winch torques. With ``real_time`` the plant also
keeps time with the clock: the world does not wait for a late master. At the first
SYNC of a cycle, before the drives sample their encoders for the TPDOs, the plant
first integrates the periods for which no SYNC came (a loop cycle skipped after an
overrun). During them, a drive applies the torque it applied last, as a drive
without a new set point keeps it (one plant step over the gap when every drive
produces torque), and a braked winch gets its brake torque again each period.
Without ``real_time`` the plant advances one period per SYNC, whatever the clock:
the lock-step rigs of the tests and benchmarks. A drive that does not produce
torque (not OPERATION_ENABLED) holds its winch like a holding brake, modelled
as the cable load torque -r_w f latched when torque stopped (the brake carries
the load) plus a stiff PD on the winch angle latched then.

The plant is any object with the ``SimulatedRobot`` interface of the contract
(``step(motor_torques, dt)``, ``motor_angles``, ``motor_velocities``);
:func:`simulated_robot_plant` builds the robot's plant, the class that a package
registers as ``robot`` in the entry-point group :data:`PLANT_GROUP`
(cdpr_simulation registers its ``SimulatedRobot``: the simulation depends on this
package, not the other way), and :class:`cdpr_hw_can.winch_plant.WinchPlant` is a
stand-in of this package's own.

Error, remote and extended (29-bit) frames are counted in ``ignored_frames``
and reach no drive. Every other frame reaches every drive of its bus: an
exception of one drive's frame handling is counted in ``drive_errors`` (the
last one kept in ``last_drive_error``) and does not keep the frame from the
others.
"""

import threading
import time

import can
from cdpr_common import plugins
from cdpr_hw_can import can_config, cia402, objects as od
from cdpr_hw_can.sim_cia402_drive import SimCia402Drive
import numpy as np

#: Entry-point group of the robot plant that the simulated drives move
#: (:func:`simulated_robot_plant`).
PLANT_GROUP = 'cdpr_hw_can.plants'

#: Longest catch-up of the plant (``real_time``), in periods (0.1 s): beyond it the
#: rest of the gap is lost, counted in ``lagged`` (a master that stopped sending SYNC
#: leaves the platform on its brakes, at rest).
MAX_CATCH_UP_PERIODS = 100

#: SocketCAN error-frame classes (linux/can/error.h), used by :meth:`inject_bus_off`.
CAN_ERR_CRTL = 0x00000004
CAN_ERR_BUSOFF = 0x00000040
CAN_ERR_RESTARTED = 0x00000100


def simulated_robot_plant(params, initial_pose=None, seed=0, config=None):
    """
    Return the robot plant registered as ``robot`` in :data:`PLANT_GROUP`, built.

    ``cdpr_simulation.simulated_robot.SimulatedRobot(params, config=..., initial_pose=...,
    seed=...)`` where cdpr_simulation is installed.

    Raises
    ------
    ValueError
        No plant is registered (cdpr_simulation is not installed): a configuration
        the drive bridge refuses, as any other (``configure`` fails, no motion).

    """
    plant_class = plugins.load_plugin(PLANT_GROUP, 'robot', what='robot plant',
                                      installed_with='cdpr_simulation')
    return plant_class(params, config=config, initial_pose=initial_pose, seed=seed)


def hold_gains_for(inertia, period):
    """
    Return PD gains (kp [N m/rad], kd [N m s/rad]) of the simulated holding brake.

    Chosen for the explicit 1-step discretisation at ``period`` [s]:
    kp dt^2 / I = 0.1, kd dt / I = 0.4 (well inside the stability region).
    """
    inertia = np.asarray(inertia, dtype=float)
    return 0.1 * inertia / period ** 2, 0.4 * inertia / period


class _BusListener(can.Listener):

    def __init__(self, robot, bus):
        self._robot = robot
        self._bus = bus

    def on_message_received(self, msg):
        self._robot.handle(self._bus, msg)

    def on_error(self, exc):
        # The sim must survive a bad frame or a closing bus; count it.
        self._robot.listener_errors += 1


class SimCanRobot:
    """The simulated drives of a :class:`CanConfig`, on the given buses, driving ``plant``."""

    def __init__(self, config, plant, buses, hold_gains=None, rpdo_timeout_syncs=20,
                 clock=time.monotonic, drive_options=None, real_time=False):
        """
        Create the drives (NMT pre-operational, encoders counting from here).

        Parameters
        ----------
        config : CanConfig
            Buses, node ids and unit parameters of the drives.
        plant : object
            ``SimulatedRobot``-like plant (see the module docstring).
        buses : dict
            Bus name -> python-can bus of the simulator side.
        hold_gains : tuple of array_like, optional
            (kp, kd) of the holding brake; by default from ``plant.inertia`` or
            ``plant.params.I_m``.
        rpdo_timeout_syncs : int
            SYNCs without RPDO before a drive faults (EMCY 0x8250).
        clock : callable
            Monotonic clock [s] for heartbeats (and the plant's time, ``real_time``).
        drive_options : dict, optional
            Joint index -> extra :class:`SimCia402Drive` arguments (``eds``,
            ``product_code``, ...): a drive of another identity.
        real_time : bool
            The plant integrates the periods without SYNC (module docstring): for
            drives that a loop at its real period drives. Off for lock-step rigs.

        """
        self.config = config
        self.plant = plant
        self.buses = dict(buses)
        missing = set(config.bus_names) - set(self.buses)
        if missing:
            raise can_config.CanConfigError('no simulator bus for %s' % sorted(missing))
        self._clock = clock
        self.real_time = bool(real_time)
        self._plant_time = None          # clock time of the plant's state (real_time)
        self.caught_up_periods = 0       # periods integrated without a SYNC
        self.lagged = 0                  # gaps longer than MAX_CATCH_UP_PERIODS
        self._lock = threading.RLock()
        self.drives = []
        self._bus_of = []
        drive_options = {} if drive_options is None else drive_options
        for k, drive in enumerate(config.drives):
            self.drives.append(SimCia402Drive(
                drive.node_id, self._sender(drive.bus), drive.rated_torque,
                drive.counts_per_rev, drive.gear_ratio, drive.sign, rpdo_timeout_syncs,
                **drive_options.get(k, {})))
            self._bus_of.append(drive.bus)
        self._drives_on = {b: [self.drives[k] for k in can_config.drives_on_bus(config, b)]
                           for b in config.bus_names}
        self._live_buses = {b for b in config.bus_names if self._drives_on[b]}
        self._synced = set()
        self.bus_off = set()
        self.cycles = 0
        self.send_errors = 0
        self.listener_errors = 0
        self.ignored_frames = 0          # error, remote and extended frames
        self.drive_errors = 0            # exceptions of a drive's frame handling
        self.last_drive_error = None
        self.dropped_rx = dict.fromkeys(config.bus_names, 0)
        self._drop_rx = dict.fromkeys(config.bus_names, 0)
        self._cycle_done = threading.Condition(self._lock)
        if hold_gains is None:
            inertia = getattr(plant, 'inertia', None)
            if inertia is None:
                inertia = plant.params.I_m
            hold_gains = hold_gains_for(inertia, config.period)
        self.hold_kp = np.broadcast_to(np.asarray(hold_gains[0], float), (8,)).copy()
        self.hold_kd = np.broadcast_to(np.asarray(hold_gains[1], float), (8,)).copy()
        self._hold_angle = np.asarray(plant.motor_angles, dtype=float).copy()
        params = getattr(plant, 'params', None)
        self._winch_radius = np.asarray(
            getattr(plant, 'winch_radius', None) if params is None else params.r_w, float)
        self._hold_torque = self._load_torques()
        self._sample_plant()
        for sim in self.drives:
            sim.position_counts()        # the encoder starts counting now
        self.applied_torques = np.zeros(len(self.drives))
        self._enabled = np.zeros(len(self.drives), dtype=bool)
        self._notifiers = []
        self._ticker = None
        self._running = False

    # -------------------------------------------------------------- wiring
    def _sender(self, bus_name):
        def send(arbitration_id, data):
            if bus_name in self.bus_off:
                return
            try:
                self.buses[bus_name].send(can.Message(
                    arbitration_id=arbitration_id, data=data, is_extended_id=False))
            except can.CanError:
                self.send_errors += 1
        return send

    def start(self):
        """Start receiving (one notifier thread per bus) and the heartbeat thread."""
        self._running = True
        for name, bus in self.buses.items():
            self._notifiers.append(can.Notifier(bus, [_BusListener(self, name)], timeout=0.01))
        self._ticker = threading.Thread(target=self._tick_loop, name='sim-can-heartbeat',
                                        daemon=True)
        self._ticker.start()

    def stop(self):
        """Stop the threads (the buses stay open)."""
        self._running = False
        for notifier in self._notifiers:
            notifier.stop(timeout=1.0)
        self._notifiers = []
        if self._ticker is not None:
            self._ticker.join(timeout=1.0)
            self._ticker = None

    def shutdown(self):
        """Stop the threads and shut the buses down."""
        self.stop()
        for bus in self.buses.values():
            bus.shutdown()

    def __enter__(self):
        """Start the simulator."""
        self.start()
        return self

    def __exit__(self, *exc):
        """Stop the simulator."""
        self.stop()

    def poll(self):
        """
        Handle every frame waiting on the simulator's buses and send due heartbeats.

        The alternative to :meth:`start`'s threads: called by the control loop's own
        thread after each write (``CanDriveHardware`` with ``simulate_drives``), the
        drives answer within the cycle and no other Python thread contends with
        the loop for the interpreter lock. Never blocks.
        """
        for name, bus in self.buses.items():
            while True:
                try:
                    msg = bus.recv(0.0)
                except can.CanError:
                    self.listener_errors += 1
                    break
                if msg is None:
                    break
                self.handle(name, msg)
        self.tick()

    def _tick_loop(self):
        while self._running:
            self.tick()
            time.sleep(0.002)

    def tick(self):
        """Send the heartbeats that are due."""
        now = self._clock()
        with self._lock:
            for sim in self.drives:
                sim.tick(now)

    # ------------------------------------------------------------ frames
    def handle(self, bus_name, msg):
        """Handle one frame received on ``bus_name`` (called by the notifier thread)."""
        if msg.is_error_frame or msg.is_remote_frame or msg.is_extended_id:
            # Not CANopen objects (29-bit frames included, whatever their id).
            self.ignored_frames += 1
            return
        with self._lock:
            if bus_name in self.bus_off:
                return
            if self._drop_rx[bus_name] > 0:
                self._drop_rx[bus_name] -= 1
                self.dropped_rx[bus_name] += 1
                return
            now = self._clock()
            data = bytes(msg.data)
            is_sync = msg.arbitration_id == od.COB_SYNC and not data
            if is_sync and not self._synced:
                self._catch_up(now)      # before the drives sample for their TPDOs
            for sim in self._drives_on[bus_name]:
                # Every drive sees the frame, whatever another one does with it.
                try:
                    sim.on_frame(msg.arbitration_id, data, now)
                except Exception as error:   # noqa: B902 - a defect of one drive only
                    self.drive_errors += 1
                    self.last_drive_error = error
            if is_sync:
                self._synced.add(bus_name)
                if self._live_buses - self.bus_off <= self._synced:
                    self._synced.clear()
                    self._step()

    def _sample_plant(self):
        angles = np.asarray(self.plant.motor_angles, dtype=float)
        velocities = np.asarray(self.plant.motor_velocities, dtype=float)
        for k, sim in enumerate(self.drives):
            sim.angle = float(angles[k])
            sim.velocity = float(velocities[k])
        return angles, velocities

    def _load_torques(self):
        # Winch torque of the cable load, -r_w f (Eq. 60 at rest); pairs summed (Eq. 33).
        f = np.asarray(self.plant.tensions, dtype=float)
        if f.shape == (12,):
            f = f.reshape(4, 3)
            f = np.concatenate([f[:, 0] + f[:, 1], f[:, 2]])
        return -self._winch_radius * f

    def _step(self):
        # One period under the torques the drives latched at this SYNC.
        angles, velocities = self._sample_plant()
        enabled = np.array([sim.torque_enabled for sim in self.drives])
        set_points = np.array([sim.winch_torque for sim in self.drives])
        self._advance(enabled, set_points, angles, velocities)
        if self._plant_time is not None:
            self._plant_time += self.config.period
        self.cycles += 1
        self._cycle_done.notify_all()

    def _advance(self, enabled, set_points, angles, velocities):
        # One period: the drives' torques where enabled, the holding brakes elsewhere
        # (the load torque latched when torque stopped, plus the PD on the angle).
        self._hold_angle[enabled] = angles[enabled]
        self._hold_torque[enabled] = np.nan
        latch = ~enabled & np.isnan(self._hold_torque)
        if latch.any():
            self._hold_torque[latch] = self._load_torques()[latch]
        brakes = (self._hold_torque + self.hold_kp * (self._hold_angle - angles)
                  - self.hold_kd * velocities)
        torques = np.where(enabled, set_points, brakes)
        self._enabled = enabled
        self.applied_torques = torques
        self.plant.step(torques, self.config.period)
        return self._sample_plant()

    def _catch_up(self, now):
        # real_time: integrate the whole periods from the plant's time to ``now``
        # under what the drives applied last (the enabled drives' set points held,
        # the brakes recomputed each period). Whole periods: the SYNCs lie on the
        # loop's grid of periods; a SYNC's jitter is no physical time to integrate.
        if not self.real_time:
            return
        period = self.config.period
        if self._plant_time is None:
            self._plant_time = now
            return
        periods = int(round((now - self._plant_time) / period))
        if periods <= 0:
            return
        if periods > MAX_CATCH_UP_PERIODS:
            self.lagged += 1
            periods = MAX_CATCH_UP_PERIODS
            self._plant_time = now
        else:
            self._plant_time += periods * period
        self.caught_up_periods += periods
        if self._enabled.all():
            # Constant torques: one plant step over the gap (the plant sub-steps it),
            # so that a late loop does not pay a step per period it missed.
            self.plant.step(self.applied_torques, periods * period)
            self._sample_plant()
            return
        set_points = self.applied_torques.copy()
        angles, velocities = self._sample_plant()
        for _ in range(periods):
            angles, velocities = self._advance(self._enabled, set_points, angles, velocities)

    def wait_cycles(self, count, timeout=1.0):
        """Block until ``cycles`` reaches ``count``; return True if it did."""
        deadline = time.monotonic() + timeout
        with self._cycle_done:
            while self.cycles < count:
                remaining = deadline - time.monotonic()
                if remaining <= 0.0:
                    return False
                self._cycle_done.wait(remaining)
        return True

    # ----------------------------------------------------- fault injection
    def drive(self, joint_index):
        """Return the :class:`SimCia402Drive` of joint ``joint_index`` (JOINT_NAMES order)."""
        return self.drives[joint_index]

    def inject_emcy(self, joint_index, code=0x2310, register=0x03):
        """Fault a drive with an EMCY (default: over-current)."""
        with self._lock:
            self.drives[joint_index].inject_fault(code, register)

    def lose_heartbeat(self, joint_index):
        """Stop a drive's heartbeat (its PDOs keep flowing)."""
        with self._lock:
            self.drives[joint_index].heartbeat_enabled = False

    def silence(self, joint_index, silent=True):
        """Make a drive vanish from the bus (power loss, cut cable) or come back."""
        with self._lock:
            self.drives[joint_index].silent = silent

    def drop_frames(self, bus_name, count):
        """Lose the next ``count`` frames received on ``bus_name``."""
        with self._lock:
            self._drop_rx[bus_name] += int(count)

    def drop_tpdos(self, joint_index, count):
        """Do not send a drive's next ``count`` TPDO frames."""
        with self._lock:
            self.drives[joint_index].drop_tpdos(count)

    def wrong_pdo_length(self, joint_index, count=1):
        """Send a drive's next ``count`` TPDO frames one byte short."""
        with self._lock:
            self.drives[joint_index].corrupt_tpdo_length(count)

    def inject_bus_off(self, bus_name):
        """
        Take ``bus_name`` off the bus: error frame to the bridge, then silence.

        The drives on it see their master vanish and fault (communication error).
        """
        with self._lock:
            self.buses[bus_name].send(can.Message(
                arbitration_id=CAN_ERR_BUSOFF, is_error_frame=True, is_extended_id=False,
                data=bytes(8)))
            self.bus_off.add(bus_name)
            for sim, bus in zip(self.drives, self._bus_of):
                if bus == bus_name:
                    sim.state = cia402.State.FAULT
                    sim.values[(od.OD_ERROR_CODE, 0)] = 0x8140

    def recover_bus(self, bus_name):
        """Bring ``bus_name`` back (controller restarted); its drives report EMCY 0x8140."""
        with self._lock:
            self.bus_off.discard(bus_name)
            self.buses[bus_name].send(can.Message(
                arbitration_id=CAN_ERR_RESTARTED, is_error_frame=True, is_extended_id=False,
                data=bytes(8)))
            for sim, bus in zip(self.drives, self._bus_of):
                if bus == bus_name:
                    sim.send_emcy(0x8140, 0x11)   # recovered from bus off


def open_sim_buses(config, interface=None, channels=None):
    """Open the simulator's side of every bus of ``config`` (python-can)."""
    interface = config.interface if interface is None else interface
    channels = dict(config.channels if channels is None else channels)
    buses = {}
    for name in config.bus_names:
        kwargs = {'receive_own_messages': False} if interface == 'virtual' else {}
        buses[name] = can.Bus(interface=interface, channel=channels[name], **kwargs)
    return buses
