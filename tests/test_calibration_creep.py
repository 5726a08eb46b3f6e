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
"""Creep excitation of the self-calibration: directions, the planned motion, the samples."""

from cdpr_kinematics import calibration as cal, inverse_kinematics
from cdpr_kinematics.params import default_robot_params
from cdpr_kinematics.testing import cdpr_command
from cdpr_planning import excitation
import numpy as np
import pytest

SPEED = 0.004        # [m/s] the fastest cable
CREEP_TIME = 1.0     # [s] per creep
POSES = 16


@pytest.fixture(scope='module')
def params():
    return default_robot_params()


@pytest.fixture(scope='module')
def creep_run(params):
    """Plan a short creep excitation and run it through the geometry-3mm plant."""
    from cdpr_simulation import offline_stack
    trajectory = excitation.plan_excitation(params, n_poses=POSES, seed=1, creep_speed=SPEED,
                                            creep_time=CREEP_TIME)
    run = offline_stack.run_offline(trajectory, params, mismatch='geometry-3mm', seed=2,
                                    mismatch_seed=2)
    return trajectory, run


def test_creep_directions_move_every_cable(params):
    """Every cable rate along d is nonzero, the fastest 1 (central differences of Eq. 9)."""
    poses = excitation.excitation_poses(params, 12, n_candidates=1500)
    directions, slowest = excitation.creep_directions(poses, params)
    eps = 1e-6
    rates = (inverse_kinematics.cable_lengths(poses + eps * directions, params)
             - inverse_kinematics.cable_lengths(poses - eps * directions, params)) / (2 * eps)
    np.testing.assert_allclose(np.max(np.abs(rates), axis=1), 1.0, atol=1e-6)
    np.testing.assert_allclose(np.min(np.abs(rates), axis=1), slowest, atol=1e-6)
    # The robot's 8 cables in 5 dimensions leave room: the slowest at half the fastest.
    assert np.all(slowest > 0.5)
    with pytest.raises(excitation.ExcitationError, match='poses'):
        excitation.creep_directions(poses[:, :4], params)
    with pytest.raises(excitation.ExcitationError, match='max_pose_rate'):
        excitation.creep_directions(poses, params, max_pose_rate=0.0)


def test_creep_excitation_slides_every_cable_in_one_direction(creep_run, params):
    """Planned: two creeps per pose, each with every cable rate of one sign, fastest SPEED."""
    trajectory, _ = creep_run
    np.testing.assert_allclose(trajectory.q[0], excitation.DEFAULT_START_POSE, atol=1e-12)
    np.testing.assert_allclose(trajectory.q[-1], excitation.DEFAULT_START_POSE, atol=1e-12)
    assert np.all(trajectory.tension_feasible)
    assert np.max(trajectory.tensions - params.f_max) <= -excitation.DEFAULT_TENSION_HEADROOM
    creeping = np.all(trajectory.qdd == 0.0, axis=1) & np.any(trajectory.qd != 0.0, axis=1)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], creeping.astype(int), [0]])))
    # (A quintic move passes qdd = 0 at one sample of its middle.)
    stretches = [(a, b) for a, b in zip(edges[::2], edges[1::2]) if b - a > 10]
    # The forward and the backward creep of a pose touch: one stretch per pose (a pose
    # whose move fails the checks is dropped).
    assert 12 <= len(stretches) <= POSES
    for start, stop in stretches:
        rates = trajectory.velocities[start:stop]
        half = (stop - start) // 2
        for part in (rates[:half - 1], rates[half + 1:]):
            assert np.all(np.abs(part) > 0.2 * SPEED)
            # (d is scaled at the pose; J_q changes along the creep.)
            assert np.all(np.abs(part) <= SPEED * 1.1)
        # Through the pose (the middle of each creep) the fastest cable runs at SPEED.
        for k in (start + half // 2, start + half + half // 2):
            assert abs(np.max(np.abs(trajectory.velocities[k])) - SPEED) < 0.02 * SPEED
            assert np.all(np.sign(part) == np.sign(part[0]))
        np.testing.assert_array_equal(np.sign(rates[0]), -np.sign(rates[-1]))
    assert np.sum(creeping) >= len(stretches) * (2 * CREEP_TIME * 1000 - 1)


def test_creep_samples_know_the_tensions_to_the_friction_error(creep_run, params):
    """
    The creep samples' tensions match the plant's, off by its Coulomb error only.

    While a drive slides, Eq. (59)-(60) give ``f = -(tau - K_c sign(w) - K_v w) / r_w``;
    the model's K_c is off by the preset's 30 %, so each sample is off by
    ``(K_c,plant - K_c) sign(w) / r_w`` (0.42 N), far less than the Coulomb band
    (1.4 N) a drive at rest leaves.
    """
    _, run = creep_run
    samples = cal.dwell_samples(run.t, run.lengths, run.velocities, run.torques, params.r_w,
                                params.K_c, params.K_v, creep=True)
    # Two per pose; a creep the position loop interrupts (a drive's rate below 0.2 mm/s
    # for a moment) may be split into stretches too short to sample.
    assert 2 * 12 - 3 <= len(samples) <= 2 * POSES
    centre = np.searchsorted(run.t, samples.t)
    pick = [np.arange(k - 45, k + 45) for k in centre]                 # the windows, 90 ms
    # Every drive slides during every sample window, with one sign (the plant's rates).
    signs = np.array([np.sign(run.velocities[k]) for k in pick])          # (N, W, 8)
    assert np.all(signs != 0.0)
    assert np.all(signs == signs[:, :1])
    tension_t = run.t[run.tension_index]
    true = np.array([run.actuated_tensions[np.abs(tension_t - t) <= 0.05].mean(axis=0)
                     for t in samples.t])
    coulomb_error = (run.plant_params.K_c - params.K_c) / params.r_w
    np.testing.assert_allclose(np.abs(coulomb_error), 0.3 * params.K_c / params.r_w)
    expected = true - signs[:, 0] * coulomb_error
    error = samples.tensions - expected
    error_model = samples.tensions - true
    assert np.sqrt(np.mean(error ** 2)) < 0.05
    assert np.max(np.abs(error)) < 0.15
    np.testing.assert_array_equal(samples.signs, signs[:, -1])
    # The statics fit the plant's Coulomb errors of the model (at the true poses and
    # geometry here), and leave less than the plain statics correction.
    from cdpr_recording.calibrate_cli import truth_vector
    true_q = np.array([run.true_pose[k].mean(axis=0) for k in pick])
    theta = truth_vector(run.truth)
    balanced, _, fitted = cal.static_tensions(true_q, samples.tensions, params, theta=theta,
                                              signs=samples.signs)
    np.testing.assert_allclose(fitted, coulomb_error, atol=0.1 * np.max(np.abs(coulomb_error)))
    plain, _, _ = cal.static_tensions(true_q, samples.tensions, params, theta=theta)
    rms = np.sqrt(np.mean((balanced - true) ** 2))
    # Seen: 0.42 N with the model's K_c, 0.28 N after the plain statics, 0.06 N with e.
    assert rms < 0.5 * np.sqrt(np.mean((plain - true) ** 2))
    assert rms < 0.3 * np.sqrt(np.mean(error_model ** 2))
    # The creep excitation has no rest dwells (the settle at the start and the final hold).
    rest = cal.dwell_samples(run.t, run.lengths, run.velocities, run.torques, params.r_w,
                             params.K_c, params.K_v)
    assert len(rest) <= 2


def test_creep_samples_of_a_synthetic_recording(params):
    """Synthetic: friction removed exactly, a sign reversal splits, rest is no creep."""
    t = np.arange(0.0, 3.0, 1e-3)
    rate = np.where(t < 1.0, 0.0, np.where(t < 2.0, 1e-3, -1e-3))[:, None] * np.ones(8)
    rate[:, 3] *= 0.5
    lengths = 1.0 + np.cumsum(rate, axis=0) * 1e-3
    tension = 10.0 + np.arange(8.0)
    omega = rate / params.r_w
    torque = -params.r_w * tension + params.K_c * np.sign(omega) + params.K_v * omega
    samples = cal.dwell_samples(t, lengths, rate, torque, params.r_w, params.K_c, params.K_v,
                                creep=True)
    assert len(samples) == 2
    np.testing.assert_allclose(samples.tensions, np.tile(tension, (2, 1)), atol=1e-9)
    np.testing.assert_allclose(samples.t, [2.0 - 0.02 - 0.05, 3.0 - 0.001 - 0.02 - 0.05],
                               atol=2e-3)
    with pytest.raises(cal.CalibrationError, match='min_creep_rate'):
        cal.dwell_samples(t, lengths, rate, torque, params.r_w, creep=True, min_creep_rate=0.0)


def test_statics_fit_the_coulomb_error_of_sliding_drives(params):
    """
    Equilibrium tensions seen through a wrong K_c of sliding drives: e and f come back.

    ``-tau / r_w`` corrected with the model's friction is ``f - s_k e_k`` (Eq. 59-60);
    with the rate signs varying over the samples, the statics (J^T f = -W e_z)
    determine e (8,) and W; then the tensions are exact.
    """
    rng = np.random.default_rng(7)
    poses = excitation.excitation_poses(params, 40, n_candidates=1500)
    _, jac_q, _ = cal.model_jacobians(poses, np.zeros(56), params)
    weight = 9.81
    raw = rng.uniform(8.0, 30.0, (len(poses), 8))
    f_true = np.empty_like(raw)
    for i, (jac, f0) in enumerate(zip(jac_q, raw)):
        f_true[i] = f0 + jac @ np.linalg.solve(jac.T @ jac, -jac.T @ f0 - weight * np.eye(5)[2])
    coulomb_error = 0.3 * params.K_c / params.r_w * np.where(rng.random(8) < 0.5, -1.0, 1.0)
    directions, _ = excitation.creep_directions(poses, params)
    rates = np.einsum('nki,ni->nk', jac_q, directions)
    signs = np.sign(rates) * np.where(np.arange(len(poses)) % 2, -1.0, 1.0)[:, None]
    measured = f_true - signs * coulomb_error
    balanced, fitted, error = cal.static_tensions(poses, measured, params, signs=signs)
    np.testing.assert_allclose(error, coulomb_error, atol=1e-9)
    assert abs(fitted - weight) < 1e-9
    np.testing.assert_allclose(balanced, f_true, atol=1e-9)
    # Without the signs the statics leave most of it (3 of 8 dimensions per sample).
    plain, _, none = cal.static_tensions(poses, measured, params)
    np.testing.assert_array_equal(none, 0.0)
    assert np.sqrt(np.mean((plain - f_true) ** 2)) > 0.1
    # Signs at rest (all 0) are the plain correction.
    zero, _, _ = cal.static_tensions(poses, measured, params, signs=np.zeros_like(signs))
    np.testing.assert_allclose(zero, plain, atol=1e-12)


def test_calibrate_a_creep_run(creep_run, params):
    """
    ``calibrate(creep=True)``: the fitted length noise is a few um, not the 16-22 um of rest.

    At rest the tension is uncertain by the Coulomb band (1.4 N), through the cable
    compliance ((1.7 m) / 5e4 N) tens of um of length; the creeps with the statics'
    Coulomb fit leave about 0.06 N (2 um). Few poses here: the threshold is loose.
    """
    from cdpr_recording.calibrate_cli import calibrate
    _, run = creep_run
    measurements = {
        't': run.t, 'lengths': run.lengths, 'velocities': run.velocities,
        'torques': run.torques, 'imu_t': run.t[run.imu_index], 'imu_yaw': run.imu_yaw,
        'desired_t': run.t, 'desired_pose': run.reference_pose, 'truth': run.truth}
    fitted = calibrate(measurements, params, creep=True)
    model = calibrate(measurements, params, creep=True, fit_friction=False)
    assert np.sum(fitted['result'].used) >= 20
    assert fitted['result'].noise_std < 8e-6
    assert fitted['result'].noise_std < 0.6 * model['result'].noise_std
    assert fitted['comparison']['max_error_projected'] < 2e-4
    # A creep run has no dwells to calibrate from.
    from cdpr_recording.calibrate_cli import CalibrationInputError
    with pytest.raises(CalibrationInputError, match='dwells found'):
        calibrate(measurements, params)


def test_sim_excite_passes_the_creep_options(tmp_path, capsys, monkeypatch):
    """``cdpr sim excite --creep-speed V --creep-time T`` plans the creep excitation."""
    asked = {}

    def plan(params, **kwargs):
        asked.update(kwargs)
        raise excitation.ExcitationError('stop before any motion')

    monkeypatch.setattr(excitation, 'plan_excitation', plan)
    main = cdpr_command('cdpr_simulation.sim_cli')
    out = tmp_path / 'excite'
    assert main(['sim', 'excite', '--creep-speed', '0.004', '--creep-time', '0.8',
                 '--out', str(out)]) == 2
    assert 'stop before any motion' in capsys.readouterr().err
    assert asked['creep_speed'] == 0.004 and asked['creep_time'] == 0.8
    assert not out.exists()
