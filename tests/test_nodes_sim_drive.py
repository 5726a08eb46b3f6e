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
The simulated drive, the ``sim`` hardware of the controller process.

Its hardware interface (:class:`cdpr_simulation.simulated_drive.SimulatedDrive`)
steps the plant with the torque in DriveMode.TORQUE and holds the winches on
their brakes in HOLD, QUICK_STOP and DISABLED
(:meth:`cdpr_simulation.simulated_robot.SimulatedRobot.hold_step`, the same brake
as the offline stack): the encoder lengths stay, the cables stay taut. A plant
that stops (diverged, out of the base) fails the hardware: every later read and
write is ERROR, and the controller faults on the missing feedback. The node
publishes the ground-truth tensions and the simulated IMU from the loop's
snapshots at their rates.
"""

import copy

from cdpr_common import names
from cdpr_hardware_interface.hardware_interface import DriveMode, JointStateBuffer, ReturnType
from cdpr_simulation.simulated_drive import MAX_STEP_PERIODS
import node_graph
import numpy as np
import pytest

PERIOD = 1e-3   # [s]


@pytest.fixture
def drive(rosless_graph_factory):
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(), init=True,
                               history_depth=50) as graph:
        yield graph, node_graph.node_class('sim_drive')()


def _read(hardware, t):
    state = JointStateBuffer()
    assert hardware.read(t, PERIOD, state) is ReturnType.OK and state.valid
    return state


@pytest.mark.parametrize('mode', [DriveMode.HOLD, DriveMode.QUICK_STOP, DriveMode.DISABLED])
def test_drive_brakes_outside_torque_mode(drive, mode):
    graph, node = drive
    hardware, robot = node.hardware, node.robot
    rng = np.random.default_rng(5)
    start = _read(hardware, 0.0).position.copy()
    hold = robot.holding_torques
    for k in range(50):        # torque mode: the motors move under a torque off the hold
        assert hardware.write(k * PERIOD, PERIOD, hold + rng.normal(0.0, 0.05, 8),
                              DriveMode.TORQUE) is ReturnType.OK
    assert not robot.braked
    assert np.abs(_read(hardware, 0.05).position - start).max() > 0.0
    hardware.write(0.05, PERIOD, np.zeros(8), mode)
    assert robot.braked
    held = _read(hardware, 0.051).position.copy()
    position = robot.true_pose[:3]
    for k in range(500):
        hardware.write(0.051 + k * PERIOD, PERIOD, np.full(8, 5.0), mode)   # torque ignored
    state = _read(hardware, 0.6)
    np.testing.assert_array_equal(state.position, held)
    assert np.linalg.norm(robot.true_pose[:3] - position) < 1e-3      # m over 0.5 s
    assert robot.actuated_tensions.min() > 0.0
    # The drives report the load the brakes carry, -r_w f_c (Eq. 59 at rest).
    np.testing.assert_allclose(state.effort, -np.asarray(robot.params.r_w)
                               * robot.actuated_tensions, rtol=1e-12)


def test_a_plant_that_stops_fails_the_hardware(drive):
    graph, node = drive
    hardware = node.hardware
    # Far too much torque: the winches pay out, the platform falls out of the base.
    t = 0.0
    while hardware.write(t, PERIOD, np.full(8, 2.0), DriveMode.TORQUE) is ReturnType.OK:
        t += PERIOD
        assert t < 5.0, 'the platform never left the base'
    assert 'left the base cuboid' in hardware.failure
    state = JointStateBuffer()
    assert hardware.read(t, PERIOD, state) is ReturnType.ERROR and not state.valid
    assert hardware.write(t, PERIOD, np.zeros(8), DriveMode.HOLD) is ReturnType.ERROR


def test_node_publishes_ground_truth_tensions_and_imu_at_their_rates(drive):
    graph, node = drive
    hardware = node.hardware
    jobs = {job.name: job for job in node.publish_jobs()}
    assert set(jobs) == {'tensions', 'imu'}
    assert jobs['tensions'].period == pytest.approx(1.0 / node.options['tension_rate'])
    assert not jobs['imu'].run()                   # no snapshot before the first step
    for k in range(20):
        hardware.write(k * PERIOD, PERIOD, node.robot.holding_torques, DriveMode.TORQUE)
    assert jobs['tensions'].run() and jobs['imu'].run()
    tensions = graph.last('/' + names.TOPIC_CABLE_TENSIONS)
    assert tensions.estimated is False
    np.testing.assert_allclose(tensions.physical, hardware.snapshot[1])
    assert graph.last('/' + names.TOPIC_IMU).header.frame_id == names.FRAME_END_EFFECTOR


def test_the_plant_does_not_wait_for_a_late_loop(drive):
    graph, node = drive
    hardware, robot = node.hardware, node.robot
    hold = robot.holding_torques
    hardware.write(0.0, PERIOD, hold, DriveMode.TORQUE)
    before = robot.time
    hardware.write(3 * PERIOD, PERIOD, hold, DriveMode.TORQUE)   # two cycles skipped
    assert robot.time - before == pytest.approx(3 * PERIOD)
    before = robot.time
    hardware.write(3 * PERIOD + 0.25, PERIOD, hold, DriveMode.TORQUE)   # a 250 ms stall
    assert robot.time - before == pytest.approx(0.25)
    assert hardware.lagged == 0
    before = robot.time
    hardware.write(4.0, PERIOD, hold, DriveMode.TORQUE)   # a long stall: bounded, counted
    assert robot.time - before == pytest.approx((MAX_STEP_PERIODS + 1) * PERIOD)
    assert hardware.lagged == 1
    node._snapshot()                                             # the publishing jobs say so
    assert any(record.level == 'WARN' and 'lags the loop clock' in record.message
               for record in graph.log)


def test_after_a_skipped_cycle_the_read_sees_the_plant_at_the_loop_time(drive):
    # The last torque acts until the late cycle reads; the new torque acts from then on.
    graph, node = drive
    hardware, robot = node.hardware, node.robot
    twin = copy.deepcopy(robot)
    pull = np.asarray(robot.holding_torques) * 1.02
    state = JointStateBuffer()
    assert hardware.read(0.0, PERIOD, state) is ReturnType.OK
    assert hardware.write(0.0, PERIOD, pull, DriveMode.TORQUE) is ReturnType.OK
    assert hardware.read(3 * PERIOD, PERIOD, state) is ReturnType.OK   # two cycles skipped
    assert robot.time == pytest.approx(3 * PERIOD)
    twin.step(pull, PERIOD)
    twin.step(pull, 2 * PERIOD)
    np.testing.assert_allclose(state.position, twin.cable_lengths, atol=1e-12)
    np.testing.assert_allclose(state.effort, pull)
    assert hardware.write(3 * PERIOD, PERIOD, robot.holding_torques, DriveMode.TORQUE) \
        is ReturnType.OK
    assert robot.time == pytest.approx(4 * PERIOD)
