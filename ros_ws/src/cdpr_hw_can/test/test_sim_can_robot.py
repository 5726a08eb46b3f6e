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
"""Simulated-over-CAN mode with the real plant (cdpr_control SimulatedRobot) and the IK homing."""

from cdpr_hw_can import homing
from cdpr_hw_can import sim_can_rig
from cdpr_hw_can import sim_can_robot
from cdpr_hw_can.drive_bridge import BridgeMode
import numpy as np
import pytest

params_module = pytest.importorskip('cdpr_kinematics.params', reason='model library missing')
pytest.importorskip('cdpr_control.simulated_robot', reason='simulated plant missing')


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
