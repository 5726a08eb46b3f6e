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
"""Tests of the one "brake outside TORQUE mode" rule and of the simulated drives that follow it."""

from cdpr_hardware_interface.hardware_interface import (applies_torque, DriveMode,
                                                        JointStateBuffer, ReturnType)
from cdpr_kinematics.params import default_robot_params
from cdpr_simulation.simulated_drive import SimulatedDrive
from cdpr_simulation.simulated_robot import SimulatedRobot
import numpy as np
import pytest

POSE = [0.05, -0.02, 0.0, 0.1, 1.4]


def test_only_torque_mode_applies_torque():
    assert applies_torque(DriveMode.TORQUE) and applies_torque(0)
    for mode in (DriveMode.HOLD, DriveMode.QUICK_STOP, DriveMode.DISABLED, 1, 2, 3, 7, -1):
        assert not applies_torque(mode)


@pytest.mark.parametrize('mode', [DriveMode.HOLD, DriveMode.QUICK_STOP, DriveMode.DISABLED])
def test_outside_torque_mode_the_brakes_hold_whatever_the_torque(mode):
    """The motors stay where they were; the drives report the load the brakes carry."""
    robot = SimulatedRobot(default_robot_params(), initial_pose=POSE)
    drive = SimulatedDrive(robot)
    state = JointStateBuffer()
    angles = np.array(robot.true_motor_angles)
    r_w = np.asarray(robot.params.r_w, dtype=float)
    for k in range(20):
        assert drive.read(k * 1e-3, 1e-3, state) is ReturnType.OK
        assert drive.write(k * 1e-3, 1e-3, np.full(8, 5.0), mode) is ReturnType.OK
    np.testing.assert_array_equal(robot.true_motor_angles, angles)
    assert robot.braked
    assert drive.read(20e-3, 1e-3, state) is ReturnType.OK
    np.testing.assert_allclose(state.effort, -r_w * robot.actuated_tensions, rtol=1e-12)


def test_in_torque_mode_the_torque_drives_the_motors():
    robot = SimulatedRobot(default_robot_params(), initial_pose=POSE)
    drive = SimulatedDrive(robot)
    state = JointStateBuffer()
    angles = np.array(robot.true_motor_angles)
    torque = robot.holding_torques + 0.05          # pays cable out, Eq. (60)
    for k in range(20):
        drive.read(k * 1e-3, 1e-3, state)
        drive.write(k * 1e-3, 1e-3, torque, DriveMode.TORQUE)
    drive.read(20e-3, 1e-3, state)
    np.testing.assert_array_equal(state.effort, torque)
    assert not robot.braked
    assert np.all(np.array(robot.true_motor_angles) != angles)
