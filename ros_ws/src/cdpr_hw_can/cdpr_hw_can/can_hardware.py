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
The CiA 402 drives on CAN behind the loop's hardware interface (ros2_control style).

:class:`CanDriveHardware` is what the controller's real-time loop calls
(:class:`cdpr_hardware_interface.hardware_interface.HardwareInterface`) and what the drive
bridge's lifecycle node drives through the ros2_control hardware life cycle:

============  ==============================================================
``configure``  open the buses, NMT + SDO boot of every drive
               (:meth:`cdpr_hw_can.drive_bridge.DriveBridge.boot`, blocking),
               drives parked; feedback and heartbeats are read from now on
``activate``   enable torque control (CiA 402 enable, needs a homing)
``deactivate`` park the drives (no torque, brakes hold)
``cleanup``    quick stop, close the buses
============  ==============================================================

Every cycle ``read`` drains the buses (:meth:`DriveBridge.read`) and ``write``
sends one RPDO1 per drive and the SYNC (:meth:`DriveBridge.write`). The
measurement is *valid* only while the bridge is active, homed and every drive
enabled: otherwise the controller does not engage, or faults on the missing
feedback, and nothing moves. The controller's modes map onto the drives as:
TORQUE -> torque; HOLD and DISABLED (controller not engaged) -> hold (CiA 402
disable operation: the brakes hold, the drive stays switched on); QUICK_STOP
-> quick stop (the bridge stays in FAULT until a fault reset). Parking is the
life cycle's business, never the controller's.

The slow transitions run on the executor thread and hold :attr:`lock`; the
loop only *tries* the lock and skips the bus for a cycle when a transition
holds it (no blocking lock in the 1 kHz path).

``simulate_drives``: with in-process channels (python-can interface
``cdpr_loopback``, :mod:`cdpr_hw_can.loopback_bus`) the bridge's buses exist only
inside this process, so the simulated CiA 402 drives
(:class:`cdpr_hw_can.sim_can_robot.SimCanRobot`, driving the simulated robot
at the configuration's home pose, in real time: ``real_time``) run here, on
private channels, for tests and demonstrations of the CAN path without hardware.
They are polled by the loop thread itself after each write
(:meth:`SimCanRobot.poll`: they answer the RPDOs and the SYNC within the cycle),
not by threads of their own, which would contend with the loop for the
interpreter lock; between cycles of a life-cycle transition (boot's SDO
exchanges) the loop keeps polling them.
"""

import threading
import time
import uuid

from cdpr_hardware_interface.hardware_interface import DriveMode, HardwareInterface, ReturnType
from cdpr_hw_can import drive_bridge
from cdpr_hw_can.drive_bridge import BridgeMode
import numpy as np

#: Controller drive mode -> the mode the bridge is told (see the module docstring).
COMMAND_OF_MODE = {
    DriveMode.TORQUE: DriveMode.TORQUE,
    DriveMode.HOLD: DriveMode.HOLD,
    DriveMode.DISABLED: DriveMode.HOLD,
    DriveMode.QUICK_STOP: DriveMode.QUICK_STOP,
}


class CanHardwareError(ValueError):
    """A life-cycle request that the hardware's state does not allow."""


class CanDriveHardware(HardwareInterface):
    """
    The drive bridge as the loop's hardware (module docstring).

    Parameters
    ----------
    winch_radius : array_like, shape (8,)
        r_w of each winch [m] (``RobotParams.r_w``).
    plant_factory : callable, optional
        ``plant_factory(home_pose) -> plant`` of the simulated drives
        (``simulate_drives``); default: the simulated robot of the robot parameters.

    """

    def __init__(self, winch_radius, plant_factory=None):
        """Nothing is open until :meth:`configure`."""
        self.winch_radius = np.asarray(winch_radius, dtype=float)
        self.plant_factory = plant_factory
        self.lock = threading.Lock()
        self._simulator_lock = threading.Lock()
        self.bridge = None
        self.config = None
        self.buses = {}
        self.simulator = None
        self.active = False
        self._applied = np.zeros(len(self.winch_radius))
        self._zero = np.zeros(len(self.winch_radius))
        self._reenable = False    # enable again once a fault reset has finished
        self._loop_polls = False  # the loop polls the simulated drives itself
        self.skipped_cycles = 0

    # ------------------------------------------------------------ life cycle
    def configure(self, config, interface=None, simulate_drives=False):
        """
        Open the buses and boot every drive (blocking: executor thread only).

        Parameters
        ----------
        config : CanConfig
            Buses, drives, rates (bus load checked by the bridge).
        interface : str, optional
            python-can interface instead of the configuration's.
        simulate_drives : bool
            Start simulated CiA 402 drives on private in-process channels.

        Raises
        ------
        ValueError, OSError, can.CanError
            Bus load over the ceiling, no bus, a drive that does not boot.

        """
        with self.lock:
            if self.bridge is not None:
                raise CanHardwareError('already configured: clean up first')
            if simulate_drives:
                tag = uuid.uuid4().hex[:8]
                # Private in-process channels (loopback_bus: virtual's semantics at
                # a fraction of its cost per frame, for the 1 kHz loop thread).
                config = config.replace(
                    interface='cdpr_loopback', sync_mode='bridge',
                    channels={name: 'cdpr-%s-%s' % (name, tag) for name in config.bus_names})
                interface = None
            try:
                if simulate_drives:
                    simulator = self._make_simulator(config)
                    with self._simulator_lock:
                        self.simulator = simulator
                    # The loop may not run yet (a configure request served before
                    # the controller's loop thread started, or a process without a
                    # loop): the drives answer the boot's SDOs, and send their
                    # heartbeats, from a thread until the loop polls them itself.
                    self._loop_polls = False
                    threading.Thread(target=self._poll_while, daemon=True,
                                     name='cdpr_sim_drives_until_the_loop_runs').start()
                self.buses = drive_bridge.open_buses(config, interface=interface)
                bridge = drive_bridge.DriveBridge(config, self.winch_radius, self.buses)
                bridge.boot()
            except BaseException:
                self._close()
                raise
            self.config = config
            self.bridge = bridge
            self.active = False

    def _make_simulator(self, config):
        from cdpr_hw_can import sim_can_robot
        plant = self.plant_factory(config.home_pose)
        # The loop runs at its real period: the plant keeps time through skipped cycles.
        return sim_can_robot.SimCanRobot(config, plant, sim_can_robot.open_sim_buses(config),
                                         real_time=True)

    def _poll_while(self):
        # Until the loop polls (or the simulator goes): then the loop's thread alone.
        while not self._loop_polls and self.simulator is not None:
            self._poll_simulator(loop=False)
            time.sleep(5e-4)

    def _poll_simulator(self, loop=True):
        # The simulated drives answer (never during their set-up or removal).
        if loop:
            self._loop_polls = True
        if self.simulator is None or not self._simulator_lock.acquire(blocking=False):
            return
        try:
            if self.simulator is not None:
                self.simulator.poll()
        finally:
            self._simulator_lock.release()

    def activate(self):
        """
        Enable torque control (non-blocking: the cycle steps the drives to enabled).

        Raises
        ------
        homing.CalibrationError
            No valid homing calibration.
        CanHardwareError, drive_bridge.BridgeError
            Not configured, a fault active, a drive without heartbeat.

        """
        bridge = self.configured_bridge()
        bridge.enable()
        self._reenable = False
        self.active = True

    def deactivate(self):
        """Park the drives: no torque, brakes hold; feedback is still read."""
        self.active = False
        bridge = self.bridge
        if bridge is not None:
            bridge.disable()

    def cleanup(self):
        """Quick-stop the drives and close the buses (blocking while a cycle runs)."""
        with self.lock:
            self.active = False
            self._close()

    def _close(self):
        bridge, self.bridge = self.bridge, None
        if bridge is not None:
            bridge.shutdown()      # quick stop of every drive, periodic SYNC stopped
        for bus in self.buses.values():
            bus.shutdown()
        self.buses = {}
        with self._simulator_lock:
            simulator, self.simulator = self.simulator, None
        if simulator is not None:
            simulator.shutdown()

    def fault_reset(self):
        """
        Reset the drives' faults; while active, torque control comes back after the reset.

        Raises
        ------
        CanHardwareError, drive_bridge.BridgeError
            Not configured, or a bus still off.

        """
        self.configured_bridge().fault_reset()
        self._reenable = self.active

    def configured_bridge(self):
        """Return the bridge, or raise CanHardwareError before ``configure``."""
        bridge = self.bridge
        if bridge is None:
            raise CanHardwareError('drive bridge not configured (ros2 lifecycle set '
                                   '/drive_bridge configure)')
        return bridge

    # ----------------------------------------------------------------- loop
    def read(self, t, period, state):
        """Drain the buses; valid only while active, homed and every drive enabled."""
        if not self.lock.acquire(blocking=False):
            self.skipped_cycles += 1
            state.valid = False
            return ReturnType.OK
        try:
            bridge = self.bridge
            if bridge is None:
                state.valid = False
                return ReturnType.OK
            feedback = bridge.read()
            state.position[:] = feedback.lengths
            state.velocity[:] = feedback.velocities
            state.effort[:] = self._applied
            state.stamp = t
            state.valid = (self.active and feedback.calibrated
                           and bridge.mode is BridgeMode.ENABLED)
            return ReturnType.OK
        finally:
            self.lock.release()

    def write(self, t, period, torques, mode):
        """One RPDO1 per drive and the SYNC; parked drives get the parking controlwords."""
        if not self.lock.acquire(blocking=False):
            self.skipped_cycles += 1
            self._poll_simulator()
            return ReturnType.OK
        try:
            bridge = self.bridge
            if bridge is None:
                self._poll_simulator()
                return ReturnType.OK
            if self._reenable and bridge.mode is BridgeMode.DISABLED:
                self._reenable = False
                try:
                    bridge.enable()         # non-blocking: flags and checks only
                except (ValueError, OSError):
                    self.active = False     # the bridge queued the reason as an event
            if not self.active:
                self._applied[:] = 0.0
                bridge.write(self._zero, DriveMode.DISABLED)
            else:
                command = COMMAND_OF_MODE[DriveMode(mode)]
                if command is DriveMode.TORQUE:
                    self._applied[:] = torques
                else:
                    self._applied[:] = 0.0
                bridge.write(torques, command)
            self._poll_simulator()
            return ReturnType.ERROR if bridge.mode is BridgeMode.FAULT else ReturnType.OK
        finally:
            self.lock.release()

    def loop_stopped(self):
        """Quick-stop every drive: the loop no longer commands them."""
        bridge = self.bridge
        if bridge is not None and bridge.mode is not BridgeMode.UNCONFIGURED:
            bridge.quick_stop('control loop stopped')
        self.active = False
