# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""Tests of the simulated robot: energy, static equilibrium, slack cables, encoders."""

import math

from cdpr_control.simulated_robot import PlantStateError, SimulatedRobot
from cdpr_control.simulation_config import (
    apply_mismatch, load_simulation_config, MismatchPreset, PlantConfig, SimulationConfigError)
from cdpr_kinematics import dynamics, inverse_kinematics, tension_distribution
# The function, not the module: the package re-exports `jacobian` under the module's name.
from cdpr_kinematics.jacobian import jacobian as model_jacobian
from cdpr_kinematics.params import default_robot_params
import numpy as np
import pytest

POSE_COLUMNS = [0, 1, 2, 5, 6]


def _conservative_setup(pose):
    """Plant with friction and damping off, fine substeps, M refreshed every step."""
    params = default_robot_params().replace(K_c=np.zeros(8), K_v=np.zeros(8))
    config = PlantConfig(cable_damping_time=0.0, max_substep=2e-5, rigid_body_period=0.0,
                         imu_noise_std=0.0)
    return SimulatedRobot(params, config, initial_pose=pose)


def _total_energy(robot, torque):
    # Constant motor torques are conservative: their potential is -tau . theta_m.
    return (robot.kinetic_energy() + robot.gravity_potential_energy()
            + robot.elastic_energy() - float(np.dot(torque, robot.true_motor_angles)))


def test_energy_is_conserved_without_friction_and_damping():
    rng = np.random.default_rng(3)
    robot = _conservative_setup([0.1, -0.05, 0.05, 0.1, 1.4])
    torque = robot.holding_torques
    robot.set_state(pose_rates=rng.uniform(-0.01, 0.01, 5),
                    motor_velocities=rng.uniform(-0.2, 0.2, 8))
    energy0 = _total_energy(robot, torque)
    drift, forms = [], []
    for _ in range(200):
        robot.step(torque, 1e-3)
        assert np.all(robot.actuated_tensions > 0.0)      # stays taut: no switching
        drift.append(_total_energy(robot, torque) - energy0)
        forms.append((robot.kinetic_energy(), robot.gravity_potential_energy(),
                      robot.elastic_energy()))
    # Energy moved between its forms (the platform swings: gravity potential
    # changes by far more than the initial kinetic energy) ...
    exchanged = float(np.sum(np.ptp(np.array(forms), axis=0)))
    assert exchanged > 10.0 * forms[0][0]
    # ... while the total stays put: symplectic Euler has a bounded error, no drift.
    assert np.max(np.abs(drift)) < 1e-3 * exchanged


def test_friction_and_damping_only_dissipate():
    rng = np.random.default_rng(4)
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig(rigid_body_period=0.0, max_substep=5e-5),
                           initial_pose=[-0.2, 0.1, 0.0, -0.1, 1.7])
    torque = robot.holding_torques
    robot.set_state(pose_rates=rng.uniform(-0.02, 0.02, 5),
                    motor_velocities=rng.uniform(-1.0, 1.0, 8))
    energies = [_total_energy(robot, torque)]
    for _ in range(100):
        robot.step(torque, 1e-3)
        energies.append(_total_energy(robot, torque))
    energies = np.array(energies)
    scale = energies[0] - energies[-1]
    assert scale > 0.0
    # Non-increasing up to the integrator's small oscillating error.
    assert np.all(np.diff(energies) < 0.02 * scale)


def test_gravity_potential_gradient_is_the_gravity_vector():
    params = default_robot_params().replace(c_p1=np.array([0.004, -0.002, -0.075]),
                                            c_ee=np.array([0.003, 0.001, -0.1]))
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=[0.05, 0.0, 0.0, 0.2, 1.5])
    q = np.array([0.05, 0.02, -0.01, 0.2, 1.5])
    gradient = np.empty(5)
    for k in range(5):
        step = np.zeros(5)
        step[k] = 1e-6
        robot.set_state(pose=q + step)
        up = robot.gravity_potential_energy()
        robot.set_state(pose=q - step)
        down = robot.gravity_potential_energy()
        gradient[k] = (up - down) / 2e-6
    expected = np.asarray(dynamics.gravity_vector(q, params))[POSE_COLUMNS]   # Eq. (58)
    np.testing.assert_allclose(gradient, expected, atol=1e-6)


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_static_equilibrium_matches_the_tension_distribution(seed):
    rng = np.random.default_rng(seed)
    params = default_robot_params()
    pose = np.array([*rng.uniform(-0.25, 0.25, 2), rng.uniform(-0.1, 0.15),
                     rng.uniform(-0.2, 0.2), rng.uniform(1.2, 1.9)])
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=pose)
    jac = model_jacobian(pose, params)
    gravity = dynamics.gravity_vector(pose, params)
    expected = tension_distribution.distribute_tensions(
        jac, gravity, params.f_min, params.f_max).tensions
    np.testing.assert_allclose(robot.actuated_tensions, expected, atol=1e-9)
    for _ in range(200):
        robot.step(robot.holding_torques, 1e-3)
    np.testing.assert_allclose(robot.true_pose, pose, atol=1e-9)
    np.testing.assert_allclose(robot.true_pose_rates, 0.0, atol=1e-9)
    # Independent check with the model library: -J^T f_c = G (Eq. 55 at rest,
    # physical sign), all 7 rows, including the moments about x and y.
    np.testing.assert_allclose(-jac.T @ robot.actuated_tensions, gravity, atol=1e-8)
    physical = robot.tensions.reshape(4, 3)
    np.testing.assert_allclose(physical[:, 0] + physical[:, 1], robot.actuated_tensions[:4])
    np.testing.assert_allclose(physical[:, 2], robot.actuated_tensions[4:])


def test_plant_geometry_matches_the_model_library():
    rng = np.random.default_rng(5)
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig())
    for _ in range(5):
        q = np.array([*rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.1, 0.2),
                      rng.uniform(-0.5, 0.5), rng.uniform(1.0, 2.1)])
        np.testing.assert_allclose(robot._geometry.vectors(q)[0],
                                   inverse_kinematics.cable_lengths(q, params), atol=1e-12)
        np.testing.assert_allclose(robot._geometry.jacobian(q), model_jacobian(q, params),
                                   atol=1e-12)


def test_slack_cable_carries_no_force():
    params = default_robot_params()
    pose = [0.05, 0.05, 0.05, 0.0, 1.57]
    runs = []
    for slack in (0.005, 0.05):
        robot = SimulatedRobot(params, PlantConfig(), initial_pose=pose)
        angles = robot.true_motor_angles.copy()
        angles[4] += slack / params.r_w[4]          # pay cable_13 out
        velocities = np.zeros(8)
        velocities[4] = 0.5                           # and keep paying out: damping must not push
        robot.set_state(motor_angles=angles, motor_velocities=velocities)
        assert robot.actuated_tensions[4] == 0.0
        assert robot.tensions[2] == 0.0
        torque = robot.holding_torques
        torque[4] = 0.0
        poses = []
        for _ in range(20):
            robot.step(torque, 1e-3)
            assert robot.tensions[2] == 0.0
            poses.append(robot.true_pose)
        runs.append(np.array(poses))
    # How slack the cable is does not matter while it is slack.
    np.testing.assert_allclose(runs[0], runs[1], atol=1e-12)
    # ... but losing it does: the platform moves off the equilibrium.
    assert np.max(np.abs(runs[0][-1] - pose)) > 1e-6


def test_encoders_are_quantised():
    params = default_robot_params()
    config = PlantConfig(encoder_counts_per_revolution=4096)
    home = inverse_kinematics.cable_lengths([0.0, 0.0, 0.0, 0.0, 1.5], params)
    robot = SimulatedRobot(params, config, initial_pose=[0.0, 0.0, 0.0, 0.0, 1.5],
                           home_lengths=home)
    resolution = 2.0 * math.pi / 4096
    rng = np.random.default_rng(6)
    for _ in range(20):
        robot.step(robot.holding_torques + rng.normal(0.0, 0.02, 8), 1e-3)
        counts = robot.motor_angles / resolution
        np.testing.assert_allclose(counts, np.round(counts), atol=1e-6)
        quantisation = robot.motor_angles - robot.true_motor_angles
        assert np.all(np.abs(quantisation) <= 0.5 * resolution + 1e-12)
        np.testing.assert_allclose(robot.cable_lengths, params.r_w * robot.motor_angles)
    # Homing: at the start the encoders read the given lengths (to one count).
    fresh = SimulatedRobot(params, config, initial_pose=[0.0, 0.0, 0.0, 0.0, 1.5],
                           home_lengths=home)
    assert np.all(np.abs(fresh.cable_lengths - home) <= params.r_w * 0.5 * resolution)


def test_motor_sticks_below_coulomb_friction_and_slips_above():
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=[0.0, 0.0, 0.0, 0.0, 1.57])
    start = robot.true_motor_angles.copy()
    torque = robot.holding_torques + 0.5 * params.K_c        # below the breakaway torque
    for _ in range(50):
        robot.step(torque, 1e-3)
    np.testing.assert_allclose(robot.true_motor_angles, start, atol=1e-6)
    torque = robot.holding_torques + 3.0 * params.K_c         # above it: pays cable out
    for _ in range(50):
        robot.step(torque, 1e-3)
    assert np.all(robot.true_motor_angles > start + 1e-4)


def test_imu_yaw_follows_eq6_of_the_true_pose():
    params = default_robot_params()
    config = PlantConfig(imu_noise_std=0.0, imu_bias=0.01)
    robot = SimulatedRobot(params, config, initial_pose=[0.0, 0.0, 0.0, 0.1, 1.3])
    phi = 0.1 + (params.eta - 0.5) * 1.3 + (params.phi0 - params.theta10) \
        - params.eta * (params.theta20 - params.theta10)                # Eq. (6)
    expected = math.atan2(math.sin(phi + 0.01), math.cos(phi + 0.01))
    assert robot.imu_yaw == pytest.approx(expected, abs=1e-12)
    assert robot.imu_yaw == robot.imu_yaw        # one sample per state


def test_bad_inputs_are_rejected():
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig())
    with pytest.raises(PlantStateError, match='motor_torques'):
        robot.step(np.full(8, np.nan), 1e-3)
    with pytest.raises(PlantStateError, match='shape'):
        robot.step(np.zeros(7), 1e-3)
    with pytest.raises(PlantStateError, match='dt'):
        robot.step(np.zeros(8), 0.0)
    with pytest.raises(PlantStateError, match='dt'):
        robot.step(np.zeros(8), float('inf'))
    with pytest.raises(PlantStateError, match='initial_pose'):
        SimulatedRobot(params, PlantConfig(), initial_pose=[0.0, 0.0, np.nan, 0.0, 1.5])
    with pytest.raises(PlantStateError, match='static'):
        SimulatedRobot(params, PlantConfig(), initial_pose=[0.0, 0.0, 0.35, 0.0, 1.5])
    with pytest.raises(PlantStateError, match='PlantConfig'):
        SimulatedRobot(params, {'cable_axial_stiffness': 1.0})
    with pytest.raises(SimulationConfigError, match='cable_axial_stiffness'):
        PlantConfig(cable_axial_stiffness=-1.0)
    with pytest.raises(SimulationConfigError, match='encoder'):
        PlantConfig(encoder_counts_per_revolution=0)


def test_unpowered_platform_falls_and_the_plant_stops_at_the_base():
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=[0.0, 0.0, 0.0, 0.0, 1.57])
    with pytest.raises(PlantStateError, match='left the base'):
        for _ in range(5000):
            robot.step(np.zeros(8), 1e-3)                  # no torque: cables unwind


def test_brakes_lock_the_motors_and_the_platform_settles_on_the_cables():
    rng = np.random.default_rng(11)
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=[0.0, 0.0, 0.0, 0.0, 1.57])
    for _ in range(20):                                    # moving motors, then brake
        robot.step(robot.holding_torques + rng.normal(0.0, 0.05, 8), 1e-3)
    assert not robot.braked
    locked = robot.true_motor_angles
    robot.set_state(pose_rates=rng.uniform(-0.02, 0.02, 5))
    energies = []
    for k in range(600):
        torque = None if k % 2 else np.zeros(8)            # the brake holds either way
        robot.hold_step(1e-3, torque)
        assert robot.braked
        np.testing.assert_array_equal(robot.true_motor_angles, locked)
        np.testing.assert_array_equal(robot.motor_velocities, np.zeros(8))
        energies.append(robot.kinetic_energy() + robot.gravity_potential_energy()
                        + robot.elastic_energy())
    # Motors locked: no work enters, cable damping dissipates (up to the bounded energy
    # error of the integrator); the platform comes to rest.
    dissipated = energies[0] - energies[-1]
    assert dissipated > 0.0
    assert max(energies) - energies[0] < 0.05 * dissipated
    assert robot.kinetic_energy() < 0.01 * dissipated
    assert robot.actuated_tensions.min() > 0.0                       # hanging, taut
    # Released by a torque step; bad steps raise like step().
    robot.step(robot.holding_torques, 1e-3)
    assert not robot.braked
    with pytest.raises(PlantStateError, match='dt'):
        robot.hold_step(0.0)
    with pytest.raises(PlantStateError, match='shape'):
        robot.hold_step(1e-3, np.zeros(7))


def test_mismatch_preset_perturbs_by_the_stated_amounts():
    params = default_robot_params()
    config = load_simulation_config()
    preset = config.preset('default')
    plant, plant_config = apply_mismatch(params, config.plant, preset, seed=7)
    for name in ('m_p1', 'm_p2', 'm_ee'):
        assert abs(getattr(plant, name) / getattr(params, name) - 1.0) == pytest.approx(
            preset.mass_error)
    ratio = np.asarray(plant.K_c) / np.asarray(params.K_c)
    np.testing.assert_allclose(np.abs(ratio - 1.0), preset.friction_error)
    offsets = np.linalg.norm(plant_config.base_attachment_offsets, axis=-1)
    np.testing.assert_allclose(offsets, preset.attachment_error)
    assert plant_config.cable_axial_stiffness == preset.cable_axial_stiffness
    none, none_config = apply_mismatch(params, config.plant, config.preset('none'), seed=7)
    assert none.m_p1 == params.m_p1
    np.testing.assert_array_equal(none_config.platform_attachment_offsets, 0.0)
    # The perturbed plant still starts in static equilibrium.
    robot = SimulatedRobot(plant, plant_config, initial_pose=[0.3, 0.0, 0.1, 0.0, 1.57])
    pose = robot.true_pose
    for _ in range(100):
        robot.step(robot.holding_torques, 1e-3)
    np.testing.assert_allclose(robot.true_pose, pose, atol=1e-9)
    with pytest.raises(SimulationConfigError, match='unknown mismatch preset'):
        config.preset('huge')
    with pytest.raises(SimulationConfigError, match='mass_error'):
        MismatchPreset(name='bad', mass_error=2.0)


def test_a_partial_configuration_file_overrides_the_shipped_one(tmp_path):
    path = tmp_path / 'sim.yaml'
    path.write_text('/**:\n  ros__parameters:\n    plant:\n      imu_bias: 0.02\n'
                    '    mismatch:\n      stiff:\n        cable_axial_stiffness: 1.0e+6\n')
    config = load_simulation_config(path)
    shipped = load_simulation_config()
    assert config.plant.imu_bias == 0.02
    assert config.plant.cable_axial_stiffness == shipped.plant.cable_axial_stiffness
    assert set(config.presets) == set(shipped.presets) | {'stiff'}
    assert config.preset('stiff').mass_error == 0.0
    path.write_text('/**:\n  ros__parameters:\n    plant:\n      imu_bais: 0.02\n')
    with pytest.raises(SimulationConfigError, match='unknown plant parameter.*imu_bais'):
        load_simulation_config(path)
    path.write_text('/**:\n  ros__parameters:\n    plant:\n      max_substep: 1\n')
    with pytest.raises(SimulationConfigError, match='max_substep = 1 is an integer'):
        load_simulation_config(path)
    path.write_text('just text')
    with pytest.raises(SimulationConfigError, match='node entry'):
        load_simulation_config(path)
    path.write_text('/**:\n  ros__parameters:\n    plant:\n      max_substep: 0.5\n')
    with pytest.raises(SimulationConfigError, match=r'max_substep must be finite and in \(0'):
        load_simulation_config(path)
