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
"""Tests of the 1 kHz cable-space sampling of pose trajectories."""

from cdpr_kinematics import dynamics, inverse_kinematics, jacobian
from cdpr_kinematics.params import load_robot_params
from cdpr_planning.cable_trajectory import (CableTrajectory, CableTrajectoryError,
                                            feedforward_tensions, sample_cable_trajectory)
from cdpr_planning.circle import circle_trajectory
from cdpr_planning.point_to_point import point_to_point
import numpy as np
import pytest

PARAMS = load_robot_params()


@pytest.fixture(scope='module')
def circle():
    return sample_cable_trajectory(circle_trajectory(), PARAMS)


def test_samples_are_at_1khz_and_cover_the_duration(circle):
    assert circle.rate == 1000.0 and len(circle) == 5001
    np.testing.assert_allclose(circle.t, np.arange(5001) * 1e-3)
    assert circle.duration == pytest.approx(5.0)
    assert circle.name == 'circle'


def test_lengths_are_ik_and_rates_are_their_derivatives(circle):
    np.testing.assert_allclose(circle.lengths,
                               inverse_kinematics.cable_lengths(circle.q, PARAMS))
    # Central differences of the 1 kHz samples against the analytic rates.
    dt = 1e-3
    fd_v = (circle.lengths[2:] - circle.lengths[:-2]) / (2 * dt)
    fd_a = (circle.velocities[2:] - circle.velocities[:-2]) / (2 * dt)
    np.testing.assert_allclose(circle.velocities[1:-1], fd_v, atol=2e-6)
    np.testing.assert_allclose(circle.accelerations[1:-1], fd_a, atol=2e-4)
    np.testing.assert_allclose(circle.velocities[[0, -1]], 0.0, atol=1e-12)


def test_feedforward_tensions_balance_the_platform_wrench(circle):
    k = np.random.default_rng(8).integers(0, len(circle), 50)
    jac = jacobian.jacobian(circle.q[k], PARAMS)
    wrench = dynamics.platform_wrench(circle.q[k], circle.qd[k], circle.qdd[k], PARAMS)
    # Physical sign: the cable wrench on the platform is -J^T f.
    balance = -np.einsum('kij,ki->kj', jac, circle.tensions[k])
    np.testing.assert_allclose(balance, wrench, atol=1e-8)
    assert np.all(circle.tension_feasible)
    assert np.all(circle.tensions >= PARAMS.f_min - 1e-9)
    assert np.all(circle.tensions <= PARAMS.f_max + 1e-9)
    np.testing.assert_allclose(circle.tension_margin, np.minimum(
        circle.tensions - PARAMS.f_min, PARAMS.f_max - circle.tensions).min(axis=1),
        atol=1e-9)


def test_tensions_at_rest_carry_the_weight():
    # At rest the vertical cable forces sum to the weight m g (statics).
    q = np.array([[0.0, 0.0, 0.1, 0.0, np.pi / 2]])
    tensions, feasible, _ = feedforward_tensions(q, np.zeros((1, 5)), np.zeros((1, 5)), PARAMS)
    assert feasible[0] and np.all(tensions > 0.0)
    wrench = dynamics.gravity_vector(q, PARAMS)[0]
    jac = jacobian.jacobian(q, PARAMS)[0]
    np.testing.assert_allclose(-jac.T @ tensions[0], wrench, atol=1e-9)
    # Cable wrench -J^T f: its z force lifts the weight m |g|.
    assert (-jac.T @ tensions[0])[2] == pytest.approx(PARAMS.total_mass * 9.81, rel=1e-9)


def test_point_to_point_samples_end_exactly_at_the_goal():
    start = np.array([0.0, 0.0, 0.1, 0.0, 1.5])
    goal = np.array([0.1, -0.05, 0.12, 0.1, 1.6])
    traj = sample_cable_trajectory(point_to_point(start, goal), PARAMS)
    np.testing.assert_allclose(traj.q[-1], goal, atol=1e-12)
    np.testing.assert_allclose(traj.lengths[-1],
                               inverse_kinematics.cable_lengths(goal, PARAMS), atol=1e-12)


def test_cable_trajectory_validates_its_arrays(circle):
    fields = {name: getattr(circle, name) for name in (
        't', 'q', 'qd', 'qdd', 'lengths', 'velocities', 'accelerations', 'tensions',
        'tension_feasible', 'tension_margin')}
    with pytest.raises(CableTrajectoryError, match='lengths'):
        CableTrajectory(**dict(fields, lengths=circle.lengths[:, :7]))
    bad = circle.velocities.copy()
    bad[3, 2] = np.nan
    with pytest.raises(CableTrajectoryError, match='non-finite'):
        CableTrajectory(**dict(fields, velocities=bad))
    with pytest.raises(CableTrajectoryError, match='uniform'):
        CableTrajectory(**dict(fields, t=circle.t * 1.01))
    with pytest.raises(CableTrajectoryError, match='rate'):
        CableTrajectory(**dict(fields, rate=0.0))
    assert not circle.lengths.flags.writeable      # samples are read-only
