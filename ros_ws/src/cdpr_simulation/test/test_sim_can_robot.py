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
"""Simulated-over-CAN mode with the real plant (cdpr_simulation SimulatedRobot), IK homing."""

import can
from cdpr_hw_can import (emcy, homing, nmt, objects as od, sim_can_rig, sim_can_robot,
                         sim_cia402_drive)
from cdpr_hw_can.drive_bridge import BridgeMode
import numpy as np
import pytest

params_module = pytest.importorskip('cdpr_kinematics.params', reason='model library missing')
pytest.importorskip('cdpr_simulation.simulated_robot', reason='simulated plant missing')


def actuated(physical):
    """Return f_c (Eq. 33: pairs summed) from the 12 tensions l_ij, i-major [N]."""
    f = np.asarray(physical, dtype=float).reshape(4, 3)
    return np.concatenate([f[:, 0] + f[:, 1], f[:, 2]])


def test_bridge_holds_the_platform_at_home_over_can(tmp_path):
    params = params_module.load_robot_params()
    config = sim_can_rig.virtual_config(tmp_path)
    home_pose = np.array(config.home_pose)
    plant = sim_can_robot.simulated_robot_plant(params, initial_pose=home_pose)
    rig = sim_can_rig.Rig(config, plant)
    try:
        rig.bridge.boot()
        rig.cycle(count=30)      # drives parked: the holding brakes keep the winches
        home_lengths = homing.home_cable_lengths(home_pose, params)
        rig.bridge.home(home_lengths, max_speed=1e-2)
        rig.bridge.enable()
        f_static = actuated(plant.tensions)
        r_w = np.asarray(params.r_w)

        def control(fb):
            # Static feedforward (Eq. 60 at rest: tau = -r_w f) + PD on cable length.
            return -r_w * f_static + 20.0 * (home_lengths - fb.lengths) - 0.5 * fb.velocities

        fb = rig.cycle(control, count=300)
        assert rig.bridge.mode is BridgeMode.ENABLED
        assert np.allclose(fb.lengths, plant.cable_lengths, atol=2e-4)
        assert np.linalg.norm(plant.true_pose[:3] - home_pose[:3]) < 2e-3
        assert not [e for e in rig.bridge.drain_events() if e.severity == 2]
    finally:
        rig.close()


def sim_robot(tmp_path):
    """Return a SimCanRobot on recording buses with the stand-in winch plant."""
    config = sim_can_rig.virtual_config(tmp_path)
    buses = {name: sim_can_rig.ScriptedBus() for name in config.bus_names}
    return sim_can_robot.SimCanRobot(config, sim_can_rig.make_plant(), buses), buses


START_ALL = nmt.encode_nmt(nmt.NmtCommand.START_REMOTE_NODE, 0)


def frame(arbitration_id, data=b'', **flags):
    """Return a python-can message."""
    return can.Message(arbitration_id=arbitration_id, data=data,
                       is_extended_id=flags.pop('is_extended_id', False), **flags)


def test_nmt_start_with_an_invalid_mapping_stays_pre_operational(tmp_path):
    """Issue 12: KeyError (0, 0, 0) at a broadcast start; the other drive never saw it."""
    robot, buses = sim_robot(tmp_path)
    first, second = robot._drives_on['can0'][:2]
    # Two objects announced in TPDO3, none written: entries 0x00000000.
    first.values[(od.OD_TPDO_MAPPING + 2, 0)] = 2
    first.values[(od.OD_TPDO_COMMUNICATION + 2, 1)] = od.COB_TPDO[2] + first.node_id
    robot.handle('can0', frame(od.COB_NMT, START_ALL))
    assert robot.drive_errors == 0
    assert first.nmt_state is nmt.NmtState.PRE_OPERATIONAL
    assert not first._tpdos and not first._rpdos
    assert 'not a mappable object' in first.mapping_error
    assert second.nmt_state is nmt.NmtState.OPERATIONAL
    emergencies = [emcy.decode_emcy(data) for cob, data in buses['can0'].sent
                   if cob == od.COB_EMCY + first.node_id]
    assert [(e.code, e.register) for e in emergencies] == [
        (sim_cia402_drive.EMCY_PDO_MAPPING, 0x11)]
    # The heartbeat says so too.
    first.values[(od.OD_PRODUCER_HEARTBEAT_TIME, 0)] = 100
    first.tick(1.0)
    assert (od.COB_HEARTBEAT + first.node_id, bytes([0x7F])) in buses['can0'].sent


def test_nmt_start_with_a_too_long_mapping_sends_pdo_length_exceeded(tmp_path):
    robot, buses = sim_robot(tmp_path)
    drive = robot.drives[0]
    entry = (od.OD_POSITION_ACTUAL_VALUE << 16) | 32
    for sub in range(1, 4):                                 # 3 x 32 bit = 96 bit
        drive.values[(od.OD_TPDO_MAPPING + 3, sub)] = entry
    drive.values[(od.OD_TPDO_MAPPING + 3, 0)] = 3
    drive.values[(od.OD_TPDO_COMMUNICATION + 3, 1)] = od.COB_TPDO[3] + drive.node_id
    drive.on_frame(od.COB_NMT, nmt.encode_nmt(nmt.NmtCommand.START_REMOTE_NODE,
                                              drive.node_id), 0.0)
    assert drive.nmt_state is nmt.NmtState.PRE_OPERATIONAL
    bus = robot.config.drives[0].bus
    assert (od.COB_EMCY + drive.node_id,
            emcy.encode_emcy(sim_cia402_drive.EMCY_PDO_LENGTH_EXCEEDED, 0x11)) in buses[bus].sent


def test_a_failing_drive_does_not_keep_a_frame_from_the_others(tmp_path):
    robot, _ = sim_robot(tmp_path)
    first, second = robot._drives_on['can0'][:2]

    def broken(*args):
        raise RuntimeError('a defect of this drive')

    first.on_frame = broken
    robot.handle('can0', frame(od.COB_NMT, START_ALL))
    assert robot.drive_errors == 1 and isinstance(robot.last_drive_error, RuntimeError)
    assert second.nmt_state is nmt.NmtState.OPERATIONAL


def test_extended_remote_and_error_frames_reach_no_drive(tmp_path):
    robot, buses = sim_robot(tmp_path)
    drive = robot._drives_on['can0'][0]
    start = nmt.encode_nmt(nmt.NmtCommand.START_REMOTE_NODE, 0)
    robot.handle('can0', frame(od.COB_NMT, start, is_extended_id=True))
    robot.handle('can0', frame(od.COB_NMT, start, is_remote_frame=True))
    robot.handle('can0', frame(od.COB_SDO_RX + drive.node_id,
                               bytes([0x40, 0x41, 0x60, 0, 0, 0, 0, 0]), is_extended_id=True))
    robot.handle('can0', frame(0x40, bytes(8), is_error_frame=True))
    assert robot.ignored_frames == 4
    assert drive.nmt_state is nmt.NmtState.PRE_OPERATIONAL
    assert drive.sdo_requests == 0 and not buses['can0'].sent
    assert drive.on_frame(od.COB_NMT, start, 0.0, is_extended_id=True) is None
    assert drive.ignored_frames == 1 and drive.nmt_state is nmt.NmtState.PRE_OPERATIONAL
