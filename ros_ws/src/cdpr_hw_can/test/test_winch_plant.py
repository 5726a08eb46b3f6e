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
"""The stand-in winch plant: energy balance, statics, bad input."""

from cdpr_hw_can import winch_plant
import numpy as np
import pytest


def test_energy_balance_with_friction():
    rng = np.random.default_rng(4)
    plant = winch_plant.WinchPlant(np.full(8, 1.2e-4), 0.03, 10.0, coulomb=0.042,
                                   viscous=5.3e-4)
    for _ in range(500):
        plant.step(rng.uniform(-0.8, 0.2, 8), 1e-3)
    # Work in = kinetic energy gained + friction losses (exactly, per sub-step).
    assert plant.work_in == pytest.approx(plant.kinetic_energy() + plant.dissipated,
                                          rel=1e-9, abs=1e-12)
    assert plant.dissipated > 0.0


def test_balanced_tension_keeps_winch_still_and_constant_torque_accelerates():
    plant = winch_plant.WinchPlant(np.full(8, 1e-4), 0.03, 10.0)
    start = plant.cable_lengths
    for _ in range(100):
        plant.step(np.full(8, -0.3), 1e-3)      # tau = -r_w f
    assert np.allclose(plant.cable_lengths, start) and plant.time == pytest.approx(0.1)
    plant.step(np.full(8, -0.2), 0.01)         # net 0.1 N m pays cable out
    # l = l0 + r_w * 0.5 * (tau / I) t^2.
    assert np.allclose(plant.cable_lengths - start, 0.03 * 0.5 * 1000.0 * 0.01 ** 2)


def test_coulomb_friction_holds_below_breakaway():
    plant = winch_plant.WinchPlant(np.full(8, 1e-4), 0.03, 1.0, coulomb=0.042)
    start = plant.motor_angles
    plant.step(np.full(8, 0.01), 0.1)          # 0.01 + 0.03 < 0.042
    assert np.array_equal(plant.motor_angles, start)


def test_bad_input():
    with pytest.raises(winch_plant.WinchPlantError, match='inertia'):
        winch_plant.WinchPlant(np.zeros(8), 0.03, 10.0)
    plant = winch_plant.WinchPlant(np.ones(8), 0.03, 10.0)
    with pytest.raises(winch_plant.WinchPlantError, match='finite'):
        plant.step(np.full(8, np.nan), 1e-3)
    with pytest.raises(winch_plant.WinchPlantError, match='dt'):
        plant.step(np.zeros(8), 0.0)
