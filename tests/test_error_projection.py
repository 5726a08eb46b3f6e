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
"""The PID acts on the length error a pose can produce, never on the geometric rest."""

from cdpr_control.controller import ControllerState, JointSpaceController
from cdpr_control.controller_config import ControllerConfig, ErrorProjection
from cdpr_control.error_projection import range_projectors, range_projectors_along
from cdpr_kinematics.inverse_kinematics import cable_lengths
from cdpr_kinematics.jacobian import jacobian, pose_jacobian
from cdpr_kinematics.params import load_robot_params
import numpy as np
import pytest

PARAMS = load_robot_params()
POSES = np.array([[0.0, 0.0, 0.1, 0.0, 0.5 * np.pi],
                  [0.12, -0.08, 0.05, 0.3, 1.2],
                  [-0.1, 0.15, 0.2, -0.4, 2.0]])
DT = 1e-3


def _null_basis(q):
    # Orthonormal basis (8, 3) of the null space of (dl/dq)^T, from the SVD.
    u = np.linalg.svd(pose_jacobian(q, PARAMS))[0]
    return u[:, 5:]


def test_projector_is_the_orthogonal_projector_onto_the_range_of_dl_dq():
    projectors = range_projectors(POSES, PARAMS)
    assert projectors.shape == (3, 8, 8)
    for q, p in zip(POSES, projectors):
        np.testing.assert_allclose(p, p.T, atol=1e-14)
        np.testing.assert_allclose(p @ p, p, atol=1e-13)
        assert np.trace(p) == pytest.approx(5.0, abs=1e-12)
        # A small pose change, by inverse kinematics (not the Jacobian): its length
        # change is in the range, up to second order.
        for k in range(5):
            dq = np.zeros(5)
            dq[k] = 1e-6
            dl = cable_lengths(q + dq, PARAMS) - cable_lengths(q - dq, PARAMS)
            np.testing.assert_allclose(p @ dl, dl, atol=1e-15)
        # The rest is the null space of (dl/dq)^T: no force along x, y, z, psi, theta.
        null = np.eye(8) - p
        np.testing.assert_allclose(pose_jacobian(q, PARAMS).T @ null, 0.0, atol=1e-13)
    # One pose at a time gives the same as the batch.
    np.testing.assert_allclose(range_projectors(POSES[1], PARAMS), projectors[1], atol=1e-15)


def test_projectors_along_a_motion_are_interpolated_between_exact_ones():
    s = np.linspace(0.0, 1.0, 95)[:, None]
    q = POSES[0] + s * (POSES[1] - POSES[0]) * 0.05        # a short straight move
    along = range_projectors_along(q, PARAMS, stride=10)
    exact = range_projectors(q, PARAMS)
    np.testing.assert_allclose(along[::10], exact[::10], atol=1e-15)
    np.testing.assert_allclose(along[-1], exact[-1], atol=1e-15)
    np.testing.assert_allclose(along, exact, atol=1e-5)
    assert range_projectors_along(q[:1], PARAMS).shape == (1, 8, 8)


def test_one_internal_force_of_the_tension_distribution_is_in_the_null_space():
    # The unit null vector n of J^T (all 7 columns, the tension distribution's
    # internal force) is one of the 3 directions the PID leaves alone.
    for q, p in zip(POSES, range_projectors(POSES, PARAMS)):
        n = np.linalg.svd(jacobian(q, PARAMS).T)[2][-1]
        np.testing.assert_allclose(jacobian(q, PARAMS).T @ n, 0.0, atol=1e-13)
        np.testing.assert_allclose(p @ n, 0.0, atol=1e-13)


def test_bad_poses_are_refused():
    with pytest.raises(ValueError, match='pose'):
        range_projectors([0.0, 0.0, np.nan, 0.0, 1.0], PARAMS)
    with pytest.raises(ValueError, match='pose'):
        range_projectors(np.zeros((2, 4)), PARAMS)


def _holding_controller(projection, compiled=True):
    config = ControllerConfig(error_projection=projection, tension_tolerance=1e3)
    ctrl = JointSpaceController(PARAMS, config, compiled=compiled)
    q = POSES[1]
    lengths = cable_lengths(q, PARAMS)
    ctrl.engage(q, lengths)
    return ctrl, q, lengths


@pytest.mark.parametrize('compiled', [True, False], ids=['compiled', 'numpy'])
def test_a_geometric_inconsistency_winds_up_nothing(compiled):
    # The encoders read 2 mm off the model's lengths along the null space: a platform
    # of another geometry, at the same pose. With the projection the command stays
    # the holding torques (no feedback, no integral); without it the integral winds
    # up internal force (500 N m/(m s) x 2 mm x 1 s = 1 N m = 33 N on a cable).
    outputs = {}
    for projection in ErrorProjection:
        ctrl, q, lengths = _holding_controller(projection, compiled)
        hold = ctrl.torque.copy()
        inconsistent = lengths + 2e-3 * _null_basis(q) @ np.array([0.6, -0.48, 0.64])
        for k in range(1000):
            tau = ctrl.update(k * DT, inconsistent, np.zeros(8))
        assert ctrl.state is ControllerState.HOLDING
        outputs[projection] = (tau - hold, ctrl.pid.integral.copy())
    step, integral = outputs[ErrorProjection.RANGE]
    np.testing.assert_allclose(step, 0.0, atol=1e-12)
    np.testing.assert_allclose(integral, 0.0, atol=1e-12)
    step, integral = outputs[ErrorProjection.NONE]
    assert np.max(np.abs(integral)) > 0.1                  # N m, bound 0.3 N m
    assert np.max(np.abs(step)) > 0.1


@pytest.mark.parametrize('compiled', [True, False], ids=['compiled', 'numpy'])
def test_an_error_a_pose_can_produce_is_corrected_as_before(compiled):
    # The platform 1 mm off in x (by inverse kinematics): the error is in the range,
    # so the projected PID reacts as the plain one does, up to the second order
    # of the displacement.
    outputs = []
    for projection in ErrorProjection:
        ctrl, q, _ = _holding_controller(projection, compiled)
        displaced = cable_lengths(q + np.array([1e-3, 0.0, 0.0, 0.0, 0.0]), PARAMS)
        for k in range(50):
            tau = ctrl.update(k * DT, displaced, np.zeros(8))
        outputs.append(tau.copy())
    assert np.max(np.abs(outputs[0] - outputs[1])) < 1e-3 * np.max(np.abs(outputs[1]))


@pytest.fixture(scope='module')
def circle():
    from cdpr_simulation import offline_stack
    return offline_stack.plan_circle(PARAMS, 5.0)


def _circle_with_attachment_error(circle, projection, error):
    # The offline stack on the Eq. (65) circle, every attachment point of the plant
    # moved by ``error`` (and the default preset's mass and friction errors).
    import dataclasses
    from cdpr_simulation import offline_stack
    from cdpr_simulation.simulation_config import load_simulation_config
    sim = load_simulation_config()
    preset = dataclasses.replace(sim.preset('default'), name='attachment',
                                 attachment_error=error)
    sim = dataclasses.replace(sim, presets={**sim.presets, 'attachment': preset})
    config = ControllerConfig(error_projection=projection)
    return offline_stack.run_offline(circle, PARAMS, mismatch='attachment', sim_config=sim,
                                     controller_config=config)


def test_the_circle_stays_taut_under_attachment_errors_only_with_the_projection(circle):
    # 1 mm on every attachment point: the plain PID winds the 3 inconsistent
    # components up until a cable goes slack; the projected PID leaves them to the
    # tension feedforward, and the minimum tension stays that of the distribution.
    runs = {p: _circle_with_attachment_error(circle, p, 1e-3) for p in ErrorProjection}
    projected, plain = runs[ErrorProjection.RANGE], runs[ErrorProjection.NONE]
    for run in runs.values():
        assert run.info['controller_fault'] == 'NONE' and not run.info['failure']
    assert plain.tensions.min() <= 0.0                    # a slack strand
    assert projected.tensions.min() > 1.0                 # N
    assert np.abs(projected.torques).max() < np.abs(plain.torques).max()
