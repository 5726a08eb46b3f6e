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
"""Tests of the closed-form forward kinematics (Eq. 10-23)."""

import math

from cdpr_kinematics import fk_refinement
from cdpr_kinematics.fk_refinement import cable_rows, gauss_newton, lengths_and_jacobian
from cdpr_kinematics.forward_kinematics import (
    forward_kinematics, forward_kinematics_batch, forward_kinematics_candidates,
    NoRealSolutionError)
from cdpr_kinematics.geometry import actuated_cable_geometry, end_effector_angle, ModelInputError
from cdpr_kinematics.inverse_kinematics import cable_lengths
from cdpr_kinematics.jacobian import jacobian, POSE_COLUMNS, pose_jacobian
from cdpr_kinematics.params import RobotParams
from cdpr_kinematics.testing import random_poses
import numpy as np
import pytest

PARAMS = RobotParams()


def test_round_trip_over_thousands_of_poses():
    rng = np.random.default_rng(22)
    poses = random_poses(rng, 2000)
    lengths = cable_lengths(poses, PARAMS)
    for q, lengths_k in zip(poses, lengths):
        result = forward_kinematics(lengths_k, PARAMS)
        assert np.abs(result.pose - q).max() <= 1e-9
        assert result.rms <= 1e-12 and result.mismatch <= 1e-9
    # Without refinement the closed form alone is exact for consistent lengths.
    for q, lengths_k in zip(poses[:200], lengths[:200]):
        assert np.abs(forward_kinematics(lengths_k, PARAMS, refine=False).pose - q).max() < 1e-9


def test_candidates_hold_both_branches_of_both_subplatforms():
    q = np.array([0.2, -0.1, 0.0, 0.1, 1.5])
    candidates = forward_kinematics_candidates(cable_lengths(q, PARAMS), PARAMS)
    assert sorted(c.branch for c in candidates) == [(-1, -1), (-1, 1), (1, -1), (1, 1)]
    np.testing.assert_allclose(candidates[0].pose, q, atol=1e-12)
    assert candidates[0].mismatch < 1e-12
    assert all(c.mismatch > 1e-3 for c in candidates[1:])
    # Each wrong combination still hangs below the anchors and is a real pose.
    assert all(c.pose[2] < 0.5 * PARAMS.L_A3 for c in candidates)


def test_mirror_plane_is_disambiguated_by_plausibility():
    """On x = y both branches of sub-platform 1 fit all 8 lengths exactly."""
    q = np.array([0.15, 0.15, -0.05, 0.2, 1.7])
    lengths = cable_lengths(q, PARAMS)
    candidates = forward_kinematics_candidates(lengths, PARAMS)
    exact = [c for c in candidates if c.mismatch < 1e-9]
    assert len(exact) == 2
    mirrored = [c for c in exact if not c.plausible][0]
    np.testing.assert_allclose(cable_lengths(mirrored.pose, PARAMS), lengths, atol=1e-12)
    np.testing.assert_allclose(forward_kinematics(lengths, PARAMS).pose, q, atol=1e-12)


def test_noisy_lengths_degrade_gracefully():
    """Pose error stays within the noise amplified by the least-squares pseudo-inverse."""
    rng = np.random.default_rng(23)
    for q in random_poses(rng, 100):
        lengths = cable_lengths(q, PARAMS)
        noise = rng.normal(0.0, 2e-4, 8)
        result = forward_kinematics(lengths + noise, PARAMS)
        gain = np.linalg.norm(np.linalg.pinv(pose_jacobian(q, PARAMS)), 2)
        bound = gain * np.linalg.norm(noise)
        assert np.linalg.norm(result.pose - q) <= 1.05 * bound + 1e-9
        np.testing.assert_allclose(result.residual, cable_lengths(result.pose, PARAMS)
                                   - (lengths + noise), atol=1e-15)
        # Least squares: the residual is orthogonal to the columns of J.
        gradient = pose_jacobian(result.pose, PARAMS).T @ result.residual
        np.testing.assert_allclose(gradient, 0.0, atol=1e-8)


def test_encoder_quantisation():
    rng = np.random.default_rng(24)
    step = 2 * math.pi * PARAMS.r_w[0] / 2 ** 17     # 17-bit encoder on the winch
    for q in random_poses(rng, 50):
        lengths = np.round(cable_lengths(q, PARAMS) / step) * step
        result = forward_kinematics(lengths, PARAMS)
        assert np.abs(result.pose[:3] - q[:3]).max() < 50 * step
        assert result.rms <= step


def test_end_effector_angle_is_reported():
    q = np.array([0.0, 0.1, 0.0, 0.05, 1.4])
    result = forward_kinematics(cable_lengths(q, PARAMS), PARAMS)
    assert result.phi == pytest.approx(end_effector_angle(q[3], q[4], PARAMS), abs=1e-12)


@pytest.mark.parametrize('lengths, match', [
    (np.full(8, 0.1), 'no real solution'),                 # cables too short to reach
    (np.array([0.9, 0.9, 0.9, 0.9, 2.5, 0.9, 0.9, 0.9]), 'no real solution'),
    (np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, -1.0]), '> 0'),
])
def test_unreachable_lengths_raise_a_clear_error(lengths, match):
    with pytest.raises(NoRealSolutionError, match=match):
        forward_kinematics(lengths, PARAMS)


@pytest.mark.parametrize('lengths', [np.ones(7), np.full(8, np.nan), 'lengths'])
def test_malformed_lengths_are_rejected(lengths):
    with pytest.raises(ModelInputError):
        forward_kinematics(lengths, PARAMS)


def test_random_lengths_give_a_finite_pose_or_a_clear_error():
    """Fuzz: arbitrary lengths never produce NaN or an obscure exception."""
    rng = np.random.default_rng(25)
    solved = rejected = 0
    arbitrary = rng.uniform(0.05, 2.5, (500, 8))
    disturbed = cable_lengths(random_poses(rng, 1500), PARAMS) + rng.uniform(-0.03, 0.03,
                                                                             (1500, 8))
    for lengths in np.concatenate([arbitrary, disturbed]):
        try:
            result = forward_kinematics(lengths, PARAMS)
        except NoRealSolutionError:
            rejected += 1
            continue
        solved += 1
        assert np.all(np.isfinite(result.pose)) and np.isfinite(result.rms)
    assert rejected > 500 and solved > 500
    # Slightly perturbed real lengths are always solved.
    q = np.array([0.1, 0.2, -0.1, 0.1, 1.6])
    gain = np.linalg.norm(np.linalg.pinv(pose_jacobian(q, PARAMS)), 2)
    for _ in range(50):
        noise = rng.uniform(-5e-4, 5e-4, 8)
        error = forward_kinematics(cable_lengths(q, PARAMS) + noise, PARAMS).pose - q
        assert np.linalg.norm(error) <= 1.1 * gain * np.linalg.norm(noise)


def test_round_trip_on_a_rectangular_base_with_other_dimensions():
    params = PARAMS.replace(L_A1=1.6, L_A2=1.0, L_A3=1.1, L_B1=0.2, L_B2=0.1, dL_B=0.03)
    rng = np.random.default_rng(26)
    poses = np.column_stack([rng.uniform(-0.6, 0.6, 300), rng.uniform(-0.35, 0.35, 300),
                             rng.uniform(-0.5, 0.3, 300), rng.uniform(-0.5, 0.5, 300),
                             rng.uniform(0.5, 2.6, 300)])
    for q, lengths in zip(poses, cable_lengths(poses, params)):
        assert np.abs(forward_kinematics(lengths, params).pose - q).max() <= 1e-9


def test_batch_matches_single_calls():
    rng = np.random.default_rng(27)
    poses = random_poses(rng, 400)
    exact = cable_lengths(poses, PARAMS)
    batch = forward_kinematics_batch(exact.reshape(20, 20, 8), PARAMS)
    assert batch.pose.shape == (20, 20, 5) and batch.ok.all()
    np.testing.assert_allclose(batch.pose.reshape(400, 5), poses, atol=1e-9)
    noisy = exact + rng.normal(0.0, 1e-4, exact.shape)
    batch = forward_kinematics_batch(noisy, PARAMS)
    for k in range(0, 400, 10):
        single = forward_kinematics(noisy[k], PARAMS)
        np.testing.assert_allclose(batch.pose[k], single.pose, atol=1e-7)
        assert batch.rms[k] == pytest.approx(single.rms, rel=1e-6)


def test_batch_reports_unreachable_samples():
    lengths = cable_lengths(np.array([[0.0, 0.0, 0.0, 0.0, 1.5], [0.1, 0.1, 0.0, 0.0, 1.5],
                                      [0.2, 0.0, -0.1, 0.1, 1.2]]), PARAMS)
    lengths[1] = 0.1
    with pytest.raises(NoRealSolutionError, match='sample 1'):
        forward_kinematics_batch(lengths, PARAMS)
    masked = forward_kinematics_batch(lengths, PARAMS, on_error='mask')
    assert list(masked.ok) == [True, False, True]
    assert np.isnan(masked.pose[1]).all() and np.isfinite(masked.pose[[0, 2]]).all()
    with pytest.raises(ValueError, match='on_error'):
        forward_kinematics_batch(lengths, PARAMS, on_error='ignore')


def test_kernel_lengths_and_jacobian_are_bitwise_the_model_functions():
    """The kernel's l(q) and dl/dq are bitwise cable_lengths and the pose columns of J."""
    rows = cable_rows(PARAMS)
    for q in random_poses(np.random.default_rng(28), 50):
        lengths, jac = lengths_and_jacobian(q, rows)
        np.testing.assert_array_equal(lengths, cable_lengths(q, PARAMS))
        np.testing.assert_array_equal(jac, jacobian(q, PARAMS)[:, POSE_COLUMNS])
        lengths_py, jac_py = lengths_and_jacobian.py_func(q, rows)
        np.testing.assert_array_equal(lengths_py, lengths)
        np.testing.assert_array_equal(jac_py, jac)


def test_cable_rows_are_cached_read_only_geometry():
    rows = cable_rows(PARAMS)
    assert rows is cable_rows(PARAMS) and rows.shape == (8, 9) and not rows.flags.writeable
    np.testing.assert_array_equal(rows, actuated_cable_geometry(PARAMS).rows)


def test_normal_step_solves_the_normal_equations_or_reports_singular():
    rng = np.random.default_rng(30)
    for solve in (fk_refinement._normal_step, fk_refinement._normal_step.py_func):
        for _ in range(20):
            jac = rng.normal(size=(8, 5))
            residual = rng.normal(size=8)
            step, ok = solve(jac, residual)
            assert ok
            np.testing.assert_allclose(step, np.linalg.lstsq(jac, residual, rcond=None)[0],
                                       rtol=1e-10, atol=1e-12)
        jac[:, 3] = 0.0                                    # psi not observable
        assert not solve(jac, residual)[1]
        jac[:, 3] = np.nan
        assert not solve(jac, residual)[1]


def test_compiled_refinement_is_the_interpreted_one(monkeypatch):
    """gauss_newton and its .py_func (helpers interpreted too) give the same refinement."""
    rng = np.random.default_rng(31)
    rows = cable_rows(PARAMS)
    cases = []
    for q in random_poses(rng, 30):
        exact = cable_lengths(q, PARAMS)
        for lengths in (exact, exact + rng.normal(0.0, 3e-4, 8)):
            start = forward_kinematics(lengths, PARAMS, refine=False).pose
            for max_iterations in (0, 1, 8):
                cases.append((start, lengths, max_iterations,
                              gauss_newton(start, lengths, rows, max_iterations)))
    for name in ('lengths_and_jacobian', '_normal_step', '_sum_of_squares'):
        monkeypatch.setattr(fk_refinement, name, getattr(fk_refinement, name).py_func)
    refined = 0
    for start, lengths, max_iterations, compiled in cases:
        pose, residual, cost, iterations = gauss_newton.py_func(start, lengths, rows,
                                                                max_iterations)
        assert iterations == compiled[3] <= max_iterations
        np.testing.assert_array_equal(pose, compiled[0])
        np.testing.assert_array_equal(residual, compiled[1])
        assert cost == compiled[2]
        refined += iterations > 0
    assert refined >= 30


def reference_gauss_newton(pose, lengths, max_iterations=8):
    """Return (pose, iterations) of the documented refinement, with the public functions."""
    residual = cable_lengths(pose, PARAMS) - lengths
    iterations = 0
    while iterations < max_iterations:
        jac = pose_jacobian(pose, PARAMS)
        step = np.linalg.solve(jac.T @ jac, jac.T) @ residual
        trial = pose - step
        trial_residual = cable_lengths(trial, PARAMS) - lengths
        if not trial_residual @ trial_residual < residual @ residual:
            break
        iterations += 1
        pose, residual = trial, trial_residual
        if np.abs(step).max() < 1e-6:
            break
    return pose, iterations


def test_refinement_matches_a_plain_gauss_newton_on_noisy_lengths():
    rng = np.random.default_rng(29)
    for q in random_poses(rng, 60):
        noisy = cable_lengths(q, PARAMS) + rng.normal(0.0, 3e-4, 8)
        result = forward_kinematics(noisy, PARAMS)
        start = forward_kinematics(noisy, PARAMS, refine=False).pose
        pose, iterations = reference_gauss_newton(start, noisy)
        assert result.iterations == iterations >= 1
        np.testing.assert_allclose(result.pose, pose, atol=1e-12)
        np.testing.assert_allclose(result.residual, cable_lengths(result.pose, PARAMS) - noisy,
                                   atol=1e-15)
