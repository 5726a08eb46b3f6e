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
"""Tests of the simulated end-effector IMU."""

import math

from cdpr_kinematics import geometry
from cdpr_kinematics.geometry import wrap_angle
from cdpr_kinematics.params import default_robot_params
from cdpr_simulation.sim_imu import ImuConfigError, quaternion_from_yaw, SimulatedImu
import numpy as np
import pytest


def test_statistics_of_bias_and_noise():
    params = default_robot_params()
    imu = SimulatedImu(params, noise_std=0.01, bias=0.02, seed=11)
    rng = np.random.default_rng(12)
    errors = []
    for _ in range(4000):
        psi, theta = rng.uniform(-0.2, 0.2), rng.uniform(1.1, 2.0)
        phi = geometry.end_effector_angle(psi, theta, params)          # Eq. (6)
        errors.append(wrap_angle(imu.measure(psi, theta, 1e-3) - phi))
    errors = np.array(errors)
    assert np.mean(errors) == pytest.approx(0.02, abs=4 * 0.01 / math.sqrt(len(errors)))
    assert np.std(errors) == pytest.approx(0.01, rel=0.05)


def test_same_seed_same_samples_and_random_walk_grows():
    params = default_robot_params()
    a = SimulatedImu(params, noise_std=0.01, bias_random_walk=0.01, seed=3)
    b = SimulatedImu(params, noise_std=0.01, bias_random_walk=0.01, seed=3)
    assert [a.measure(0.0, 1.5, 1e-2) for _ in range(10)] == \
        [b.measure(0.0, 1.5, 1e-2) for _ in range(10)]
    rng_biases = []
    for seed in range(200):
        imu = SimulatedImu(params, bias_random_walk=0.01, seed=seed)
        for _ in range(100):
            imu.measure(0.0, 1.5, 0.01)                 # 1 s in total
        rng_biases.append(imu.bias)
    # Random walk: std of the bias after 1 s = 0.01 rad.
    assert np.std(rng_biases) == pytest.approx(0.01, rel=0.2)


def test_wrap_and_quaternion():
    angles = np.array([-7.0, -math.pi, -1.0, 0.0, 2.0, math.pi, 9.0])
    wrapped = wrap_angle(angles)
    assert np.all(wrapped >= -math.pi) and np.all(wrapped < math.pi)
    np.testing.assert_allclose(np.cos(wrapped), np.cos(angles), atol=1e-12)
    np.testing.assert_allclose(np.sin(wrapped), np.sin(angles), atol=1e-12)
    quaternion = quaternion_from_yaw(angles)
    np.testing.assert_allclose(np.linalg.norm(quaternion, axis=-1), 1.0)
    yaw = 2.0 * np.arctan2(quaternion[:, 2], quaternion[:, 3])
    np.testing.assert_allclose(wrap_angle(yaw - angles), 0.0, atol=1e-12)


def test_bad_parameters_are_rejected():
    params = default_robot_params()
    with pytest.raises(ImuConfigError, match='noise_std'):
        SimulatedImu(params, noise_std=-1.0)
    with pytest.raises(ImuConfigError, match='bias'):
        SimulatedImu(params, bias=4.0)
    with pytest.raises(ImuConfigError, match='finite'):
        SimulatedImu(params, noise_std=float('nan'))
    imu = SimulatedImu(params)
    with pytest.raises(ImuConfigError, match='finite'):
        imu.measure(float('nan'), 1.0)
    with pytest.raises(ImuConfigError, match='dt'):
        imu.measure(0.0, 1.0, -1.0)
