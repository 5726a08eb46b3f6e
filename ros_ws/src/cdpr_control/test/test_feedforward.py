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
"""Tests of the drive-train feedforward (Eq. 59-60) and the holding torques."""

from cdpr_control.feedforward import (
    DriveFeedforward, FeedforwardError, holding_torques, holding_torques_batch, static_tensions)
from cdpr_kinematics import drive_train, dynamics, jacobian
from cdpr_kinematics.params import load_robot_params
import numpy as np
import pytest

PARAMS = load_robot_params()
V_EPS = 2e-3


def test_in_place_kernel_equals_the_model_eq60():
    rng = np.random.default_rng(11)
    ff = DriveFeedforward(PARAMS, V_EPS)
    out = np.zeros(8)
    for _ in range(20):
        l_dot, l_ddot, f = rng.normal(0, 0.2, 8), rng.normal(0, 2.0, 8), rng.uniform(0, 50, 8)
        ff.torques(l_dot, l_ddot, f, out)
        np.testing.assert_allclose(
            out, drive_train.motor_torques(l_dot, l_ddot, f, PARAMS, smoothing=V_EPS),
            rtol=1e-12, atol=1e-15)


def test_newton_law_of_the_winch_eq59_is_satisfied_away_from_rest():
    # I_m theta_ddot = tau + tau_f + r_w f with the exact (set-valued) friction:
    # tau_f = -K_c sign(theta_dot) - K_v theta_dot, theta = l / r_w.
    rng = np.random.default_rng(12)
    ff = DriveFeedforward(PARAMS, V_EPS)
    l_dot = rng.choice([-1.0, 1.0], 8) * rng.uniform(0.05, 0.5, 8)   # |l_dot| >> v_eps
    l_ddot = rng.normal(0.0, 3.0, 8)
    f = rng.uniform(1.0, 40.0, 8)
    tau = ff.torques(l_dot, l_ddot, f, np.zeros(8))
    r_w, theta_dot, theta_ddot = PARAMS.r_w, l_dot / PARAMS.r_w, l_ddot / PARAMS.r_w
    tau_f = -PARAMS.K_c * np.sign(theta_dot) - PARAMS.K_v * theta_dot
    residual = PARAMS.I_m * theta_ddot - (tau + tau_f + r_w * f)
    # Only the tanh smoothing differs from sign: K_c (1 - tanh(|l_dot| / v_eps)).
    assert np.max(np.abs(residual)) < PARAMS.K_c.max() * (1 - np.tanh(0.05 / V_EPS)) + 1e-12


def test_smoothed_coulomb_is_continuous_through_zero_velocity():
    ff = DriveFeedforward(PARAMS, V_EPS)
    small = np.full(8, 1e-8)
    up = ff.drive_torques(small, np.zeros(8), np.zeros(8)).copy()
    down = ff.drive_torques(-small, np.zeros(8), np.zeros(8)).copy()
    assert np.max(np.abs(up - down)) < 1e-3 * PARAMS.K_c.max()
    np.testing.assert_allclose(ff.drive_torques(np.zeros(8), np.zeros(8), np.zeros(8)), 0.0)


def test_holding_torques_balance_gravity():
    q = np.array([0.2, -0.1, 0.05, 0.1, 1.4])
    tau, feasible = holding_torques(q, PARAMS)
    assert feasible
    f = -tau / PARAMS.r_w
    assert np.all(f >= PARAMS.f_min) and np.all(f <= PARAMS.f_max)
    np.testing.assert_allclose(-jacobian.jacobian(q, PARAMS).T @ f,
                               dynamics.gravity_vector(q, PARAMS), atol=1e-9)
    np.testing.assert_allclose(static_tensions(q, PARAMS).tensions, f)


def test_bad_inputs_raise():
    with pytest.raises(FeedforwardError):
        DriveFeedforward(PARAMS, 0.0)
    with pytest.raises(FeedforwardError):
        holding_torques([0.0, 0.0, 0.1], PARAMS)
    with pytest.raises(FeedforwardError):
        holding_torques([0.0, 0.0, np.nan, 0.0, 1.5], PARAMS)


def test_batch_holding_torques_equal_the_single_pose_ones():
    rng = np.random.default_rng(13)
    q = np.column_stack([rng.uniform(-0.2, 0.2, (6, 3)), rng.uniform(-0.2, 0.2, 6),
                         rng.uniform(1.3, 1.8, 6)])
    batch, feasible = holding_torques_batch(q, PARAMS)
    assert np.all(feasible)
    for k in range(6):
        np.testing.assert_allclose(batch[k], holding_torques(q[k], PARAMS)[0], atol=1e-9)
    with pytest.raises(FeedforwardError):
        holding_torques_batch(np.full((2, 5), np.nan), PARAMS)
