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
"""Self-calibration: model derivatives, gauges, recovery of a synthetic truth, excitation."""

import math

from cdpr_kinematics import calibration as cal, inverse_kinematics
from cdpr_kinematics.params import default_robot_params
from cdpr_planning import excitation
import numpy as np
import pytest

COMPLIANCE = (1.0 / 5.0e4, 1.0 / 5.0e4)     # EA = 5e4 N, dead length 1 m


@pytest.fixture(scope='module')
def params():
    return default_robot_params()


@pytest.fixture(scope='module')
def poses(params):
    return excitation.excitation_poses(params, 40, n_candidates=1500)


def _truth(params, rng, size=0.003):
    """Return a random truth of `size` per element with every gauge component removed."""
    gauges = cal.gauge_basis(params)
    truth = rng.uniform(-size, size, cal.N_PARAMETERS)
    return truth - gauges @ (gauges.T @ truth)


def _tensions(poses, rng):
    return rng.uniform(5.0, 40.0, (len(poses), 8))


def test_derivatives_match_finite_differences(params, poses):
    rng = np.random.default_rng(1)
    theta = rng.normal(0.0, 2e-3, cal.N_PARAMETERS)
    f = _tensions(poses, rng)
    _, jac_q, jac_theta = cal.model_jacobians(poses, theta, params, f, COMPLIANCE)
    h = 1e-6
    for i in range(cal.N_PARAMETERS):
        e = np.zeros(cal.N_PARAMETERS)
        e[i] = h
        numeric = (cal.model_lengths(poses, theta + e, params, f, COMPLIANCE)
                   - cal.model_lengths(poses, theta - e, params, f, COMPLIANCE)) / (2 * h)
        np.testing.assert_allclose(jac_theta[..., i], numeric, atol=1e-8)
    for i in range(5):
        e = np.zeros(5)
        e[i] = h
        numeric = (cal.model_lengths(poses + e, theta, params, f, COMPLIANCE)
                   - cal.model_lengths(poses - e, theta, params, f, COMPLIANCE)) / (2 * h)
        np.testing.assert_allclose(jac_q[..., i], numeric, atol=1e-8)


def test_zero_parameters_give_the_inverse_kinematics(params, poses):
    np.testing.assert_allclose(cal.model_lengths(poses, np.zeros(56), params),
                               inverse_kinematics.cable_lengths(poses, params), atol=1e-12)


def test_model_matches_the_calibrated_robot_model(params, poses):
    """The calibrated IK of the robot model (H-model's) is this module's model unstretched."""
    rng = np.random.default_rng(2)
    theta = _truth(params, rng)
    calibrated = params.replace(base_anchor_offsets=theta[:24].reshape(8, 3),
                                platform_anchor_offsets=theta[24:48].reshape(8, 3),
                                length_offsets=theta[48:])
    np.testing.assert_allclose(cal.model_lengths(poses, theta, params),
                               inverse_kinematics.cable_lengths(poses, calibrated), atol=1e-12)
    assert cal.nominal_params(calibrated).base_anchor_offsets.sum() == 0.0


def test_gauges_are_exact_invariances(params, poses):
    """Each of the 14 gauge directions changes no length at any pose (up to a pose change)."""
    gauges = cal.gauge_basis(params)
    assert gauges.shape == (56, 14)
    np.testing.assert_allclose(gauges.T @ gauges, np.eye(14), atol=1e-12)
    lengths, jac_q, jac_theta = cal.model_jacobians(poses, np.zeros(56), params)
    _, j_red = cal.reduced_problem(np.zeros_like(lengths), jac_q, jac_theta)
    assert np.max(np.abs(j_red @ gauges)) < 1e-12
    s = np.linalg.svd(j_red, compute_uv=False)
    # Exactly 14 null directions: the rest is seen by the 3 redundant lengths.
    assert s[41] > 1e-3 * s[0]
    assert s[42] < 1e-12 * s[0]
    # A finite translation of the base anchors and a finite rotation of the
    # sub-platform 1 anchors are absorbed by a pose change exactly.
    shift = np.array([1e-3, -2e-3, 1.5e-3])
    theta = cal.join_parameters(base=np.tile(shift, (8, 1)))
    moved = poses.copy()
    moved[:, :3] += shift
    np.testing.assert_allclose(cal.model_lengths(moved, theta, params),
                               cal.model_lengths(poses, np.zeros(56), params), atol=1e-12)


@pytest.mark.parametrize('noise', [0.0, 2e-5])
def test_recovers_a_synthetic_truth(params, poses, noise):
    """3 mm truth with the gauges removed, lengths from the model (stretched), + noise."""
    rng = np.random.default_rng(3)
    truth = _truth(params, rng)
    f = _tensions(poses, rng)
    lengths = cal.model_lengths(poses, truth, params, f, COMPLIANCE)
    lengths = lengths + rng.normal(0.0, noise, lengths.shape) if noise else lengths
    result = cal.identify(lengths, params, f, noise_std=max(noise, 1e-7), max_std=5e-5,
                          statics=False)     # random tensions: no statics
    assert result.converged
    comparison = cal.truth_comparison(result, truth)
    if noise == 0.0:
        assert result.rank == 42
        assert comparison['max_error'] < 1e-8
        np.testing.assert_allclose(result.poses, poses, atol=1e-8)
        assert np.max(np.abs(result.residual_after)) < 1e-9
    else:
        # The identifiable part within a few standard deviations, and below 0.2 mm.
        assert 10 <= result.rank < 42
        err = np.abs(comparison['error_projected'])
        assert np.all(err <= 5.0 * result.parameter_std + 1e-6)
        assert comparison['max_error_projected'] < 2e-4
        assert abs(result.noise_std - noise) < 0.3 * noise
        assert np.all(result.rms_per_cable(result.residual_fit) < 1.5 * noise)
        # The directions left nominal still explain part of the 3 mm truth.
        assert np.all(result.rms_per_cable(result.residual_after)
                      < 0.2 * result.rms_per_cable(result.residual_before))
    assert np.all(result.rms_per_cable(result.residual_before) > 1e-4)


def test_maximum_a_posteriori_estimate_beats_the_projection_and_the_fit(params, poses):
    """
    The MAP estimate is closer to a truth drawn from its prior than the fit or projection.

    Truth drawn from N(0, sigma_p^2), gauges removed; the least-squares fit scatters the
    weak directions, the projection on the identifiable ones leaves the others at zero;
    the MAP estimate's limits are those two.
    """
    rng = np.random.default_rng(11)
    gauges = cal.gauge_basis(params)
    prior = 1.5e-3
    truth = rng.normal(0.0, prior, cal.N_PARAMETERS)
    truth -= gauges @ (gauges.T @ truth)
    f = _tensions(poses, rng)
    noise = 3e-5
    lengths = cal.model_lengths(poses, truth, params, f, COMPLIANCE)
    lengths = lengths + rng.normal(0.0, noise, lengths.shape)
    # The commanded poses as the second start, as cdpr calibrate passes them: near the top
    # of the workspace the nominal FK can land on another branch.
    kwargs = {'tensions': f, 'noise_std': noise, 'max_std': 5e-5, 'statics': False,
              'pose_guesses': poses}
    projected = cal.identify(lengths, params, **kwargs)
    posterior = cal.identify(lengths, params, prior_std=prior, **kwargs)
    assert 10 <= posterior.rank < 42            # the same identifiable directions reported
    assert posterior.rank == projected.rank
    np.testing.assert_allclose(posterior.theta_fit, projected.theta_fit, atol=1e-12)

    def error(theta):
        return np.linalg.norm(theta - truth)

    assert error(posterior.theta) < 0.8 * error(projected.theta)
    # Than the fit by less: the weakest directions of these 40 poses are seen to 0.03
    # (s_42; 0.9 of the fit's error), and the fit is the MAP estimate without the prior.
    assert error(posterior.theta) < 0.95 * error(projected.theta_fit)
    # Its standard deviations are below the prior's and above the noise-only ones.
    assert np.all(posterior.parameter_std <= prior * (1.0 + 1e-9))
    # No prior information: the fit; a prior far tighter than the data: nominal.
    wide = cal.identify(lengths, params, prior_std=1.0, **kwargs)
    np.testing.assert_allclose(wide.theta, wide.theta_fit, atol=1e-9)
    tight = cal.identify(lengths, params, prior_std=1e-9, **kwargs)
    assert np.max(np.abs(tight.theta)) < 1e-6
    # Shrinkage per direction, as the normal equations of the linearised MAP problem give
    # it (independent of the SVD): (J^T J + (sigma / sigma_p)^2 I) theta = J^T J theta_LS.
    residual, jac_q, jac_theta = cal.model_jacobians(posterior.poses, posterior.theta_fit,
                                                     params, f, COMPLIANCE)
    _, j_red = cal.reduced_problem(residual - lengths, jac_q, jac_theta)
    normal = j_red.T @ j_red
    direct = np.linalg.solve(normal + (noise / prior) ** 2 * np.eye(cal.N_PARAMETERS),
                             normal @ posterior.theta_fit)
    np.testing.assert_allclose(posterior.theta, direct, atol=3e-6)
    for bad in (0.0, -1e-3, math.nan):
        with pytest.raises(cal.CalibrationError, match='prior_std'):
            cal.identify(lengths, params, prior_std=bad, **kwargs)


def test_statics_remove_five_of_the_eight_dimensions_of_the_friction_error(params, poses):
    """Tensions in equilibrium (J^T f = -W e_z) plus the Coulomb band: 5/8 of it removed."""
    rng = np.random.default_rng(5)
    _, jac_q, _ = cal.model_jacobians(poses, np.zeros(56), params)
    weight = 9.81
    # Equilibrium tensions: the least-norm change of random ones onto J^T f = -W e_z.
    raw = rng.uniform(8.0, 30.0, (len(poses), 8))
    f_true = np.empty_like(raw)
    for i, (jac, f0) in enumerate(zip(jac_q, raw)):
        rhs = -jac.T @ f0 - weight * np.eye(5)[2]
        f_true[i] = f0 + jac @ np.linalg.solve(jac.T @ jac, rhs)
    np.testing.assert_allclose(np.einsum('nki,nk->ni', jac_q, f_true),
                               np.tile([0.0, 0.0, -weight, 0.0, 0.0], (len(poses), 1)),
                               atol=1e-9)
    error = rng.uniform(-1.4, 1.4, f_true.shape)        # K_c / r_w of a drive at rest
    balanced, fitted, _ = cal.static_tensions(poses, f_true + error, params)
    assert abs(fitted - weight) < 0.05 * weight
    ratio = np.sqrt(np.mean((balanced - f_true) ** 2) / np.mean(error ** 2))
    assert 0.45 < ratio < 0.8                          # sqrt(3/8) = 0.61 expected
    np.testing.assert_allclose(np.einsum('nki,nk->ni', jac_q, balanced)[:, [0, 1, 3, 4]],
                               0.0, atol=1e-9)
    # Exact tensions stay exact; a cable taken as slack keeps its value.
    same, _, _ = cal.static_tensions(poses, f_true, params)
    np.testing.assert_allclose(same, f_true, atol=1e-9)
    valid = np.ones(f_true.shape, dtype=bool)
    valid[:, 6] = False
    kept, _, _ = cal.static_tensions(poses, f_true + error, params, valid=valid)
    np.testing.assert_array_equal(kept[:, 6], (f_true + error)[:, 6])


def test_slack_cables_are_left_out(params, poses):
    rng = np.random.default_rng(4)
    truth = _truth(params, rng)
    f = _tensions(poses, rng)
    lengths = cal.model_lengths(poses, truth, params, f, COMPLIANCE)
    f[::4, 5] = 0.5                        # slack: the encoder pays out 5 mm more
    lengths[::4, 5] += 5e-3
    result = cal.identify(lengths, params, f, noise_std=1e-7, statics=False,
                          pose_guesses=poses)     # the commanded poses, as cdpr calibrate
    assert np.sum(~result.valid) == len(poses[::4])
    assert cal.truth_comparison(result, truth)['max_error'] < 1e-7


def test_dwell_samples_average_the_ends_of_the_dwells(params):
    t = np.arange(0.0, 3.0, 1e-3)
    lengths = np.ones((len(t), 8))
    moving = (t > 1.0) & (t < 1.5)
    lengths[moving] += 0.1 * np.sin(np.pi * (t[moving] - 1.0) / 0.5)[:, None]
    velocities = np.gradient(lengths, t, axis=0)
    torque = np.full((len(t), 8), -0.3)
    samples = cal.dwell_samples(t, lengths, velocities, torque, params.r_w)
    assert len(samples) == 2
    np.testing.assert_allclose(samples.tensions, 0.3 / 0.03)
    assert samples.t[0] < 1.0 < samples.t[1]
    with pytest.raises(cal.CalibrationError, match='lengths'):
        cal.dwell_samples(t, lengths[:, :7], velocities, torque, params.r_w)


def test_identify_refuses_bad_input(params, poses):
    lengths = inverse_kinematics.cable_lengths(poses, params)
    with pytest.raises(cal.CalibrationError, match='at least 12'):
        cal.identify(lengths[:5], params)
    with pytest.raises(cal.CalibrationError, match='lengths'):
        cal.identify(lengths[:, :7], params)
    bad = lengths.copy()
    bad[0, 0] = math.nan
    with pytest.raises(cal.CalibrationError, match='lengths'):
        cal.identify(bad, params)


def test_excitation_passes_the_checks(params):
    """A short excitation: dwell poses feasible, moves checked, starts and ends at home."""
    trajectory = excitation.plan_excitation(params, n_poses=16, dwell=0.3, seed=1)
    np.testing.assert_allclose(trajectory.q[0], excitation.DEFAULT_START_POSE, atol=1e-12)
    np.testing.assert_allclose(trajectory.q[-1], excitation.DEFAULT_START_POSE, atol=1e-12)
    np.testing.assert_allclose(trajectory.t, np.arange(len(trajectory)) / 1000.0)
    assert np.all(trajectory.tension_feasible)
    at_rest = np.all(trajectory.qd == 0.0, axis=1)
    assert 12 * 300 <= np.sum(at_rest)
    # Every coordinate is excited.
    assert np.all(np.ptp(trajectory.q, axis=0) > [0.2, 0.2, 0.1, 0.3, 0.5])
    # The feedforward tensions keep the default headroom below f_max on the whole motion.
    assert np.max(trajectory.tensions - params.f_max) <= -excitation.DEFAULT_TENSION_HEADROOM


def test_excitation_tension_headroom_bites(params):
    """
    The headroom below f_max holds at the dwells and on the moves, and it removes poses.

    A robot being calibrated pulls its cables against each other (its geometry is off);
    the candidates the headroom removes are real ones (planned above f_max - headroom).
    """
    headroom = 25.0
    pool, tensions = excitation._candidates(params, 3000, 0, 2.0, excitation.EXCITATION_BOX)
    assert np.sum(np.max(tensions - params.f_max, axis=1) > -headroom) >= 5
    kept, kept_tensions = excitation._candidates(params, 3000, 0, 2.0,
                                                 excitation.EXCITATION_BOX, headroom)
    assert 0 < len(kept) < len(pool)
    assert np.max(kept_tensions - params.f_max) <= -headroom
    # Independent of the filter: the feedforward tensions of the kept poses at rest.
    from cdpr_planning.cable_trajectory import feedforward_tensions
    zero = np.zeros_like(kept)
    np.testing.assert_allclose(feedforward_tensions(kept, zero, zero, params)[0],
                               kept_tensions, atol=1e-9)
    trajectory = excitation.plan_excitation(params, n_poses=14, dwell=0.3, seed=2,
                                            tension_headroom=headroom)
    assert np.max(trajectory.tensions - params.f_max) <= -headroom
    with pytest.raises(excitation.ExcitationError, match='tension_headroom'):
        excitation.excitation_poses(params, 14, tension_headroom=-1.0)


def test_excitation_drops_the_start_of_a_move_that_fails_twice(params, monkeypatch):
    """
    A pose that every move out of it fails from loses its successor once, then itself.

    The check rejects any move that starts at pose X (as a cable collision on the way
    out of X would): the first rejection drops X's successor, the second, in the same
    segment, drops X; the motion then passes with every other pose kept, in order.
    """
    poses = excitation.excitation_poses(params, 14, n_candidates=1500)
    bad = poses[5]
    monkeypatch.setattr(excitation, 'excitation_poses', lambda *a, **k: poses.copy())
    rejected = []

    def check(cable, params_):
        at_bad = np.flatnonzero(np.all(np.abs(cable.q - bad) < 1e-12, axis=1))
        if len(at_bad):
            t = cable.t[at_bad[-1] + 1]
            rejected.append(t)
            raise excitation.GoalRejected(excitation.Reason.OUTSIDE_WORKSPACE, 'leaves X',
                                          time=float(t))

    monkeypatch.setattr(excitation, 'check_cable_trajectory', check)
    trajectory = excitation.plan_excitation(params, dwell=0.3)
    assert len(rejected) == 2
    expected = np.delete(poses, [5, 6], axis=0)
    at_rest = np.all(trajectory.qd == 0.0, axis=1)
    held = [q for q in expected if np.any(np.all(np.abs(trajectory.q[at_rest] - q) < 1e-12,
                                                 axis=1))]
    assert len(held) == len(expected)
    for dropped in (bad, poses[6]):
        assert not np.any(np.all(np.abs(trajectory.q - dropped) < 1e-12, axis=1))
