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
One cycle of the loop: read -> controller -> write, against a scripted hardware double.

The double counts the calls and can fail reads, mark measurements invalid or
fail writes: the controller then sees no measurement (extrapolates, then faults
with FEEDBACK_TIMEOUT and holds), and every cycle still reaches the sample ring.
"""

import pathlib
import re

from cdpr_control.control_loop import ControlLoop
from cdpr_control.controller import ControllerState, FaultKind, JointSpaceController
from cdpr_control.controller_config import load_controller_config
from cdpr_hardware_interface.hardware_interface import DriveMode, HardwareInterface, ReturnType
from cdpr_kinematics import inverse_kinematics
from cdpr_kinematics.params import load_robot_params
import numpy as np
import pytest

PARAMS = load_robot_params()
POSE = np.array([0.0, 0.0, 0.0, 0.0, 0.5 * np.pi])
CONTROL_SAMPLES = (pathlib.Path(__file__).resolve().parents[2] / 'cdpr_msgs' / 'msg'
                   / 'ControlSamples.msg')


@pytest.mark.parametrize('prefix, enum', [('MODE', DriveMode), ('STATE', ControllerState)])
def test_sample_constants_mirror_the_enums(prefix, enum):
    text = CONTROL_SAMPLES.read_text()
    constants = dict(re.findall(r'^uint8 %s_(\w+)=(\d+)' % prefix, text, re.M))
    assert {name: int(value) for name, value in constants.items()} == {
        member.name: int(member) for member in enum}


class _Hardware(HardwareInterface):
    """A rigid robot at POSE: the lengths never move; reads and writes are scripted."""

    def __init__(self):
        self.lengths = inverse_kinematics.cable_lengths(POSE, PARAMS)
        self.read_result = ReturnType.OK
        self.valid = True
        self.write_result = ReturnType.OK
        self.writes = []
        self.stopped = False

    def read(self, t, period, state):
        state.position[:] = self.lengths
        state.velocity[:] = 0.0
        state.effort[:] = 0.1
        state.valid = self.valid
        state.stamp = t
        return self.read_result

    def write(self, t, period, torques, mode):
        self.writes.append((t, np.array(torques), mode))
        return self.write_result

    def loop_stopped(self):
        self.stopped = True


@pytest.fixture
def loop():
    controller = JointSpaceController(PARAMS, load_controller_config())
    return ControlLoop(controller, _Hardware(), capacity=64)


def test_idle_writes_disabled_then_holds_with_torque(loop):
    hardware, controller = loop.hardware, loop.controller
    loop.cycle(0.0)
    assert hardware.writes[-1][2] is DriveMode.DISABLED       # not engaged: brakes
    controller.engage(POSE, hardware.lengths)
    for k in range(1, 20):
        loop.cycle(k * 1e-3)
    t, torque, mode = hardware.writes[-1]
    assert mode is DriveMode.TORQUE and controller.state is ControllerState.HOLDING
    # Holding against gravity: every motor pulls its cable in (negative torque).
    assert np.all(torque < 0.0)
    batch = loop.samples.take()
    assert (batch.first_cycle, len(batch)) == (0, 20)
    np.testing.assert_array_equal(batch.position[-1], hardware.lengths)
    np.testing.assert_array_equal(batch.command[-1], torque)
    assert list(batch.state[-3:]) == [int(ControllerState.HOLDING)] * 3
    assert int(batch.mode[0]) == int(DriveMode.DISABLED)


@pytest.mark.parametrize('failure', ['read_error', 'invalid'])
def test_lost_feedback_faults_after_the_timeout_and_holds(loop, failure):
    hardware, controller = loop.hardware, loop.controller
    controller.engage(POSE, hardware.lengths)
    loop.cycle(0.0)
    if failure == 'read_error':
        hardware.read_result = ReturnType.ERROR
    else:
        hardware.valid = False
    timeout = controller.config.feedback_timeout_periods
    for k in range(1, timeout + 5):
        loop.cycle(k * 1e-3)
    assert controller.state is ControllerState.FAULT
    assert controller.fault is FaultKind.FEEDBACK_TIMEOUT
    assert (loop.read_errors if failure == 'read_error' else loop.invalid_measurements) \
        == timeout + 4
    # Every cycle is recorded, the lost measurements as NaN; the output holds (torque).
    batch = loop.samples.take()
    assert len(batch) == timeout + 5 and np.all(np.isnan(batch.position[1:]))
    assert hardware.writes[-1][2] is DriveMode.TORQUE
    assert np.all(np.isfinite(hardware.writes[-1][1]))


def test_write_errors_are_counted_and_stop_brings_the_safe_state(loop):
    loop.hardware.write_result = ReturnType.ERROR
    for k in range(3):
        loop.cycle(k * 1e-3)
    assert loop.write_errors == 3 and loop.cycles == 3
    loop.stop()
    assert loop.hardware.stopped
