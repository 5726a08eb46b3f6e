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
"""Geometry mismatch presets: gauge removal, encoder zero errors, the recorded truth."""

import math

from cdpr_kinematics import geometry
from cdpr_kinematics.inverse_kinematics import cable_lengths
from cdpr_kinematics.params import load_robot_params
from cdpr_simulation import plant_kernel, simulation_config as sc
from cdpr_simulation.simulated_robot import _PlantGeometry, SimulatedRobot
from cdpr_simulation.simulation_truth import simulation_truth, truth_from_metadata, truth_metadata
import numpy as np
import pytest

PARAMS = load_robot_params()
CONFIG = sc.load_simulation_config()
HOME = (0.0, 0.0, 0.1, 0.0, 0.5 * math.pi)
POSES = [(0.3, 0.0, 0.1, 0.0, 0.5 * math.pi), (0.0, 0.0, 0.1, 0.0, 0.5 * math.pi),
         (-0.1, 0.15, 0.0, 0.2, 1.3), (0.1, -0.2, 0.2, -0.15, 1.9)]


def _independent_effective(params, robot):
    """Da, Db (8, 3) of the plant's anchors against the nominal model's."""
    nominal = geometry.actuated_cable_geometry(params)
    a, b = robot.actuated_anchors
    return a - nominal.a, b - nominal.b_local


@pytest.mark.parametrize('name, radius', [('geometry-1mm', 1e-3), ('geometry-3mm', 3e-3)])
@pytest.mark.parametrize('seed', [0, 1, 7])
def test_geometry_presets_remove_the_seven_gauges_and_stay_within_the_radius(
        name, radius, seed):
    preset = CONFIG.preset(name)
    _, config = sc.apply_mismatch(PARAMS, CONFIG.plant, preset, seed=seed)
    robot = SimulatedRobot(PARAMS, config, initial_pose=HOME)
    da, db = _independent_effective(PARAMS, robot)
    nominal = geometry.actuated_cable_geometry(PARAMS)
    a, b = nominal.a, nominal.b_local
    # Re-derived here, not with simulation_config.gauge_components.
    assert np.allclose(da.mean(axis=0), 0.0, atol=1e-15)                      # (a)
    assert abs(np.sum(a[:, 0] * da[:, 1] - a[:, 1] * da[:, 0])) < 1e-15        # (b)
    assert abs(np.mean(db[:, 2])) < 1e-15                                      # (c)
    for s in (0, 1):                                                           # (d)
        k = np.array(geometry.SUBPLATFORM_OF_CABLE) == s
        assert abs(np.sum(b[k, 0] * db[k, 1] - b[k, 1] * db[k, 0])) < 1e-15
    norms = np.concatenate([np.linalg.norm(config.base_attachment_offsets, axis=-1).ravel(),
                            np.linalg.norm(config.platform_attachment_offsets, axis=-1).ravel()])
    assert norms.max() <= radius * (1 + 1e-12)
    assert norms.max() > 0.3 * radius                       # a real error, not a zero one
    assert np.all(np.abs(config.home_length_offsets) <= radius)
    assert np.ptp(config.home_length_offsets) > 0.2 * radius
    # Coincident points of Eq. (1)-(2) stay one point.
    base = config.base_attachment_offsets
    assert np.array_equal(base[0, 2], base[2, 1]) and np.array_equal(base[3, 2], base[1, 1])
    platform = config.platform_attachment_offsets
    assert all(np.array_equal(platform[i, 1], platform[i, 2]) for i in range(4))
    assert np.allclose(sc.gauge_components(PARAMS, base, platform), 0.0, atol=1e-17)


def test_gauge_removal_is_a_projection_and_the_default_preset_is_unchanged():
    rng = np.random.default_rng(3)
    base = rng.normal(0, 1e-3, (4, 3, 3))
    platform = rng.normal(0, 1e-3, (4, 3, 3))
    assert np.max(np.abs(sc.gauge_components(PARAMS, base, platform))) > 1e-4
    once = sc.remove_gauges(PARAMS, base, platform)
    twice = sc.remove_gauges(PARAMS, *once)
    np.testing.assert_allclose(twice[0], once[0], atol=1e-18)
    np.testing.assert_allclose(twice[1], once[1], atol=1e-18)
    # `default` keeps today's draw: every distinct point moved by exactly 0.5 mm, no
    # encoder zero error.
    _, config = sc.apply_mismatch(PARAMS, CONFIG.plant, CONFIG.preset('default'), seed=1)
    np.testing.assert_allclose(np.linalg.norm(config.base_attachment_offsets, axis=-1), 5e-4)
    assert np.all(config.home_length_offsets == 0.0)


def _rotated(points, angle):
    c, s = math.cos(angle), math.sin(angle)
    out = np.array(points, dtype=float)
    x, y = out[..., 0].copy(), out[..., 1].copy()
    out[..., 0], out[..., 1] = c * x - s * y, s * x + c * y
    return out


def test_the_seven_gauges_leave_every_cable_length_unchanged():
    """Exact rigid motions of the points, with the pose mapped, give the same lengths."""
    rng = np.random.default_rng(5)
    base = rng.normal(0, 2e-3, (4, 3, 3))
    platform = rng.normal(0, 2e-3, (4, 3, 3))
    a_all = geometry.base_attachment_points(PARAMS)
    b_all = geometry.platform_attachment_points_local(PARAMS)

    def lengths(base_offsets, platform_offsets, q):
        config = CONFIG.plant.replace(base_attachment_offsets=base_offsets,
                                      platform_attachment_offsets=platform_offsets)
        return _PlantGeometry(PARAMS, config).vectors(np.asarray(q, dtype=float))[0]

    t, alpha, d, beta = np.array([2e-3, -1e-3, 3e-3]), 4e-3, -2e-3, (3e-3, -5e-3)
    moved_base_rotation = _rotated(a_all + base, alpha) - a_all
    for q in POSES:
        q = np.array(q)
        reference = lengths(base, platform, q)
        # (a) translation of the base anchors: p -> p + t.
        np.testing.assert_allclose(lengths(base + t, platform, q + np.r_[t, 0, 0]), reference,
                                   atol=1e-14)
        # (b) rotation of the base anchors about z: p -> R p, psi -> psi + alpha.
        p = _rotated(q[:3], alpha)
        np.testing.assert_allclose(lengths(moved_base_rotation, platform,
                                           np.r_[p, q[3] + alpha, q[4]]), reference, atol=1e-14)
        # (c) vertical shift of the platform points: p -> p - d z.
        np.testing.assert_allclose(lengths(base, platform + np.array([0, 0, d]),
                                           q - np.r_[0, 0, d, 0, 0]), reference, atol=1e-14)
        # (d) rotation of one sub-platform's points about its z axis: theta_s -> theta_s - b.
        for s in (0, 1):
            moved = np.array(platform)
            for i in range(4):
                if geometry.SUBPLATFORM_OF_CABLE[i] == s:
                    moved[i] = _rotated(b_all[i] + platform[i], beta[s]) - b_all[i]
            angles = list(geometry.subplatform_angles(q[3], q[4]))
            angles[s] -= beta[s]
            psi, theta = geometry.configuration_from_subplatform_angles(*angles)
            np.testing.assert_allclose(lengths(base, moved, np.r_[q[:3], psi, theta]),
                                       reference, atol=1e-14)


def _exact_plant(preset, seed, pose):
    plant_params, config = sc.apply_mismatch(PARAMS, CONFIG.plant, preset, seed=seed)
    # Very stiff cables (stretch ~3e-8 m) and a fine encoder (~1e-10 m per count).
    config = config.replace(cable_axial_stiffness=1e9, encoder_counts_per_revolution=2 ** 31)
    return SimulatedRobot(plant_params, config, initial_pose=pose,
                          home_lengths=cable_lengths(np.array(preset.homing_pose), PARAMS),
                          homing_pose=preset.homing_pose)


@pytest.mark.parametrize('seed', [0, 11])
def test_model_offsets_reproduce_the_plant_encoders_at_every_pose(seed):
    preset = CONFIG.preset('geometry-3mm')
    nominal = geometry.actuated_cable_geometry(PARAMS)
    truths = []
    for pose in POSES:
        robot = _exact_plant(preset, seed, pose)
        truth = simulation_truth(robot, PARAMS, preset.name, seed)
        truths.append(truth)
        da = np.array(truth['model_base_anchor_offsets'])
        db = np.array(truth['model_platform_anchor_offsets'])
        c = np.array(truth['model_length_offsets'])
        theta1, theta2 = geometry.subplatform_angles(pose[3], pose[4])     # Eq. (4)-(5)
        predicted = np.empty(8)
        for k in range(8):
            angle = (theta1, theta2)[geometry.SUBPLATFORM_OF_CABLE[k]]
            b = geometry.rotation_z(angle) @ (nominal.b_local[k] + db[k])   # Eq. (3)
            predicted[k] = np.linalg.norm(nominal.a[k] + da[k] - np.array(pose[:3]) - b) + c[k]
        np.testing.assert_allclose(robot.cable_lengths, predicted, rtol=0, atol=2e-7)
        # And the encoders are off by more than that without the offsets (a real test).
        assert np.max(np.abs(robot.cable_lengths - cable_lengths(np.array(pose), PARAMS))) \
            > 1e-4
    # The truth is a property of the plant (homed at the preset's pose), not of the run.
    for truth in truths[1:]:
        np.testing.assert_allclose(truth['model_length_offsets'],
                                   truths[0]['model_length_offsets'], atol=1e-15)


def test_truth_metadata_round_trip():
    preset = CONFIG.preset('geometry-1mm')
    robot = _exact_plant(preset, 2, POSES[0])
    truth = simulation_truth(robot, PARAMS, preset.name, 2)
    metadata = truth_metadata(truth)
    assert all(isinstance(v, str) for v in metadata.values())
    back = truth_from_metadata(metadata)
    assert back['preset'] == 'geometry-1mm' and back['seed'] == 2
    np.testing.assert_array_equal(back['model_base_anchor_offsets'],
                                  np.array(truth['model_base_anchor_offsets']))
    assert back['base_attachment_offsets'].shape == (4, 3, 3)
    assert back['plant_params'] == truth['plant_params']
    with pytest.raises(ValueError, match='model_length_offsets'):
        truth_from_metadata({'model_length_offsets': '[1, 2]'})


def test_bad_preset_fields_name_the_field():
    with pytest.raises(sc.SimulationConfigError, match='attachment_distribution'):
        sc.MismatchPreset(name='x', attachment_distribution='cube')
    with pytest.raises(sc.SimulationConfigError, match='homing_pose'):
        sc.MismatchPreset(name='x', homing_pose=(0.0, 0.0))
    with pytest.raises(sc.SimulationConfigError, match='home_length_error'):
        sc.MismatchPreset(name='x', home_length_error=0.5)


def test_compiled_rigid_terms_and_the_step_sensors_match_the_reference_paths():
    """The fused plant step: rigid terms, encoders, rates, pose and tensions as before."""
    plant_params, config = sc.apply_mismatch(PARAMS, CONFIG.plant, CONFIG.preset('geometry-3mm'),
                                             seed=4)
    robot = SimulatedRobot(plant_params, config, initial_pose=POSES[0])
    robot.set_state(pose_rates=[0.05, -0.1, 0.02, 0.3, -0.2])
    inv, bias = robot._rigid_body_terms()
    ref_inv, ref_bias = robot._rigid_body_terms_reference()       # numpy dynamics_terms + inv
    np.testing.assert_allclose(inv, ref_inv, rtol=1e-12, atol=1e-12 * np.max(np.abs(ref_inv)))
    np.testing.assert_allclose(bias, ref_bias, rtol=1e-12, atol=1e-12)
    row = np.empty(29)                      # plant_kernel.SENSOR_COLUMNS
    torque = robot.holding_torques * 1.01
    for _ in range(5):
        robot.step(torque, 1e-3, row)
    lengths, rates, pose, force = (row[a:b].copy() for a, b in
                                   plant_kernel.SENSOR_COLUMNS.values())
    # What the properties compute from the state (a fresh state: no cached sensors).
    robot.set_state(pose=robot.true_pose)
    np.testing.assert_array_equal(robot.cable_lengths, lengths)
    np.testing.assert_array_equal(robot.cable_velocities, rates)
    np.testing.assert_array_equal(robot.true_pose, pose)
    np.testing.assert_array_equal(robot.actuated_tensions, force)
    # Encoder zero errors: the reading is r_w theta_m (quantised) + delta.
    step = 2 * math.pi / config.encoder_counts_per_revolution
    quantised = np.rint(robot.true_motor_angles / step) * step * np.asarray(plant_params.r_w)
    np.testing.assert_allclose(lengths - quantised, config.home_length_offsets, atol=1e-15)
    assert not robot.actuated_tensions.flags.writeable
