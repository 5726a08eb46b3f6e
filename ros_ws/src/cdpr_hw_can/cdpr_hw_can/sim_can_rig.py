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
A bench rig for the "simulated over CAN" mode: bridge + simulated drives on ``virtual``.

Used by the tests and the benchmark: the shipped configuration moved to
private virtual channels, the stand-in winch plant, and a lock-step cycle
(bridge read, bridge write, wait for the plant step). :class:`ScriptedBus` is the
bus of the tests that script the frames a bridge receives.
"""

import os
import uuid

from cdpr_hardware_interface.hardware_interface import DriveMode
from cdpr_hw_can import can_config, drive_bridge, sim_can_robot, winch_plant
import numpy as np

WINCH_RADIUS = 0.03      # [m]
INERTIA = 1.2e-4         # [kg m^2]
TENSION = 10.0           # [N]


def virtual_config(calibration_dir, **changes):
    """Return the shipped config on private virtual channels, SYNC sent by the bridge."""
    config = can_config.load_can_config()
    tag = uuid.uuid4().hex[:8]
    options = {
        'interface': 'virtual', 'sync_mode': 'bridge', 'stale_cycles': 1000,
        'heartbeat_producer_ms': 20, 'heartbeat_consumer_factor': 10.0,
        'channels': {name: '%s-%s' % (name, tag) for name in config.bus_names},
        'calibration_file': os.path.join(str(calibration_dir), 'calibration.json')}
    options.update(changes)
    return config.replace(**options)


class ScriptedBus:
    """A python-can bus stand-in: scripted incoming frames, sent frames recorded."""

    def __init__(self):
        """Create an empty script."""
        self.incoming = []
        self.sent = []

    def recv(self, timeout=None):
        """Return the next scripted frame, or None."""
        return self.incoming.pop(0) if self.incoming else None

    def send(self, msg, timeout=None):
        """Record (arbitration id, data) of a sent frame."""
        self.sent.append((msg.arbitration_id, bytes(msg.data)))


def make_plant():
    """Return the stand-in plant: 8 winches under 10 N cable tension."""
    return winch_plant.WinchPlant(
        inertia=np.full(8, INERTIA), winch_radius=WINCH_RADIUS, tension=TENSION,
        coulomb=0.0, viscous=5.3e-4, initial_lengths=np.linspace(0.8, 1.1, 8))


class Rig:
    """Simulated drives + bridge on virtual buses, stepped in lock-step by the test."""

    def __init__(self, config, plant=None, drive_options=None):
        """Open both sides of every bus and start the simulated drives (options: SimCanRobot)."""
        self.config = config
        self.plant = make_plant() if plant is None else plant
        self.sim = sim_can_robot.SimCanRobot(
            config, self.plant, sim_can_robot.open_sim_buses(config),
            drive_options=drive_options)
        self.bridge_buses = drive_bridge.open_buses(config)
        self.sim.start()
        self.bridge = drive_bridge.DriveBridge(config, np.full(8, WINCH_RADIUS),
                                               self.bridge_buses)

    def cycle(self, torques=None, count=1, mode=DriveMode.TORQUE):
        """Run ``count`` read / write / plant-step cycles; return the last feedback."""
        torques = np.zeros(8) if torques is None else torques
        fb = None
        for _ in range(count):
            fb = self.bridge.read()
            target = self.sim.cycles + 1
            self.bridge.write(torques(fb) if callable(torques) else torques, mode)
            if not self.sim.wait_cycles(target, timeout=1.0):
                break      # a bus is off or silent: the plant does not step
        return fb

    def boot_home_enable(self):
        """Boot, let the brakes settle, home at the current lengths, enable."""
        self.bridge.boot()
        self.cycle(count=60)
        self.bridge.home(self.plant.cable_lengths)
        self.bridge.enable()
        self.cycle(self.hold_torque(), count=6)
        if self.bridge.mode is not drive_bridge.BridgeMode.ENABLED:
            raise drive_bridge.BridgeError('drives did not enable: %s' % (self.bridge.states,))

    def hold_torque(self):
        """Return the winch torque that balances the cable tension [N m]."""
        return np.full(8, -TENSION * WINCH_RADIUS)

    def close(self):
        """Stop the simulator and close every bus."""
        self.bridge.shutdown()
        self.sim.shutdown()
        for bus in self.bridge_buses.values():
            bus.shutdown()
