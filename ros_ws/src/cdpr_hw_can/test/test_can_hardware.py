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
The CAN drives as the loop's hardware: mode mapping, validity, no blocking in the loop.

Against the bench rig of :mod:`cdpr_hw_can.sim_can_rig` (simulated CiA 402 drives
and the stand-in winch plant on private virtual buses, lock-step).
"""

from cdpr_hardware_interface.hardware_interface import DriveMode, JointStateBuffer, ReturnType
from cdpr_hw_can import sim_can_rig
from cdpr_hw_can.can_hardware import CanDriveHardware, CanHardwareError, COMMAND_OF_MODE
import numpy as np
import pytest

PERIOD = 1e-3


def test_every_controller_mode_maps_to_a_braking_or_torque_command():
    assert set(COMMAND_OF_MODE) == set(DriveMode)
    assert COMMAND_OF_MODE[DriveMode.TORQUE] is DriveMode.TORQUE
    # Not engaged means brakes, never free-wheeling, and never parking: that is the
    # life cycle's business.
    assert COMMAND_OF_MODE[DriveMode.DISABLED] is DriveMode.HOLD
    assert COMMAND_OF_MODE[DriveMode.QUICK_STOP] is DriveMode.QUICK_STOP


def test_unconfigured_hardware_measures_nothing_and_refuses_activate():
    hardware = CanDriveHardware(np.full(8, 0.03))
    state = JointStateBuffer()
    assert hardware.read(0.0, PERIOD, state) is ReturnType.OK and not state.valid
    assert hardware.write(0.0, PERIOD, np.zeros(8), DriveMode.TORQUE) is ReturnType.OK
    with pytest.raises(CanHardwareError, match='not configured'):
        hardware.activate()
    hardware.loop_stopped()          # nothing open: nothing to stop
    hardware.cleanup()


def test_loop_skips_the_bus_while_a_transition_holds_the_lock(tmp_path):
    config = sim_can_rig.virtual_config(tmp_path)
    plant = sim_can_rig.make_plant()
    hardware = CanDriveHardware(np.full(8, sim_can_rig.WINCH_RADIUS),
                                plant_factory=lambda home_pose: plant)
    hardware.configure(config, simulate_drives=True)
    try:
        state = JointStateBuffer()
        with hardware.lock:          # configure/cleanup of another thread
            assert hardware.read(0.0, PERIOD, state) is ReturnType.OK and not state.valid
            assert hardware.write(0.0, PERIOD, np.zeros(8), DriveMode.TORQUE) is \
                ReturnType.OK
        assert hardware.skipped_cycles == 2
        # Configured, parked and not homed: read, but no valid measurement.
        hardware.read(PERIOD, PERIOD, state)
        assert not state.valid and hardware.bridge.mode.name == 'DISABLED'
        with pytest.raises(CanHardwareError, match='already configured'):
            hardware.configure(config)
    finally:
        hardware.cleanup()
    assert hardware.bridge is None and hardware.simulator is None
