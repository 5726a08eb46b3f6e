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
"""Tests of the drive-train model, Eq. (59)-(60)."""

from cdpr_kinematics.drive_train import (
    cable_lengths_from_motor_angles, cable_tensions_from_torques, friction_torques,
    motor_angles_from_cable_lengths, motor_torques)
from cdpr_kinematics.params import RobotParams
import numpy as np
import pytest

PARAMS = RobotParams()


def test_holding_torque_balances_the_tension():
    f = np.linspace(1.0, 8.0, 8)
    tau = motor_torques(np.zeros(8), np.zeros(8), f, PARAMS)
    np.testing.assert_allclose(tau, -PARAMS.r_w * f)     # reel-in torque = r_w f


def test_power_balance_of_eq_59():
    """Motor power = d/dt(kinetic energy of the rotor) + friction losses + cable power."""
    rng = np.random.default_rng(18)
    l_dot = rng.normal(0.0, 0.5, 8)
    l_ddot = rng.normal(0.0, 2.0, 8)
    f = rng.uniform(0.0, 40.0, 8)
    tau = motor_torques(l_dot, l_ddot, f, PARAMS)
    w = l_dot / PARAMS.r_w
    wd = l_ddot / PARAMS.r_w
    rotor = PARAMS.I_m * w * wd
    losses = PARAMS.K_c * np.abs(w) + PARAMS.K_v * w * w
    cable = -f * l_dot                  # the cable does work f l_dot on the winch
    np.testing.assert_allclose(tau * w, rotor + losses + cable, rtol=1e-12, atol=1e-12)
    assert np.all(losses >= 0.0)


def test_tension_estimate_inverts_eq_60():
    rng = np.random.default_rng(19)
    l_dot = rng.normal(0.0, 0.5, (10, 8))
    l_ddot = rng.normal(0.0, 2.0, (10, 8))
    f = rng.uniform(0.0, 40.0, (10, 8))
    tau = motor_torques(l_dot, l_ddot, f, PARAMS)
    np.testing.assert_allclose(cable_tensions_from_torques(tau, l_dot, l_ddot, PARAMS), f,
                               atol=1e-12)


def test_smoothed_coulomb_friction_tends_to_sign():
    l_dot = np.array([-1e-2, -1e-4, 0.0, 1e-4, 1e-2, 0.1, -0.1, 0.5])
    exact = friction_torques(l_dot, PARAMS)
    smooth = friction_torques(l_dot, PARAMS, smoothing=1e-6)
    np.testing.assert_allclose(smooth, exact, atol=1e-12)
    assert friction_torques(np.zeros(8), PARAMS, smoothing=1e-3)[0] == 0.0
    with pytest.raises(ValueError, match='smoothing'):
        friction_torques(l_dot, PARAMS, smoothing=-1.0)


def test_motor_angle_round_trip():
    lengths = np.linspace(0.5, 1.5, 8)
    angles = motor_angles_from_cable_lengths(lengths, PARAMS)
    np.testing.assert_allclose(angles * PARAMS.r_w, lengths)
    np.testing.assert_allclose(cable_lengths_from_motor_angles(angles, PARAMS), lengths)


def test_bad_input_is_rejected():
    with pytest.raises(ValueError):
        motor_torques(np.zeros(7), np.zeros(8), np.zeros(8), PARAMS)
    with pytest.raises(ValueError):
        motor_torques(np.zeros(8), np.zeros(8), np.full(8, np.nan), PARAMS)
