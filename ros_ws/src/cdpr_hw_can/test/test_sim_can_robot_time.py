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
The simulated drives' plant keeps time (``real_time``): skipped SYNCs, on a fake clock.

A loop cycle skipped after an overrun sends no SYNC; the real platform moves on
meanwhile. With ``real_time`` the plant integrates those periods at the next SYNC,
before the drives sample their encoders: the enabled drives' set points held (one
plant step over the gap), the brakes recomputed each period. Checked against a twin
plant stepped by hand.
"""

import can
from cdpr_hw_can import cia402, nmt, objects as od, sim_can_rig, sim_can_robot
import numpy as np
import pytest

PERIOD = 1e-3


class Clock:
    """A settable monotonic clock [s]."""

    def __init__(self):
        """Start at 100 s."""
        self.now = 100.0

    def __call__(self):
        """Return the time [s]."""
        return self.now


def make_robot(tmp_path, real_time=True):
    """Return (SimCanRobot on recording buses with the winch plant, its clock)."""
    config = sim_can_rig.virtual_config(tmp_path)
    assert config.period == PERIOD
    clock = Clock()
    buses = {name: sim_can_rig.ScriptedBus() for name in config.bus_names}
    robot = sim_can_robot.SimCanRobot(config, sim_can_rig.make_plant(), buses, clock=clock,
                                      real_time=real_time)
    return robot, clock


def sync_all(robot):
    """Send the SYNC of one cycle on every bus."""
    for name in robot.config.bus_names:
        robot.handle(name, can.Message(arbitration_id=od.COB_SYNC, data=b'',
                                       is_extended_id=False))


def enable_torque(robot, permille):
    """Put every drive in OPERATION_ENABLED, CST, with target torque ``permille``."""
    for drive in robot.drives:
        drive.nmt_state = nmt.NmtState.OPERATIONAL
        drive.state = cia402.State.OPERATION_ENABLED
        drive.values[(od.OD_MODES_OF_OPERATION, 0)] = od.MODE_CYCLIC_SYNC_TORQUE
        drive.values[(od.OD_TARGET_TORQUE, 0)] = permille
        drive._syncs_without_rpdo = 0


def run_cycles(robot, clock, count, permille=None):
    """``count`` cycles on the period grid: (target torque), SYNC, one period later."""
    for _ in range(count):
        if permille is not None:
            enable_torque(robot, permille)
        sync_all(robot)
        clock.now += PERIOD


def test_skipped_syncs_are_integrated_under_the_held_set_points(tmp_path):
    robot, clock = make_robot(tmp_path)
    twin = sim_can_rig.make_plant()
    run_cycles(robot, clock, 10, permille=200)
    torques = robot.applied_torques.copy()
    assert np.all(torques != 0.0)
    for _ in range(10):
        twin.step(torques, PERIOD)
    np.testing.assert_array_equal(robot.plant.motor_angles, twin.motor_angles)
    # Five cycles skipped: the next SYNC comes 6 periods after the last one.
    clock.now += 5 * PERIOD
    encoder_before = [drive.angle for drive in robot.drives]
    run_cycles(robot, clock, 1, permille=200)
    twin.step(torques, 5 * PERIOD)     # the gap in one step, then the cycle's own period
    twin.step(torques, PERIOD)
    assert robot.caught_up_periods == 5 and robot.lagged == 0
    assert robot.cycles == 11
    np.testing.assert_array_equal(robot.plant.motor_angles, twin.motor_angles)
    assert [drive.angle for drive in robot.drives] != encoder_before


def test_the_tpdo_of_a_late_sync_samples_the_caught_up_plant(tmp_path):
    robot, clock = make_robot(tmp_path)
    run_cycles(robot, clock, 3, permille=200)
    clock.now += 4 * PERIOD
    sampled = {}
    drive = robot.drives[0]
    refresh = drive._refresh_actuals

    def spy():
        sampled.setdefault('angle', drive.angle)
        refresh()
    drive._refresh_actuals = spy
    before_sync = robot.plant.motor_angles[0]
    sync_all(robot)
    # Sampled after the 4 skipped periods, before this cycle's own period.
    assert sampled['angle'] != before_sync
    assert robot.caught_up_periods == 4


def test_braked_winches_hold_through_a_long_gap(tmp_path):
    robot, clock = make_robot(tmp_path)
    run_cycles(robot, clock, 20)            # drives not enabled: the brakes hold
    held = robot.plant.motor_angles
    clock.now += 0.08                       # 80 periods without SYNC
    run_cycles(robot, clock, 5)
    assert robot.caught_up_periods == 80
    r_w = robot.plant.winch_radius
    # Brake torque recomputed each period: the winches stay where they were held.
    assert np.max(np.abs((robot.plant.motor_angles - held) * r_w)) < 1e-6


def test_a_gap_beyond_the_cap_is_lost_and_counted(tmp_path):
    robot, clock = make_robot(tmp_path)
    run_cycles(robot, clock, 2)
    clock.now += 5.0
    run_cycles(robot, clock, 3)
    assert robot.lagged == 1
    assert robot.caught_up_periods == sim_can_robot.MAX_CATCH_UP_PERIODS
    clock.now += 3 * PERIOD                 # the plant's time follows the clock again
    run_cycles(robot, clock, 1)
    assert robot.caught_up_periods == sim_can_robot.MAX_CATCH_UP_PERIODS + 3


@pytest.mark.parametrize('jitter', [0.0, 0.3, -0.3, 0.45])
def test_wake_up_jitter_is_no_time_to_integrate(tmp_path, jitter):
    robot, clock = make_robot(tmp_path)
    rng = np.random.default_rng(7)
    for _ in range(50):
        clock.now += float(rng.uniform(-1.0, 1.0)) * jitter * PERIOD
        sync_all(robot)
        clock.now += PERIOD
    assert robot.caught_up_periods <= 1 and robot.cycles == 50


def test_without_real_time_one_period_per_sync_whatever_the_clock(tmp_path):
    robot, clock = make_robot(tmp_path, real_time=False)
    twin = sim_can_rig.make_plant()
    run_cycles(robot, clock, 4, permille=200)
    torques = robot.applied_torques.copy()
    clock.now += 1.0
    run_cycles(robot, clock, 4, permille=200)
    for _ in range(8):
        twin.step(torques, PERIOD)
    assert robot.caught_up_periods == 0 and robot.cycles == 8
    np.testing.assert_array_equal(robot.plant.motor_angles, twin.motor_angles)
